"""Why an episode ended, as a code: push_msgs/PlannerStatus `cause` and PushToPose's result `cause`.

The numbers are the messages' CAUSE_* constants (test_nodes checks that they agree); planning and
the drivers set them where they decide a failure, so that no one has to parse a reason string.
Whether a claimed success was real needs ground truth: that cause is the evaluator's alone
(evaluation/failures.py).
"""
CAUSE_NONE = 0              # running, succeeded, or idle
CAUSE_STEP_LIMIT = 1        # stage 2's step limit or the episode's step cap
CAUSE_TIPPED_OVER = 2       # the outline stopped matching the first mask (tipped, lifted, replaced);
                            # in process also the simulator's refusal to push a tipped object (over
                            # DDS a driver's refusal is a rejected push: PushResult has no code)
CAUSE_REJECTED_PUSH = 3     # the driver rejected or failed a push
CAUSE_OUT_OF_VIEW = 4       # the mask lost the object
CAUSE_NO_CANDIDATE = 5      # no stage-1 push fits, or no stage-2 candidate touches the object or keeps it in view
CAUSE_TIMEOUT = 6           # no PushResult, no mask after a push, no mask for mask_timeout, or the
                            # graph not ready within goal_hold_timeout
CAUSE_DISTURBED = 7         # the object moved or changed more than the pushes explain
CAUSE_GOAL_REFUSED = 8      # the goal: NaN, outside the workspace or view, unknown frame, bad
                            # tolerances, or no object in the mask to start from
CAUSE_PREEMPTED = 9         # a newer goal replaced this one
CAUSE_CANCELED = 10         # the action goal was cancelled
CAUSE_INTERNAL_ERROR = 11   # an unexpected exception in the planner (the reason names it)
CAUSE_OTHER = 255           # anything else (the planner shutting down)
