# Progress of the planner on the current goal (planner -> user, /push/status).

uint8 STAGE_IDLE=0            # no goal, or a goal held until the graph is ready (see reason)
uint8 STAGE_TRANSLATE=1       # stage 1: greedy translation toward the goal position
uint8 STAGE_ORIENT=2          # stage 2: CAP + FDE pushes toward position and orientation
uint8 STAGE_DONE=3            # the episode has ended (see outcome)

uint8 OUTCOME_NONE=0          # still running, or idle
uint8 OUTCOME_SUCCEEDED=1     # position and orientation inside the goal region
uint8 OUTCOME_FAILED=2        # ended without reaching the goal (step limit, lost mask, rejected push, timeout)
uint8 OUTCOME_REJECTED=3      # the goal itself was refused (NaN, outside the workspace, unknown frame)
uint8 OUTCOME_PREEMPTED=4     # a newer goal replaced this one
uint8 OUTCOME_CANCELED=5      # the PushToPose action goal was cancelled (after the push in flight)

# Why the episode ended (with OUTCOME_FAILED, OUTCOME_REJECTED, ...), as a code; the reason says more.
uint8 CAUSE_NONE=0            # running, succeeded, or idle
uint8 CAUSE_STEP_LIMIT=1      # stage 2's step limit or the episode's step cap
uint8 CAUSE_TIPPED_OVER=2     # the outline stopped matching the first mask (tipped over, lifted, replaced)
uint8 CAUSE_REJECTED_PUSH=3   # the driver rejected or failed a push
uint8 CAUSE_OUT_OF_VIEW=4     # the mask lost the object
uint8 CAUSE_NO_CANDIDATE=5    # no stage-1 push fits; no stage-2 candidate touches the object or keeps it in view
uint8 CAUSE_TIMEOUT=6         # no PushResult or no mask in time, or the graph not ready within goal_hold_timeout
uint8 CAUSE_DISTURBED=7       # the object moved or changed more than the pushes explain
uint8 CAUSE_GOAL_REFUSED=8    # the goal: NaN, outside the workspace or view, unknown frame, bad tolerances, no object
uint8 CAUSE_PREEMPTED=9       # a newer goal replaced this one
uint8 CAUSE_CANCELED=10       # the action goal was cancelled
uint8 CAUSE_INTERNAL_ERROR=11 # an unexpected exception in the planner (reason: its message)
uint8 CAUSE_OTHER=255         # anything else (the planner shutting down)

std_msgs/Header header        # stamp: when the status was published; frame_id: "table"
uint32 goal_id                # counts goals received by this planner, starting at 1
uint8 stage                   # STAGE_*
uint8 outcome                 # OUTCOME_*
uint8 cause                   # CAUSE_*
string reason                 # one line: why the episode ended or the goal was refused
uint32 step                   # pushes executed in the current stage
uint32 total_steps            # pushes executed for this goal, both stages
float64 position_error        # distance from the VCOM to the goal position (m)
float64 orientation_error     # |yaw error| to the goal orientation (rad)
bool orientation_ambiguous    # the shape is (near) symmetric: the orientation error is not unique
geometry_msgs/Pose2D goal     # the goal being pursued: VCOM (m) and tracked yaw (rad, as /push/object_pose), `table`
