"""bench_vcom: the VCOM error it measures stays inside the planner's default stop margin."""
import json

from push_planner.bench import bench_vcom
from push_planner.planning.two_stage import PlannerConfig


def test_the_default_stop_margin_covers_the_vcom_error(capsys):
    assert bench_vcom.main(['--poses', '2']) == 0
    rows = {r['name']: r['value'] for r in map(json.loads, capsys.readouterr().out.splitlines())}
    assert 0.0 < rows['vcom_error_mean_mm'] <= rows['vcom_error_p95_mm'] <= rows['vcom_error_max_mm']
    assert rows['vcom_error_max_mm'] < 1000 * PlannerConfig().stop_margin == rows['planner_stop_margin_mm']
