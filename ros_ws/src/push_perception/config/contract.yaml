# What every node of the graph must agree on: one file, read by push_perception.contract, whose
# values are the defaults of every node's matching parameter (perception, ppe, planner, push_ur's
# driver, the sim). Change a value here and every node takes it; a node's own parameter of the
# same name overrides it for that node alone (then the nodes disagree: avoid it).
contract:
  table_frame: table          # every pose, point and push is in this frame (m, rad)
  push_workspace: 0.35        # m: |x|, |y| limit of both ends of a push segment
  object_workspace: 0.25      # m: |x|, |y| limit of object positions and goal positions
  pusher_radius: 0.005        # m: the cylindrical pusher's radius
  plane_height: 0.02          # m: the height at which mask pixels meet the table (the object's mid-height)
  position_tolerance: 0.05    # m: the goal region's default (the paper's)
  orientation_tolerance_deg: 10.0   # deg: the goal region's default (the paper's)
