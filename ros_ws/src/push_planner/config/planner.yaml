# Parameters of the planner node (push_planner/planner_node.py); defaults shown.
planner:
  ros__parameters:
    planner: full                   # full (this project's planner) | paper (the seed paper's method)
    # The fields below override single fields of the preset; uncommented, a value applies to both.
    # The planner fields (candidates .. seed) and goal_hold_timeout can also be set at run time
    # (`ros2 param set /planner candidates 100`: validated, applied from the next decision); the
    # others (planner, the paths, the timeouts, push_speed, plane_height, frame_buffer) are read-only.
    # cap_path: <models>/cap.pt    # CAP weights (.pt + .json); <models> = $PUSH_MODELS_DIR or the repo's models/
    # fde_path: <models>/fde.pt    # FDE weights (.pt + .json)
    # candidates: 500                 # stage-2 candidate pushes sampled per decision
    # candidate_source: cap           # cap | uniform (baseline: random pushes across the object)
    # subgoal_max_translation: 0.02   # m: largest translation of one sub-goal
    # subgoal_max_rotation_deg: 15.0  # deg: largest rotation of one sub-goal
    # deg_per_cm: 10.0                # stage-2 cost: this many degrees of yaw error weigh as 1 cm
    # stage1_tolerance: 0.02          # m: stage 1 hands over to stage 2 below this position error
                                    # (0.05, 0.12: more stage-2 pushes, as many in all; docs/ARCHITECTURE.md)
    # stage1_max_steps: 30            # stage 1 hands over to stage 2 after this many pushes
    # stage2_max_steps: 26            # the episode fails after this many stage-2 pushes (the paper's limit)
    # position_tolerance: 0.05        # m: goal region (the paper's +-5 cm)
    # orientation_tolerance_deg: 10.0 # deg: goal region (the paper's +-10 deg)
    # stop_margin: 0.005              # m: success is declared this far inside the goal region ...
    # stop_margin_deg: 2.0            # deg: ... a margin for the error of the mask-based estimate
    # push_forward: 0.025             # m: pushes end this far beyond the first contact (the paper's convention)
    # stage1_approach: 0.02           # m: stage-1 pushes start this far before the first contact
    # seed: 0                         # candidate sampling seed (reset for every goal)
    # object_height: 0.0              # m: > 0 never chooses a push that would tip the object (/push/object_height replaces it); 0 = no check
    # tip_friction: 0.5               # tipping check: the table's friction coefficient
    # tip_margin: 0.003               # m: tipping check: the lever must exceed friction x contact height by this
    # tip_spread_deg: 20.0            # deg: tipping check: levers along the push and turned this far either way
    # tip_pcom_radius: 0.0            # m: tipping check: safe for every centre of mass this close to the estimate
    # The full planner's fields (values of the `full` preset; `paper` has them off):
    # track_yaw: true                 # orientation from the tracked yaw and the shape's detected symmetry
    # stage1_lateral_offset: 0.01     # m: stage 1 also tries lines 1x, 2x, ... this beside the PCOM
    # stage1_lateral_lines: 4         # ... up to this many on each side
    # stage1_choice: cost             # cost (the lowest cost-to-go of the predicted pose) | turn | lookahead
    # stage1_lookahead_after: 15      # from this many stage-1 pushes on, choose as lookahead does (0: never)
    # stage1_yaw_distance: 0.10       # m: farther from the goal, stage 1 weighs the yaw by this / distance (0: off)
    # stage1_min_incidence: 0.5       # ... of the lines that meet the contact normal at cos >= this
    # stage1_side_directions_deg: 30.0  # deg: the lines also run on directions turned 1x, 2x, ... this
    # stage1_side_directions: 2       # ... to either side of the goal's (0 deg: off)
    # stage2_search: lookahead        # lookahead | subgoal (the paper's one-step search)
    # push_memory: true               # correct the FDE near this episode's pushes by what they did
    # push_memory_angle_deg: 35.0     # deg: ... weighing stored pushes by how far their direction is
    # pcom_fit: true                  # refine the PPE's PCOM by the FDE's fit to this episode's pushes
    # lookahead_depth: 3              # pushes per searched sequence
    # lookahead_beam: 6               # nodes expanded per depth
    # lookahead_branch: 48            # uniform pushes per expanded node
    # lookahead_uniform_roots: 100    # uniform root pushes beside the sampled candidates
    # stage2_short_pushes: 0         # also first pushes stopped at 1/2 .. 1/2^this of the travel (a tighter region than 5 cm / 10 deg: 2)
    # lookahead_target_position: 0.025       # m: the look-ahead aims this far inside the goal region ...
    # lookahead_target_orientation_deg: 5.0  # ... and this (deg)
    # lookahead_push_rotation_deg: 8.0       # deg of yaw error the cost-to-go counts as one push (as 1.5 cm)
    # result_timeout: 30.0            # s: the episode fails if a PushResult takes longer
    # frame_timeout: 5.0              # s: the episode fails if the mask after a push takes longer
    # ppe_start_timeout: 5.0          # s: wait this long for the PPE's first estimate of an episode; 0 = don't
    # pcom_timeout: 1.0               # s: wait this long for the PPE's estimate, then use the VCOM
    # mask_timeout: 5.0               # s: the episode fails if no mask came for this long before a push
    # move_tolerance: 0.01            # m: the episode fails if the object moved this much more than the last push explains
    # goal_hold_timeout: 30.0        # s: a goal that comes before the graph is ready is held this long
    # push_speed: 0.0                 # m/s: pusher speed in the commands; 0 = the driver's default
    # plane_height: from push_perception/config/contract.yaml, as for every node
    # frame_buffer: 16                # masks and object states kept for matching by stamp
