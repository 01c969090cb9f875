"""The two planners, as PlannerConfig presets: the paper's method and this project's `full`.

`paper`: the seed paper's hybrid 2-stage method (greedy stage 1, one-step CAP + FDE stage 2 toward
a bounded sub-goal). `full`: stage 1 that chooses between lines beside the PCOM, the look-ahead
stage 2 on CAP and uniform roots, the tracked, symmetry-aware orientation and the push memory of
docs/ARCHITECTURE.md ("The two planners"). The planner node runs
the preset named by its `planner` parameter; other parameters override single fields.
"""
from __future__ import annotations

import dataclasses

from push_planner.planning.two_stage import PlannerConfig

PRESETS: dict[str, dict] = {
    'paper': {},
    'full': {'track_yaw': True, 'stage2_search': 'lookahead', 'stage1_lateral_offset': 0.005,
             'push_memory': True, 'lookahead_uniform_roots': 100},
}
DEFAULT_PLANNER = 'full'


def preset_config(name: str, **overrides) -> PlannerConfig:
    """The PlannerConfig of a preset with some fields overridden; ValueError for an unknown name."""
    if name not in PRESETS:
        raise ValueError(f"planner must be one of {', '.join(PRESETS)}, got {name!r}")
    config = dataclasses.replace(PlannerConfig(), **PRESETS[name], **overrides)
    config.check()
    return config
