"""scripts/far_pcom_objects.py: every object of a library, its PCOM placed far toward the hull."""
import importlib.util
import pathlib

import numpy as np

from push_sim import shapes
from push_sim.objects import library_path, load_objects

_SCRIPT = pathlib.Path(__file__).resolve().parents[4] / 'scripts' / 'far_pcom_objects.py'


_SPEC = importlib.util.spec_from_file_location('far_pcom_objects', _SCRIPT)
far = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(far)


def test_hull_reach_of_a_square():
    square = np.array([[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]])
    assert far.hull_reach(square, np.zeros(2), np.array([1.0, 0.0])) == 1.0
    assert abs(far.hull_reach(square, np.zeros(2), np.array([1.0, 1.0]) / np.sqrt(2)) - np.sqrt(2)) < 1e-9
    assert far.hull_reach(square, np.array([0.5, 0.0]), np.array([-1.0, 0.0])) == 1.5


def test_the_written_library_loads_with_far_pcoms(tmp_path):
    out = tmp_path / 'far.yaml'
    far.main(['--objects', 'validation', '--directions', '3', '--fraction', '0.7', '--out', str(out)])
    specs, source = load_objects(out), load_objects(library_path('validation'))
    assert len(specs) == 3 * len(source)
    for spec in specs:
        base = next(s for s in source if spec.name.startswith(s.name + '_far'))
        assert spec.footprint().tolist() == base.footprint().tolist() and spec.symmetry == base.symmetry
        hull = shapes.convex_hull(spec.footprint())
        off = spec.pcom_offset()
        reach = far.hull_reach(hull, spec.centroid(), off / np.linalg.norm(off))
        assert abs(np.linalg.norm(off) - 0.7 * reach) < 2e-4     # offsets are rounded to 0.1 mm
