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


def test_symmetric_and_validation_libraries():
    symmetric, validation = _lib('symmetric'), _lib('validation')
    assert {s.name: s.symmetry for s in symmetric} == {'long_box': 2, 'square': 4,
                                                         'disc': 'continuous'}
    assert [s.symmetry_period() for s in symmetric] == pytest.approx([np.pi, np.pi / 2, 0.0])
    assert 5 <= len(validation) <= 10
    others = {s.name for s in _lib('train') + _lib('novel') + symmetric}
    assert not {s.name for s in validation} & others
    for spec in symmetric + validation:
        size = np.ptp(spec.footprint(), axis=0).max()
        assert 0.06 <= size <= 0.14, spec.name
        assert 0.03 <= spec.height <= 0.05 and 0.2 <= spec.mass <= 0.6
        assert objects.spec_from_dict(spec.to_dict()) == spec


def test_symmetry_defaults_to_none_and_the_footprint_must_have_it():
    box = {'name': 'box', 'shape': 'polygon', 'height': 0.03, 'mass': 0.3, 'friction': 0.5,
           'vertices': [[-0.06, -0.02], [0.06, -0.02], [0.06, 0.02], [-0.06, 0.02]]}
    assert objects.spec_from_dict(box).symmetry == 1
    assert 'symmetry' not in objects.spec_from_dict(box).to_dict()
    assert objects.spec_from_dict({**box, 'symmetry': 2}).symmetry == 2
    with pytest.raises(ValueError, match='does not have symmetry 4'):
        objects.spec_from_dict({**box, 'symmetry': 4})       # a long box is not a square
    with pytest.raises(ValueError, match="needs shape 'circle'"):
        objects.spec_from_dict({**box, 'symmetry': 'continuous'})
    for bad in (0, -2, 2.5, True, 'round', None):
        with pytest.raises(ValueError, match='integer order >= 1'):
            objects.spec_from_dict({**box, 'symmetry': bad})
    disc = {'name': 'disc', 'shape': 'circle', 'radius': 0.04, 'height': 0.03, 'mass': 0.3,
            'friction': 0.5, 'symmetry': 'continuous'}
    assert objects.spec_from_dict(disc).symmetry_period() == 0.0


def test_randomize_keeps_symmetry_only_where_the_variant_has_it():
    square = {s.name: s for s in _lib('symmetric')}['square']
    kept = [objects.randomize(square, np.random.default_rng(s)).symmetry for s in range(10)]
    assert set(kept) == {1}                  # a stretched square is no square
    disc = {s.name: s for s in _lib('symmetric')}['disc']
    assert objects.randomize(disc, np.random.default_rng(0)).symmetry == 'continuous'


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
