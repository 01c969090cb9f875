# One straight push of the pusher across the table (planner -> driver, /push/command).
# The driver moves the pusher to `start` at pushing height, pushes along the straight
# segment to `end`, lifts, and moves clear of the camera; then it publishes a PushResult.

std_msgs/Header header        # stamp: when the command was issued (drivers refuse stale ones); frame_id: "table"
uint64 id                     # unique across processes: a random per-sender base plus a counter
uint32 goal_id                # PlannerStatus.goal_id of the goal this push serves; 0 = none
geometry_msgs/Point start     # segment start on the table (m, frame `table`); z is ignored
geometry_msgs/Point end       # segment end on the table (m, frame `table`); z is ignored
float64 speed                 # pusher speed along the segment (m/s); 0 = the driver's default
