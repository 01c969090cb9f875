"""Object YAML: validation, the libraries, seeded randomisation and PCOM sampling."""
import numpy as np
import pytest

from push_sim import objects, shapes


def _lib(which):
    return objects.load_objects(objects.library_path(which))


def test_libraries_match_the_brief():
    train, novel = _lib('train'), _lib('novel')
    assert len(train) == 9 and len(novel) == 4
    assert not {s.name for s in train} & {s.name for s in novel}
    for spec in train + novel:
        size = np.ptp(spec.footprint(), axis=0).max()
        assert 0.06 <= size <= 0.14, spec.name
        assert 0.03 <= spec.height <= 0.05 and 0.2 <= spec.mass <= 0.6


def test_design_md_example_parses():
    specs = objects.specs_from_yaml("""
objects:
  - {name: l_block, shape: polygon, height: 0.04, mass: 0.3, friction: 0.5, pcom: random,
     vertices: [[0.0, 0.0], [0.08, 0.0], [0.08, 0.03], [0.03, 0.03], [0.03, 0.07], [0.0, 0.07]]}
  - {name: puck, shape: circle, radius: 0.04, height: 0.03, mass: 0.2, friction: 0.4,
     pcom: [0.01, -0.005]}
""")
    assert [s.name for s in specs] == ['l_block', 'puck']
    assert specs[1].pcom == (0.01, -0.005)
    assert objects.specs_from_yaml(objects.yaml.safe_dump(specs[0].to_dict()))[0] == specs[0]


@pytest.mark.parametrize('patch, message', [
    ({'vertices': [[0, 0], [0, 0.05], [0.05, 0]]}, 'counter-clockwise'),
    ({'vertices': [[0, 0], [0.1, 0], [0.1, 0.1], [0.05, -0.05], [0, 0.1]]},
     'not a simple polygon'),
    ({'mass': -1}, "'mass' must be positive"),
    ({'shape': 'cone'}, 'shape must be one of'),
    ({'pcom': [0.5, 0.0]}, 'outside'),
    ({'pcom': 'middle'}, "pcom must be 'random'"),
])
def test_invalid_specs_name_their_problem(patch, message):
    d = {'name': 'tri', 'shape': 'polygon', 'vertices': [[0, 0], [0.05, 0], [0, 0.05]],
         'height': 0.03, 'mass': 0.3, 'friction': 0.5, **patch}
    with pytest.raises(ValueError, match=message):
        objects.spec_from_dict(d)


def test_randomize_is_seeded_and_within_ranges():
    spec = {s.name: s for s in _lib('train')}['l_block']
    a = objects.randomize(spec, np.random.default_rng(3))
    assert a == objects.randomize(spec, np.random.default_rng(3))
    area0 = shapes.signed_area(spec.footprint())
    for seed in range(20):
        r = objects.randomize(spec, np.random.default_rng(seed))
        ratio = shapes.signed_area(r.footprint()) / area0
        assert 0.8 ** 2 - 1e-9 <= ratio <= 1.2 ** 2 + 1e-9
        hull = shapes.convex_hull(r.footprint())
        assert shapes.contains(hull, r.centroid() + np.asarray(r.pcom))


def test_sample_pcom_spreads_inside_the_hull():
    spec = {s.name: s for s in _lib('train')}['triangle']
    rng = np.random.default_rng(0)
    pts = np.array([spec.centroid() + objects.sample_pcom(spec, rng) for _ in range(200)])
    hull = shapes.convex_hull(spec.footprint())
    assert all(shapes.contains(hull, p) for p in pts)
    assert np.ptp(pts, axis=0).min() > 0.03            # spread over the shape, not a point


def test_yaml_syntax_errors_are_value_errors():
    with pytest.raises(ValueError, match='invalid YAML'):
        objects.specs_from_yaml('objects: [{name: a,')
