"""The failure taxonomy: one cause for every trial that failed on ground truth.

A failed trial's cause comes from what the planner reported: its claim
(`TrialResult.planner_succeeded`) and its cause code (`TrialResult.cause`, planning/causes.py,
PlannerStatus.cause over the node graph), in this order:

- `false success`: the planner claimed success, the ground truth says no (only the evaluator,
  with ground truth, can know);
- `step limit`: the stage-2 step limit or the episode's step cap ended it;
- `tipped over`: the object tipped over (the simulator refuses to push it then) or the planner
  saw its outline stop matching the first mask (a tilted object leaning on its edge): a push on a
  side narrow for the object's height (a 2.5 cm wide, 3 cm tall bar) or the impact of a fast
  push; the planner does not model tipping;
- `rejected push`: the driver rejected or failed a push for another reason;
- `object out of view`: the mask lost the object;
- `no candidate`: no valid stage-2 candidate (none touches the object, none keeps it in view), or
  no stage-1 push fits;
- `timeout`: no push result or no mask arrived in time;
- `other`: anything else (e.g. a goal the planner refused as outside the camera view).
"""
from __future__ import annotations

from push_planner.planning.causes import (CAUSE_NO_CANDIDATE, CAUSE_OUT_OF_VIEW, CAUSE_REJECTED_PUSH,
                                          CAUSE_STEP_LIMIT, CAUSE_TIMEOUT, CAUSE_TIPPED_OVER)

FALSE_SUCCESS = 'false success'
STEP_LIMIT = 'step limit'
REJECTED_PUSH = 'rejected push'
OUT_OF_VIEW = 'object out of view'
NO_CANDIDATE = 'no candidate'
TIMEOUT = 'timeout'
OTHER = 'other'
TIPPED = 'tipped over'
CAUSES = (STEP_LIMIT, FALSE_SUCCESS, TIPPED, REJECTED_PUSH, OUT_OF_VIEW, NO_CANDIDATE, TIMEOUT, OTHER)

_BY_CODE = {CAUSE_STEP_LIMIT: STEP_LIMIT, CAUSE_TIPPED_OVER: TIPPED, CAUSE_REJECTED_PUSH: REJECTED_PUSH,
            CAUSE_OUT_OF_VIEW: OUT_OF_VIEW, CAUSE_NO_CANDIDATE: NO_CANDIDATE, CAUSE_TIMEOUT: TIMEOUT}


def cause_of(code: int, planner_succeeded: bool) -> str:
    """The cause of a failed trial from the planner's cause code and its claim."""
    return FALSE_SUCCESS if planner_succeeded else _BY_CODE.get(int(code), OTHER)


def trial_cause(result, success: bool) -> str | None:
    """The cause of a TrialResult, None when it succeeded on ground truth."""
    return None if success else cause_of(result.cause, result.planner_succeeded)


def cause_counts(causes) -> dict:
    """{cause: count} over CAUSES (every key present) for an iterable of causes (None skipped)."""
    counts = dict.fromkeys(CAUSES, 0)
    for c in causes:
        if c is not None:
            counts[c] += 1
    return counts
