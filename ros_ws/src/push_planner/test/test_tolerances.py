"""The goal region as an input: planning/tolerances.py, evaluate's flags and the scoring at it."""
import math

import pytest

from push_planner.evaluation import evaluate, metrics
from push_planner.planning.presets import preset_config
from push_planner.planning.tolerances import tolerance_overrides, with_tolerances


def test_the_paper_region_keeps_the_presets_margins():
    full = preset_config('full')
    assert with_tolerances(full, 0.05, 10.0) == full


def test_a_tight_region_scales_the_margins_and_the_look_ahead_target():
    tight = with_tolerances(preset_config('full'), 0.01, 3.0)
    assert (tight.position_tolerance, tight.orientation_tolerance_deg) == (0.01, 3.0)
    assert tight.stop_margin == pytest.approx(0.003) and tight.stop_margin_deg == pytest.approx(1.2)
    assert tight.lookahead_target_position == pytest.approx(0.005)
    assert tight.lookahead_target_orientation_deg == pytest.approx(1.5)
    assert tight.stage2_max_steps == 39                       # 26 x 5 ** (1/4)
    assert tight.stage2_search == 'lookahead'                 # the rest stays
    assert with_tolerances(preset_config('full'), 0.001, 3.0).stage2_max_steps == 39   # at most 1.5 x
    assert with_tolerances(preset_config('full'), 0.1, 20.0).stage2_max_steps == 26    # never fewer
    small = with_tolerances(preset_config('full', stop_margin=0.001), 0.01, 3.0)
    assert small.stop_margin == 0.001                          # a smaller configured margin is kept


@pytest.mark.parametrize('pos, deg', [(0.0, 3.0), (0.01, -1.0), (math.nan, 3.0), (0.01, math.inf)])
def test_a_bad_region_is_refused(pos, deg):
    with pytest.raises(ValueError, match='tolerance'):
        with_tolerances(preset_config('full'), pos, deg)


def test_evaluate_flags_set_the_planner_and_the_scoring():
    args = evaluate.parse_args(['--position-tolerance', '0.01', '--orientation-tolerance', '3'])
    assert args.tolerance == (0.01, 3.0)
    assert args.overrides == tolerance_overrides(preset_config('full'), 0.01, 3.0)
    paper = evaluate.parse_args([])
    assert paper.tolerance == (0.05, 10.0) and paper.overrides == {}
    both = evaluate.parse_args(['--method', 'paper,full', '--position-tolerance', '0.02',
                                '--set', 'lookahead_beam=4'])
    assert 'stop_margin' not in both.overrides and both.overrides['lookahead_beam'] == 4
    assert both.overrides['lookahead_target_position'] == pytest.approx(0.01)


@pytest.mark.parametrize('argv', [['--set', 'position_tolerance=0.01'], ['--position-tolerance', '0'],
                                  ['--orientation-tolerance', '-3']])
def test_evaluate_refuses_a_region_set_twice_or_bad(argv, capsys):
    with pytest.raises(SystemExit):
        evaluate.parse_args(argv)
    assert 'tolerance' in capsys.readouterr().err


def test_a_record_is_scored_at_its_region():
    near = metrics.TrialRecord((0.0, 0.0, 0.0), (0.1, 0.0, 0.0), (0.092, 0.0, math.radians(2.5)))
    assert metrics.succeeded(near)                             # 8 mm, 2.5 deg inside 5 cm, 10 deg
    near.tolerance = (0.01, 3.0)
    assert metrics.succeeded(near)
    near.tolerance = (0.005, 3.0)
    assert not metrics.succeeded(near)
    assert metrics.succeeded(near, 0.05, 10.0)                 # an explicit region wins
    assert metrics.asked(near) == (False, True)                # began 10 cm away, 0 deg
