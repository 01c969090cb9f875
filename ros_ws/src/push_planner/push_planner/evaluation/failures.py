"""The failure taxonomy: one cause for every trial that failed on ground truth.

A failed trial's cause comes from what the planner reported (`TrialResult.planner_succeeded`,
`reason`), checked in this order:

- `false success`: the planner claimed success, the ground truth says no;
- `step limit`: the stage-2 step limit or the episode's step cap ended it;
- `tipped over`: the object tipped over (the simulator refuses to push it then) or the planner
  saw its outline stop matching the first mask (a tilted object leaning on its edge): a push on a
  side narrow for the object's height (a 2.5 cm wide, 3 cm tall bar) or the impact of a fast
  push; the planner does not model tipping;
- `rejected push`: the driver rejected or failed a push for another reason;
- `object out of view`: the mask lost the object ('lost the object');
- `no candidate`: no valid stage-2 candidate (none touches the object, none keeps it in view), or
  no stage-1 push fits;
- `timeout`: no push result or no mask arrived in time;
- `other`: anything else (e.g. a goal the planner refused as outside the camera view).
"""
from __future__ import annotations

FALSE_SUCCESS = 'false success'
STEP_LIMIT = 'step limit'
REJECTED_PUSH = 'rejected push'
OUT_OF_VIEW = 'object out of view'
NO_CANDIDATE = 'no candidate'
TIMEOUT = 'timeout'
OTHER = 'other'
TIPPED = 'tipped over'
CAUSES = (STEP_LIMIT, FALSE_SUCCESS, TIPPED, REJECTED_PUSH, OUT_OF_VIEW, NO_CANDIDATE, TIMEOUT, OTHER)

# (cause, phrases of the planner's and drivers' reasons, lower case); the first match wins.
_PHRASES = (
    (STEP_LIMIT, ('stage 2 step limit', 'step cap')),
    (TIPPED, ('has tipped over',)),                 # the driver's refusal and the planner's outline check
    (REJECTED_PUSH, ('push rejected', 'by the driver')),
    (OUT_OF_VIEW, ('lost the object',)),
    (NO_CANDIDATE, ('no push toward', 'candidates touches', 'no candidate keeps')),
    (TIMEOUT, ('no pushresult', 'no mask after')),
)


def cause_of(reason: str, planner_succeeded: bool) -> str:
    """The cause of a failed trial from the planner's final reason and its claim."""
    if planner_succeeded:
        return FALSE_SUCCESS
    text = reason.lower()
    for cause, phrases in _PHRASES:
        if any(p in text for p in phrases):
            return cause
    return OTHER


def trial_cause(result, success: bool) -> str | None:
    """The cause of a TrialResult, None when it succeeded on ground truth."""
    return None if success else cause_of(result.reason, result.planner_succeeded)


def cause_counts(causes) -> dict:
    """{cause: count} over CAUSES (every key present) for an iterable of causes (None skipped)."""
    counts = dict.fromkeys(CAUSES, 0)
    for c in causes:
        if c is not None:
            counts[c] += 1
    return counts
