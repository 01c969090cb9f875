"""Object specifications: the YAML of docs/INTERFACES.md, validation, seeded randomisation, the library.

An `ObjectSpec` is pure data. Its footprint lives in the object's own frame (the frame of the
YAML vertices; for a circle, its centre). `pcom` is either 'random' or an offset [dx, dy] of the
physical centre of mass from the footprint's area centroid, in the object frame. `symmetry` is
the footprint's rotational symmetry about its centroid: an order n >= 1 (it looks the same after a
turn of 360/n deg; 1 = none, the default) or 'continuous' (a circle); a symmetry the footprint
does not have is refused.

Random PCOMs (`sample_pcom`) are drawn uniformly in the footprint's axis-aligned bounding box
shrunk by 10 % about its centre, and rejected unless they also lie inside the footprint's convex
hull shrunk by 10 % toward the centroid: a rigid body's centre of mass can never lie outside the
hull of its material, and the margin keeps it off the edge.
"""
from __future__ import annotations

import dataclasses
import pathlib

import numpy as np
import yaml

from push_sim import shapes

SHAPES = ('polygon', 'circle')
CIRCLE_SEGMENTS = 32
CONTINUOUS = 'continuous'
SYMMETRY_TOLERANCE = 1e-3     # m: a vertex turned by 360/n deg must land this close to a vertex


@dataclasses.dataclass(frozen=True)
class ObjectSpec:
    """One object of the library (docs/INTERFACES.md, 'Object specification')."""

    name: str
    shape: str
    height: float
    mass: float
    friction: float
    vertices: tuple = ()          # ((x, y), ...) for polygons, CCW, object frame (m)
    radius: float = 0.0           # for circles (m)
    pcom: object = 'random'       # 'random' or (dx, dy) from the centroid, object frame (m)
    symmetry: object = 1          # rotational symmetry order (int >= 1) or 'continuous'

    def footprint(self) -> np.ndarray:
        """The footprint polygon (N, 2) in the object frame (a 32-gon for a circle)."""
        if self.shape == 'circle':
            return shapes.circle_polygon(self.radius, CIRCLE_SEGMENTS)
        return np.asarray(self.vertices, dtype=float)

    def centroid(self) -> np.ndarray:
        """Area centroid of the footprint in the object frame (2,)."""
        if self.shape == 'circle':
            return np.zeros(2)
        return shapes.centroid(self.footprint())

    def pcom_offset(self) -> np.ndarray | None:
        """The fixed PCOM offset (2,), or None when the spec says 'random'."""
        return None if isinstance(self.pcom, str) else np.asarray(self.pcom, dtype=float)

    def symmetry_period(self) -> float:
        """The smallest turn (rad) that maps the footprint onto itself: 2 pi / order, 0 if continuous."""
        return 0.0 if self.symmetry == CONTINUOUS else 2 * np.pi / self.symmetry

    def to_dict(self) -> dict:
        """The YAML mapping of this spec (round-trips through `spec_from_dict`)."""
        d = {'name': self.name, 'shape': self.shape}
        if self.shape == 'circle':
            d['radius'] = float(self.radius)
        else:
            d['vertices'] = [[float(x), float(y)] for x, y in self.vertices]
        d.update(height=float(self.height), mass=float(self.mass), friction=float(self.friction),
                 pcom=self.pcom if isinstance(self.pcom, str) else [float(v) for v in self.pcom])
        if self.symmetry != 1:
            d['symmetry'] = self.symmetry
        return d


def _positive(d: dict, key: str, where: str) -> float:
    if key not in d:
        raise ValueError(f"{where}: missing '{key}'")
    try:
        value = float(d[key])
    except (TypeError, ValueError):
        raise ValueError(f"{where}: '{key}' must be a number, got {d[key]!r}") from None
    if not np.isfinite(value) or value <= 0:
        raise ValueError(f"{where}: '{key}' must be positive and finite, got {value}")
    return value


def spec_from_dict(d: dict) -> ObjectSpec:
    """Validate one YAML mapping and build its spec; ValueError names the problem."""
    if not isinstance(d, dict):
        raise ValueError(f'object entry must be a mapping, got {type(d).__name__}')
    name = str(d.get('name', '')).strip()
    if not name:
        raise ValueError("object without a 'name'")
    where = f"object '{name}'"
    shape = d.get('shape')
    if shape not in SHAPES:
        raise ValueError(f"{where}: shape must be one of {SHAPES}, got {shape!r}")
    common = dict(name=name, shape=shape, height=_positive(d, 'height', where),
                  mass=_positive(d, 'mass', where), friction=_positive(d, 'friction', where))
    if shape == 'circle':
        spec = ObjectSpec(radius=_positive(d, 'radius', where), **common)
    else:
        try:
            verts = np.asarray(d.get('vertices'), dtype=float)
        except (TypeError, ValueError):
            raise ValueError(f"{where}: 'vertices' must be a list of [x, y] pairs") from None
        if verts.ndim != 2 or verts.shape[1] != 2 or len(verts) < 3:
            raise ValueError(f"{where}: 'vertices' must be at least 3 [x, y] pairs")
        if not np.all(np.isfinite(verts)):
            raise ValueError(f"{where}: 'vertices' contain NaN or infinity")
        area = shapes.signed_area(verts)
        if abs(area) < 1e-6:
            raise ValueError(f"{where}: polygon area {abs(area):.2e} m^2 is (nearly) zero")
        if area < 0:
            raise ValueError(f"{where}: vertices must be counter-clockwise (they are clockwise)")
        if not shapes.is_simple(verts):
            raise ValueError(f"{where}: polygon edges cross (not a simple polygon)")
        spec = ObjectSpec(vertices=tuple(map(tuple, verts.tolist())), **common)
    pcom = d.get('pcom', 'random')
    if isinstance(pcom, str):
        if pcom != 'random':
            raise ValueError(f"{where}: pcom must be 'random' or [dx, dy], got {pcom!r}")
    else:
        try:
            off = np.asarray(pcom, dtype=float).reshape(2)
        except (TypeError, ValueError):
            raise ValueError(f"{where}: pcom must be 'random' or [dx, dy], got {pcom!r}") from None
        if not np.all(np.isfinite(off)):
            raise ValueError(f"{where}: pcom contains NaN or infinity")
        hull = shapes.convex_hull(spec.footprint())
        if not shapes.contains(hull, spec.centroid() + off):
            raise ValueError(f"{where}: pcom {off.tolist()} lies outside the footprint's hull")
        pcom = (float(off[0]), float(off[1]))
    return dataclasses.replace(spec, pcom=pcom, symmetry=_symmetry(spec, d.get('symmetry', 1), where))


def _symmetry(spec: ObjectSpec, value, where: str):
    """The validated `symmetry` of a spec: an int order >= 1 or 'continuous'."""
    if value == CONTINUOUS:
        if spec.shape != 'circle':
            raise ValueError(f"{where}: symmetry 'continuous' needs shape 'circle', got {spec.shape!r}")
        return CONTINUOUS
    if isinstance(value, bool) or not isinstance(value, int) or value < 1:
        raise ValueError(f"{where}: symmetry must be an integer order >= 1 or '{CONTINUOUS}', "
                         f"got {value!r}")
    if spec.shape == 'polygon' and value > 1:
        c = spec.centroid()
        verts = spec.footprint() - c
        a = 2 * np.pi / value
        turned = verts @ np.array([[np.cos(a), np.sin(a)], [-np.sin(a), np.cos(a)]])
        gap = np.linalg.norm(turned[:, None] - verts[None], axis=2).min(axis=1).max()
        if gap > SYMMETRY_TOLERANCE:
            raise ValueError(f"{where}: the footprint does not have symmetry {value}: turned by "
                             f"{360 / value:.1f} deg about its centroid, a vertex lands "
                             f"{gap * 1000:.1f} mm from every vertex")
    return value


def specs_from_yaml(text: str) -> list[ObjectSpec]:
    """Specs from YAML text: a document with an 'objects' list, a list, or one mapping."""
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as e:
        raise ValueError(f'invalid YAML: {e}') from None
    if isinstance(data, dict) and 'objects' in data:
        data = data['objects']
    if isinstance(data, dict):
        data = [data]
    if not isinstance(data, list) or not data:
        raise ValueError("YAML must hold an 'objects' list, a list of objects, or one object")
    specs = [spec_from_dict(d) for d in data]
    names = [s.name for s in specs]
    if len(set(names)) != len(names):
        raise ValueError(f'duplicate object names in {names}')
    return specs


def load_objects(path) -> list[ObjectSpec]:
    """All specs of an object YAML file."""
    path = pathlib.Path(path)
    try:
        return specs_from_yaml(path.read_text())
    except ValueError as e:
        raise ValueError(f'{path}: {e}') from None


LIBRARIES = ('train', 'novel', 'symmetric', 'validation')


def library_path(which: str = 'novel') -> pathlib.Path:
    """Path of one of the package's object library files (LIBRARIES)."""
    if which not in LIBRARIES:
        raise ValueError(f"library must be one of {LIBRARIES}, got {which!r}")
    source = pathlib.Path(__file__).resolve().parents[1] / 'objects' / f'{which}.yaml'
    if source.exists():
        return source
    from ament_index_python.packages import get_package_share_directory
    return pathlib.Path(get_package_share_directory('push_sim')) / 'objects' / f'{which}.yaml'


def sample_pcom(spec: ObjectSpec, rng: np.random.Generator, shrink: float = 0.1) -> np.ndarray:
    """A random PCOM offset (2,) from the centroid (see the module docstring)."""
    poly = spec.footprint()
    c = spec.centroid()
    lo, hi = poly.min(axis=0), poly.max(axis=0)
    mid, half = (lo + hi) / 2, (hi - lo) / 2 * (1 - shrink)
    hull = c + (shapes.convex_hull(poly) - c) * (1 - shrink)
    for _ in range(1000):
        p = rng.uniform(mid - half, mid + half)
        if shapes.contains(hull, p):
            return p - c
    return np.zeros(2)


def randomize(spec: ObjectSpec, rng: np.random.Generator,
              scale_range=(0.8, 1.2), aspect_range=(0.8, 1.25)) -> ObjectSpec:
    """A seeded variant: size x U(scale), aspect ratio x/y by U(aspect), and a concrete PCOM.

    Polygons are stretched about their centroid by s*sqrt(a) in x and s/sqrt(a) in y (area
    scales by s^2); a circle keeps its shape and scales its radius by s. A fixed PCOM offset
    is stretched with the shape; a 'random' one is drawn with `sample_pcom`. A polygon keeps its
    symmetry only where the stretched footprint still has it (else 1).
    """
    s = rng.uniform(*scale_range)
    a = rng.uniform(*aspect_range)
    if spec.shape == 'circle':
        new = dataclasses.replace(spec, radius=spec.radius * s)
        stretch = np.array([s, s])
    else:
        stretch = np.array([s * np.sqrt(a), s / np.sqrt(a)])
        c = spec.centroid()
        verts = c + (np.asarray(spec.vertices) - c) * stretch
        new = dataclasses.replace(spec, vertices=tuple(map(tuple, verts.tolist())))
        try:
            _symmetry(new, spec.symmetry, spec.name)
        except ValueError:
            new = dataclasses.replace(new, symmetry=1)
    offset = spec.pcom_offset()
    offset = sample_pcom(new, rng) if offset is None else offset * stretch
    return dataclasses.replace(new, pcom=(float(offset[0]), float(offset[1])))
