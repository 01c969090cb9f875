"""bench_pcom_fit: the PCOM fit's error against the spread it reports, from real episodes."""
import json

from push_planner.bench import bench_pcom_fit


def test_the_error_and_the_spread_come_from_the_same_decisions(capsys):
    assert bench_pcom_fit.main(['--trials', '1']) == 0
    rows = {(r := json.loads(line))['name']: r['value'] for line in capsys.readouterr().out.splitlines()}
    assert rows['pcom fit: decisions with a spread'] >= 10          # one trial per validation shape
    error, spread = rows['pcom fit: RMS error'], rows['pcom fit: RMS reported spread']
    assert error > 0 and spread > 0
    assert abs(rows['pcom fit: RMS error / RMS reported spread'] - error / spread) < 1e-3
    assert abs(rows['pcom fit: RMS error / RMS posterior spread']
               - 2.0 * rows['pcom fit: RMS error / RMS reported spread']) < 1e-3
    assert 0.0 <= rows['pcom fit: errors inside the one-sigma disc'] <= 1.0
