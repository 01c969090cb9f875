"""bench_symmetry: one bench line per object and reading, the orders read adding up to the poses."""
import json

from push_planner.bench import bench_symmetry


def test_every_object_gets_both_readings(capsys):
    assert bench_symmetry.main(['--poses', '3']) == 0
    rows = [json.loads(line) for line in capsys.readouterr().out.splitlines()]
    per_object = [r for r in rows if 'orders_read' in r]
    assert len(per_object) == 2 * 22                     # train 9, validation 10, symmetric 3
    assert all(sum(r['orders_read'].values()) == 3 and 0.0 <= r['value'] <= 1.0 for r in per_object)
    disc = {r['name'].rsplit(' ', 1)[-1]: r for r in per_object if 'symmetric/disc' in r['name']}
    assert disc['corrected']['orders_read'] == {'0': 3} and disc['corrected']['value'] == 1.0
    assert [r['name'] for r in rows[-2:]] == [f'symmetry read right, mean over objects ({k})'
                                              for k in ('raw', 'corrected')]
