"""bench_stage1_lines: on stage 1's lines the FDE beats predicting no turn, and a PCOM 12 mm off
costs it accuracy."""
import json

from push_planner.bench import bench_stage1_lines


def test_the_fde_predicts_stage1_lines_worse_with_a_wrong_pcom(capsys):
    assert bench_stage1_lines.main(['--libraries', 'train', '--poses', '1']) == 0
    rows = {r['name']: r['value'] for r in map(json.loads, capsys.readouterr().out.splitlines())}
    assert rows['stage1_lines_train'] >= 100            # 9 objects, tens of lines each
    true_pcom = rows['stage1_fde_turn_rms_error_train/true_pcom']
    assert 0.0 < true_pcom < 0.6 * rows['stage1_observed_turn_rms_train']
    assert rows['stage1_fde_turn_rms_error_train/pcom_12mm_off'] > true_pcom
    assert (rows['stage1_fde_progress_rms_error_train/pcom_12mm_off']
            > rows['stage1_fde_progress_rms_error_train/true_pcom'] > 0.0)
