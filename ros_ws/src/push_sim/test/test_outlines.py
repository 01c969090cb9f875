"""Random outlines: valid object YAML, seeded, within the library's size and mass ranges."""
import numpy as np
import yaml

from push_sim import objects
from push_sim.outlines import main, random_outlines


def test_outlines_are_valid_objects_in_the_library_ranges(tmp_path):
    out = tmp_path / 'outlines.yaml'
    main(['--count', '40', '--seed', '7', '--out', str(out)])
    specs = objects.load_objects(out)          # refuses clockwise, crossing or degenerate outlines
    assert len(specs) == 40 and len({s.name for s in specs}) == 40
    for spec in specs:
        size = np.ptp(spec.footprint(), axis=0).max()
        assert 0.06 - 1e-4 <= size <= 0.14 + 1e-4, spec.name
        assert 0.03 <= spec.height <= 0.05 and 0.2 <= spec.mass <= 0.6 and spec.pcom == 'random'
    counts = {len(s.vertices) for s in specs}
    assert 28 in counts and counts & set(range(3, 9))     # smooth and polygonal ones


def test_outlines_are_seeded():
    assert random_outlines(6, 1) == random_outlines(6, 1)
    assert random_outlines(6, 1) != random_outlines(6, 2)
    assert yaml.safe_load(yaml.safe_dump({'objects': random_outlines(2, 1)}))['objects'][0]['name'] == 'outline_000'
