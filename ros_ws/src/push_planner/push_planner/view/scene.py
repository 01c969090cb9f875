"""Scene entities of the view from plain values (m and rad in `table`): Foxglove's well-known
SceneEntity primitives, and the geometry behind them (the arrow of a push, the one-sigma disc of a
covariance). No ROS here."""
from __future__ import annotations

import math

import numpy as np
from foxglove.messages import (ArrowPrimitive, Color, CylinderPrimitive, LinePrimitive,
                               LinePrimitiveLineType, Point3, Pose, Quaternion, SceneEntity,
                               SceneEntityDeletion, SceneUpdate, SpherePrimitive, TextPrimitive,
                               Timestamp, Vector3)

from push_perception.contract import TABLE_FRAME

Z = 0.002                       # m above the table: drawn over the planner's markers (1 mm)
SHAFT, HEAD_LENGTH, HEAD = 0.004, 0.01, 0.008     # m: a push arrow's shaft and head, as /push/markers
DISC_THICKNESS = 0.001          # m
COLOURS = {
    'contour': (0.2, 0.4, 1.0, 0.9), 'pose': (0.2, 0.4, 1.0, 1.0), 'pcom': (0.9, 0.1, 0.9, 1.0),
    'disc': (0.9, 0.1, 0.9, 0.3), 'truth': (0.0, 0.0, 0.0, 1.0), 'push': (1.0, 0.1, 0.1, 1.0),
    'executed': (0.6, 0.3, 0.3, 0.6), 'refused': (1.0, 0.6, 0.0, 0.9), 'text': (1.0, 1.0, 1.0, 1.0),
}


def color(rgba) -> Color:
    r, g, b, a = (float(v) for v in rgba)
    return Color(r=r, g=g, b=b, a=a)


def timestamp(ns: int) -> Timestamp:
    return Timestamp(int(ns) // 10**9, int(ns) % 10**9)


def yaw_quaternion(yaw: float) -> Quaternion:
    return Quaternion(x=0.0, y=0.0, z=math.sin(yaw / 2), w=math.cos(yaw / 2))


def finite(*values) -> bool:
    return bool(np.all(np.isfinite(np.asarray(values, dtype=float))))


def arrow_geometry(start, end) -> tuple[float, float]:
    """(length, heading) of the arrow from start (x, y) to end (x, y)."""
    dx, dy = float(end[0]) - float(start[0]), float(end[1]) - float(start[1])
    return math.hypot(dx, dy), math.atan2(dy, dx)


def disc_radii(covariance) -> tuple[float, float]:
    """One-sigma radii (x, y) of a PoseWithCovariance's 6x6 row-major covariance (m^2 -> m);
    ValueError for a negative or non-finite variance."""
    cov = np.asarray(covariance, dtype=float).reshape(-1)
    if cov.size != 36:
        raise ValueError(f'covariance has {cov.size} entries, expected 36')
    xx, yy = cov[0], cov[7]
    if not finite(xx, yy) or xx < 0 or yy < 0:
        raise ValueError(f'covariance x-x {xx} and y-y {yy} must be finite variances >= 0')
    return math.sqrt(xx), math.sqrt(yy)


def entity(entity_id: str, stamp_ns: int, **primitives) -> SceneEntity:
    return SceneEntity(timestamp=timestamp(stamp_ns), frame_id=TABLE_FRAME, id=entity_id, **primitives)


def update(entities=(), deleted=()) -> SceneUpdate:
    """A SceneUpdate adding (replacing) `entities` and deleting the ids in `deleted`."""
    return SceneUpdate(entities=list(entities),
                       deletions=[SceneEntityDeletion(id=i) for i in deleted])


def line(points, rgba, closed: bool = False, thickness: float = 0.002, z: float = Z,
         segments: bool = False) -> LinePrimitive:
    """A line through points (x, y[, z]); closed: a loop; segments: pairs of points (a line list)."""
    kind = (LinePrimitiveLineType.LineList if segments else
            LinePrimitiveLineType.LineLoop if closed else LinePrimitiveLineType.LineStrip)
    pts = [Point3(x=float(p[0]), y=float(p[1]), z=float(p[2]) if len(p) > 2 else z) for p in points]
    return LinePrimitive(type=kind, thickness=thickness, points=pts, color=color(rgba),
                         pose=Pose(position=Vector3(), orientation=Quaternion(w=1.0)))


def arrow(start, end, rgba, z: float = Z, shaft: float = SHAFT, head: float = HEAD,
          head_length: float = HEAD_LENGTH) -> ArrowPrimitive:
    """An arrow with its tail at start and its tip at end (x, y); the head is at most half of it."""
    length, heading = arrow_geometry(start, end)
    head_length = min(head_length, length / 2)
    return ArrowPrimitive(
        pose=Pose(position=Vector3(x=float(start[0]), y=float(start[1]), z=z),
                  orientation=yaw_quaternion(heading)),
        shaft_length=length - head_length, shaft_diameter=shaft, head_length=head_length,
        head_diameter=head, color=color(rgba))


def sphere(xy, diameter: float, rgba, z: float = Z) -> SpherePrimitive:
    return SpherePrimitive(pose=Pose(position=Vector3(x=float(xy[0]), y=float(xy[1]), z=z),
                                     orientation=Quaternion(w=1.0)),
                           size=Vector3(x=diameter, y=diameter, z=diameter), color=color(rgba))


def disc(xy, radii, rgba, z: float = Z) -> CylinderPrimitive:
    """A flat elliptic disc at xy with radii (x, y)."""
    return CylinderPrimitive(pose=Pose(position=Vector3(x=float(xy[0]), y=float(xy[1]), z=z),
                                       orientation=Quaternion(w=1.0)),
                             size=Vector3(x=2 * radii[0], y=2 * radii[1], z=DISC_THICKNESS),
                             bottom_scale=1.0, top_scale=1.0, color=color(rgba))


def text(xy, words: str, rgba=COLOURS['text'], z: float = 0.05, size: float = 14.0) -> TextPrimitive:
    return TextPrimitive(pose=Pose(position=Vector3(x=float(xy[0]), y=float(xy[1]), z=z),
                                   orientation=Quaternion(w=1.0)),
                         billboard=True, font_size=size, scale_invariant=True, color=color(rgba),
                         text=words)


def pcom_entity(stamp_ns: int, xy, radii=None) -> SceneEntity:
    """The PPE's PCOM estimate: a dot, and its one-sigma disc when radii are known."""
    return entity('pcom/estimate', stamp_ns, spheres=[sphere(xy, 0.008, COLOURS['pcom'])],
                  cylinders=[disc(xy, radii, COLOURS['disc'])] if radii is not None else [])


def pose_entity(stamp_ns: int, xy, yaw: float, length: float = 0.05) -> SceneEntity:
    """The tracked object pose: a dot at the VCOM and an arrow along the tracked yaw."""
    tip = (xy[0] + length * math.cos(yaw), xy[1] + length * math.sin(yaw))
    return entity('object/pose', stamp_ns, spheres=[sphere(xy, 0.006, COLOURS['pose'])],
                  arrows=[arrow(xy, tip, COLOURS['pose'], shaft=0.002, head=0.006, head_length=0.008)])
