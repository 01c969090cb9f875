"""A goal region as one input: the planner config at a position and orientation tolerance.

The planner stops `stop_margin` / `stop_margin_deg` inside the goal region (a margin for its
mask-based estimate) and its look-ahead aims at a target region inside it. Both are set for the
paper's region (5 cm, 10 deg: 5 mm and 2 deg, 2.5 cm and 5 deg); at a tighter region they would
leave nothing (or less than nothing) to stop in. `with_tolerances` keeps every other field and
scales those with the region: each is the configured value, or the given share of the
tolerance where that is smaller. At 5 cm / 10 deg nothing changes; at 1 cm / 3 deg the planner
stops 3 mm and 1.2 deg inside and aims for 5 mm and 1.5 deg. The shares were chosen on the
validation and training shapes (docs/ARCHITECTURE.md, "Stop margins, limits, tipping"): at 1 cm / 3 deg
the planner's false successes are nearly all in orientation (the tracked yaw is registered on
3 mm mask pixels, whose rasterisation a finer search does not undo). With the short
pushes below, an orientation margin of 0.4 of the region instead of half of it took 4 % fewer
pushes (0.96 [0.94, 0.97] of them on 400 validation and on 270 training trials) for one more false
success in each set (-0.003 [-0.007, 0.000] and -0.004 [-0.011, 0.000] success).

A tighter region also takes more of the fine stage-2 pushes that the paper's limit (26) counts:
the limit grows with the fourth root of how many times tighter the region is (the tighter of
position and orientation), at most by STEP_GROWTH_MAX: 39 at 1 cm / 3 deg. On the validation
shapes at 1 cm / 3 deg, 40 instead of 26 turned the 2 step-limit failures of 100 trials into
successes for 1 % more pushes; the limit is no cap on the other trials.

And a tighter region turns on the short stage-2 pushes (planning/short_pushes.py, halvings
`SHORT_PUSHES`): a full push turns the object 17-18 deg RMS, far more than a 3 deg region holds. On the
validation shapes at 1 cm / 3 deg (400 paired trials) they took 12 % fewer pushes (0.88 [0.84,
0.91] of them) at the same success (-0.005 [-0.022, +0.013]); stopping at 1/8 too changed nothing.
"""
from __future__ import annotations

import dataclasses

from push_planner.planning.two_stage import PlannerConfig

PAPER_POSITION_TOLERANCE = 0.05      # m: the paper's goal region
PAPER_ORIENTATION_TOLERANCE_DEG = 10.0
STOP_SHARE = 0.3                     # the position stop margin is at most this share of the tolerance
STOP_SHARE_DEG = 0.4                 # ... the orientation one: the tracked yaw's error does not shrink
TARGET_SHARE = 0.5                   # the look-ahead's target region: at most this share of the region
STEP_GROWTH_MAX = 1.5               # the stage-2 step limit grows at most this much (the budget)
SHORT_PUSHES = 2                     # a tighter region than the paper's: stage 2 also pushes 1/2 and 1/4 as far


def with_tolerances(config: PlannerConfig, position_tolerance: float,
                    orientation_tolerance_deg: float) -> PlannerConfig:
    """config with that goal region and the margins and look-ahead target that go with it;
    ValueError for a tolerance that is not positive and finite."""
    for name, value in (('position tolerance', position_tolerance),
                        ('orientation tolerance', orientation_tolerance_deg)):
        if not (value > 0 and value < float('inf')):
            raise ValueError(f'the {name} must be positive and finite, got {value}')
    tighter = max(PAPER_POSITION_TOLERANCE / position_tolerance,
                  PAPER_ORIENTATION_TOLERANCE_DEG / orientation_tolerance_deg, 1.0)
    out = dataclasses.replace(
        config, position_tolerance=float(position_tolerance),
        stage2_max_steps=round(config.stage2_max_steps * min(tighter ** 0.25, STEP_GROWTH_MAX)),
        stage2_short_pushes=max(config.stage2_short_pushes, SHORT_PUSHES if tighter > 1 else 0),
        orientation_tolerance_deg=float(orientation_tolerance_deg),
        stop_margin=min(config.stop_margin, STOP_SHARE * position_tolerance),
        stop_margin_deg=min(config.stop_margin_deg, STOP_SHARE_DEG * orientation_tolerance_deg),
        lookahead_target_position=min(config.lookahead_target_position, TARGET_SHARE * position_tolerance),
        lookahead_target_orientation_deg=min(config.lookahead_target_orientation_deg,
                                             TARGET_SHARE * orientation_tolerance_deg))
    out.check()
    return out


def tolerance_overrides(config: PlannerConfig, position_tolerance: float,
                        orientation_tolerance_deg: float) -> dict:
    """The PlannerConfig fields `with_tolerances` sets, as overrides ({field: value})."""
    out = with_tolerances(config, position_tolerance, orientation_tolerance_deg)
    names = ('position_tolerance', 'orientation_tolerance_deg', 'stop_margin', 'stop_margin_deg',
             'lookahead_target_position', 'lookahead_target_orientation_deg', 'stage2_max_steps',
             'stage2_short_pushes')
    return {n: getattr(out, n) for n in names}
