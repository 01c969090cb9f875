"""The two planners, as PlannerConfig presets: the paper's method and this project's `full`.

`paper`: the seed paper's hybrid 2-stage method (greedy stage 1, one-step CAP + FDE stage 2 toward
a bounded sub-goal). `full`: stage 1 that chooses between lines beside the PCOM, toward the goal and
30 and 60 deg to either side of it, by the look-ahead's cost-to-go of the predicted pose (after 15
stage-1 pushes, by the look-ahead itself; farther than 10 cm from the goal, the yaw weighs less in
both), the look-ahead stage 2 on CAP and uniform roots, the
tracked, symmetry-aware orientation, the push memory and the PCOM fit of docs/ARCHITECTURE.md ("The
two planners"). The planner node runs the preset named by its `planner` parameter; other parameters
override single fields.
"""
from __future__ import annotations

import dataclasses

from push_planner.planning.two_stage import PlannerConfig

PRESETS: dict[str, dict] = {
    'paper': {},
    'full': {'track_yaw': True, 'stage2_search': 'lookahead', 'stage1_lateral_offset': 0.01,
             'stage1_lateral_lines': 4, 'stage1_choice': 'cost', 'stage1_side_directions_deg': 30.0,
             'stage1_side_directions': 2, 'stage1_lookahead_after': 15, 'stage1_yaw_distance': 0.10,
             'push_memory': True,
             'lookahead_uniform_roots': 100, 'pcom_fit': True},
}
DEFAULT_PLANNER = 'full'


def parse_overrides(items) -> dict:
    """{field: value} from FIELD=VALUE strings, each value read as its PlannerConfig field's type
    (bool: true/false); ValueError for an unknown field or a value of the wrong type."""
    types = {f.name: type(f.default) for f in dataclasses.fields(PlannerConfig)}
    out = {}
    for item in items:
        name, sep, text = item.partition('=')
        if not sep or name not in types:
            raise ValueError(f'{item!r}: expected FIELD=VALUE with a PlannerConfig field '
                             f"({', '.join(sorted(types))})")
        if name in ('candidates', 'candidate_source', 'seed'):
            raise ValueError(f'{name} is set by --candidates, the method and --seed')
        kind = types[name]
        if kind is bool:
            if text.lower() not in ('true', 'false'):
                raise ValueError(f'{name}: expected true or false, got {text!r}')
            out[name] = text.lower() == 'true'
        else:
            try:
                out[name] = kind(text)
            except ValueError:
                raise ValueError(f'{name}: expected a {kind.__name__}, got {text!r}') from None
    return out


def preset_config(name: str, **overrides) -> PlannerConfig:
    """The PlannerConfig of a preset with some fields overridden; ValueError for an unknown name."""
    if name not in PRESETS:
        raise ValueError(f"planner must be one of {', '.join(PRESETS)}, got {name!r}")
    config = dataclasses.replace(PlannerConfig(), **{**PRESETS[name], **overrides})
    config.check()
    return config
