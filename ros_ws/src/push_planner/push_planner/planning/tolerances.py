"""A goal region as one input: the planner config at a position and orientation tolerance.

The planner stops `stop_margin` / `stop_margin_deg` inside the goal region (a margin for its
mask-based estimate) and its look-ahead aims at a target region inside it. Both are set for the
paper's region (5 cm, 10 deg: 5 mm and 2 deg, 2.5 cm and 5 deg); at a tighter region they would
leave nothing (or less than nothing) to stop in. `with_tolerances` keeps every other field and
scales those with the region: each is the configured value, or the given share of the
tolerance where that is smaller. At 5 cm / 10 deg nothing changes; at 1 cm / 3 deg the planner
stops 3 mm and 1.5 deg inside and aims for 5 mm and 1.5 deg. The shares were chosen on the
validation and training shapes (docs/ARCHITECTURE.md, "Stop margins, limits, tipping"): at 1 cm / 3 deg
the planner's false successes are nearly all in orientation (the tracked yaw off by up to about
2 deg), and an orientation margin of half the region instead of a third halved them on the
training shapes (4 to 2 of 180 trials) for 9 % more pushes.

A tighter region also takes more of the fine stage-2 pushes that the paper's limit (26) counts:
the limit grows with the fourth root of how many times tighter the region is (the tighter of
position and orientation), at most by STEP_GROWTH_MAX: 39 at 1 cm / 3 deg. On the validation
shapes at 1 cm / 3 deg, 40 instead of 26 turned the 2 step-limit failures of 100 trials into
successes for 1 % more pushes; the limit is no cap on the other trials.
"""
from __future__ import annotations

import dataclasses

from push_planner.planning.two_stage import PlannerConfig

PAPER_POSITION_TOLERANCE = 0.05      # m: the paper's goal region
PAPER_ORIENTATION_TOLERANCE_DEG = 10.0
STOP_SHARE = 0.3                     # the position stop margin is at most this share of the tolerance
STOP_SHARE_DEG = 0.5                 # ... the orientation one: the tracked yaw's error does not shrink
TARGET_SHARE = 0.5                   # the look-ahead's target region: at most this share of the region
STEP_GROWTH_MAX = 1.5               # the stage-2 step limit grows at most this much (the budget)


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
             'lookahead_target_position', 'lookahead_target_orientation_deg', 'stage2_max_steps')
    return {n: getattr(out, n) for n in names}
