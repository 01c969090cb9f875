"""Constants of the driver contract (docs/INTERFACES.md): one home for each, shared by every package.

Both sides of the topics use them: a driver refuses pushes outside PUSH_WORKSPACE and places
objects inside OBJECT_WORKSPACE; the planner plans inside the same limits.
"""
TABLE_FRAME = 'table'        # every pose, point and push is in this frame (m, rad)
PUSH_WORKSPACE = 0.35        # |x|, |y| limit of both ends of a push segment (m)
OBJECT_WORKSPACE = 0.25      # |x|, |y| limit of object positions and goal positions (m)
PUSHER_RADIUS = 0.005        # the cylindrical pusher's radius (m)
