# Parameters of the PPE node (push_planner/ppe_node.py); defaults shown.
ppe:
  ros__parameters:
    # model_path: <models>/ppe.pt  # PPE weights (.pt + .json); <models> = $PUSH_MODELS_DIR or the repo's models/
    after_mask_timeout: 5.0         # s: give up on a push whose mask after it has not arrived
    frame_buffer: 16                # masks and object states kept for matching by stamp
