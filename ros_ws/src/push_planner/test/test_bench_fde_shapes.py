"""bench_fde_shapes: the shipped FDE, measured against the simulator, beats predicting no change
on every library, and the benchmark reports every library and object."""
import json

from push_planner.bench import bench_fde_shapes
from push_sim.objects import library_path, load_objects


def test_the_fde_predicts_turns_better_than_no_turn_on_every_library(capsys):
    assert bench_fde_shapes.main(['--poses', '1', '--pushes', '4']) == 0
    rows = {r['name']: r['value'] for r in map(json.loads, capsys.readouterr().out.splitlines())}
    for lib in bench_fde_shapes.LIBRARIES:
        assert rows[f'fde_pushes_{lib}'] >= 2 * len(load_objects(library_path(lib)))
        assert {f'fde_turn_rms_error_{lib}/{spec.name}' for spec in load_objects(library_path(lib))} <= set(rows)
        assert 0.0 < rows[f'fde_turn_rms_error_{lib}'] < 0.8 * rows[f'observed_turn_rms_{lib}']
        assert 0.0 < rows[f'fde_move_rms_error_{lib}'] < 0.6 * rows[f'observed_move_rms_{lib}']
    assert rows['planner_yaw_window_half_width'] == 8.0
