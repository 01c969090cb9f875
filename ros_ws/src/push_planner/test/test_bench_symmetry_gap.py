"""bench_symmetry_gap: a mean and a spread per symmetric turn of every symmetric training and
validation object, near zero for these truly symmetric shapes."""
import json

from push_planner.bench import bench_symmetry_gap


def test_every_symmetric_turn_gets_a_mean_and_a_spread(capsys):
    assert bench_symmetry_gap.main(['--pairs', '2']) == 0
    rows = [json.loads(line) for line in capsys.readouterr().out.splitlines()]
    turns = {r['name'].split(': ', 1)[1] for r in rows}
    assert len(turns) == 1 + 3 + 3 + 1 + 1 + 1       # box_long, box_square, cross, ellipse, thin_bar, z_block
    assert len(rows) == 2 * len(turns)
    assert 'train/box_square, turn 90 deg' in turns and 'validation/z_block, turn 180 deg' in turns
    spreads = [r['value'] for r in rows if r['name'].startswith('symmetry gap spread')]
    means = [r['value'] for r in rows if r['name'].startswith('symmetry gap mean')]
    assert all(s >= 0 for s in spreads) and all(abs(m) < 0.1 for m in means)
