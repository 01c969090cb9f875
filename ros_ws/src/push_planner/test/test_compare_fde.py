"""compare_fde: the difference is paired push by push; two models must see the same pushes, so an
FDE compared with itself differs by exactly zero on every object."""
import numpy as np
import pytest

from push_planner.bench import compare_fde


def test_comparison_lines_pair_push_by_push_and_refuse_unequal_pushes():
    a = {'box': np.array([4.0, 9.0, 1.0]), 'disk': np.array([16.0])}
    b = {'box': np.array([1.0, 9.0, 1.0]), 'disk': np.array([4.0])}
    lines = compare_fde.comparison_lines(a, b)
    assert [line.split()[0] for line in lines] == ['box', 'disk', 'all']
    assert '+1.0 [' in lines[0] and '+12.0 [' in lines[1] and 'over 4 pushes' in lines[2]
    assert 'RMS turn error  4.00 vs  2.00 deg' in lines[1]
    with pytest.raises(ValueError, match='same pushes'):
        compare_fde.comparison_lines({'box': np.ones(2)}, {'box': np.ones(3)})


def test_the_shipped_fde_against_itself_differs_by_zero_on_the_same_pushes(capsys):
    assert compare_fde.main(['--models', 'models', '--baseline', 'models', '--poses', '1',
                             '--pushes', '3', '--library', 'novel']) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0].startswith('models (a) against models (b), novel library')
    assert all('squared error    +0.0 [+0.0, +0.0]' in line for line in out[1:])
    assert len(out) == 1 + 4 + 1 and all('over 0 pushes' not in line for line in out)
