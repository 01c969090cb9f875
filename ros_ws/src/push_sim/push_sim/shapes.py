"""Planar polygon geometry for object footprints (numpy only, no physics, no ROS).

Polygons are (N, 2) arrays of vertices in metres, counter-clockwise, simple (convex or not).
`convex_decomposition` splits a simple polygon into convex parts by ear-clipping triangulation
followed by Hertel-Mehlhorn merging (drop a diagonal whenever the union stays convex), which
gives at most four times the minimum number of convex parts.
"""
import numpy as np

_EPS = 1e-12


def signed_area(poly: np.ndarray) -> float:
    """Shoelace area: positive for counter-clockwise vertices."""
    x, y = poly[:, 0], poly[:, 1]
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def centroid(poly: np.ndarray) -> np.ndarray:
    """Area centroid (2,) of a simple polygon."""
    x, y = poly[:, 0], poly[:, 1]
    xn, yn = np.roll(x, -1), np.roll(y, -1)
    cross = x * yn - xn * y
    area = 0.5 * np.sum(cross)
    return np.array([np.sum((x + xn) * cross), np.sum((y + yn) * cross)]) / (6.0 * area)


def second_moments(poly: np.ndarray) -> tuple[float, float, float]:
    """Area moments about the centroid: (int x^2 dA, int y^2 dA, int x*y dA), in m^4."""
    c = centroid(poly)
    p = poly - c
    x, y = p[:, 0], p[:, 1]
    xn, yn = np.roll(x, -1), np.roll(y, -1)
    cross = x * yn - xn * y
    ixx = np.sum(cross * (x * x + x * xn + xn * xn)) / 12.0
    iyy = np.sum(cross * (y * y + y * yn + yn * yn)) / 12.0
    ixy = np.sum(cross * (x * yn + 2 * x * y + 2 * xn * yn + xn * y)) / 24.0
    return float(ixx), float(iyy), float(ixy)


def circle_polygon(radius: float, n: int = 32) -> np.ndarray:
    """A regular n-gon (counter-clockwise) inscribed in a circle centred at the origin."""
    t = np.linspace(0.0, 2 * np.pi, n, endpoint=False)
    return radius * np.stack([np.cos(t), np.sin(t)], axis=1)


def _cross(o, a, b) -> float:
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


def remove_collinear(poly: np.ndarray, tol: float = 1e-9) -> np.ndarray:
    """The polygon without vertices that lie on the line through their neighbours."""
    keep = [i for i in range(len(poly))
            if abs(_cross(poly[i - 1], poly[i], poly[(i + 1) % len(poly)])) > tol]
    return poly[keep]


def _segments_intersect(p1, p2, q1, q2) -> bool:
    d1, d2 = _cross(q1, q2, p1), _cross(q1, q2, p2)
    d3, d4 = _cross(p1, p2, q1), _cross(p1, p2, q2)
    return (d1 * d2 < 0) and (d3 * d4 < 0)


def is_simple(poly: np.ndarray) -> bool:
    """True if no two non-adjacent edges cross (O(N^2), fine for footprints)."""
    n = len(poly)
    for i in range(n):
        a1, a2 = poly[i], poly[(i + 1) % n]
        for j in range(i + 2, n):
            if i == 0 and j == n - 1:
                continue
            if _segments_intersect(a1, a2, poly[j], poly[(j + 1) % n]):
                return False
    return True


def is_convex(poly: np.ndarray) -> bool:
    """True for a counter-clockwise polygon whose every turn is a left turn (or straight)."""
    n = len(poly)
    return all(_cross(poly[i - 1], poly[i], poly[(i + 1) % n]) >= -_EPS for i in range(n))


def _in_triangle(p, a, b, c) -> bool:
    return _cross(a, b, p) >= -_EPS and _cross(b, c, p) >= -_EPS and _cross(c, a, p) >= -_EPS


def triangulate(poly: np.ndarray) -> list[list[int]]:
    """Ear-clipping triangulation of a simple CCW polygon: vertex index triples (CCW)."""
    idx = list(range(len(poly)))
    tris = []
    while len(idx) > 3:
        n = len(idx)
        for k in range(n):
            i0, i1, i2 = idx[k - 1], idx[k], idx[(k + 1) % n]
            a, b, c = poly[i0], poly[i1], poly[i2]
            if _cross(a, b, c) <= _EPS:
                continue
            if any(_in_triangle(poly[j], a, b, c) for j in idx if j not in (i0, i1, i2)):
                continue
            tris.append([i0, i1, i2])
            del idx[k]
            break
        else:
            raise ValueError('polygon could not be triangulated (not simple or not CCW)')
    tris.append(idx)
    return tris


def _merge(p: list[int], q: list[int]):
    """Union of two CCW index polygons sharing exactly one edge, or None if they don't."""
    for a in range(len(p)):
        i, j = p[a], p[(a + 1) % len(p)]
        for b in range(len(q)):
            if q[b] == j and q[(b + 1) % len(q)] == i:
                p_rot = p[a + 1:] + p[:a + 1]          # j ... i
                q_rot = q[b + 1:] + q[:b + 1]          # i ... j
                return p_rot + q_rot[1:-1]
    return None


def convex_decomposition(poly: np.ndarray) -> list[np.ndarray]:
    """Convex parts (each an (M, 2) CCW array) whose union is the simple CCW polygon `poly`."""
    poly = remove_collinear(np.asarray(poly, dtype=float))
    if is_convex(poly):
        return [poly]
    parts = triangulate(poly)
    merged = True
    while merged:
        merged = False
        for a in range(len(parts)):
            for b in range(a + 1, len(parts)):
                union = _merge(parts[a], parts[b])
                if union is not None and is_convex(poly[union]):
                    parts[a] = union
                    del parts[b]
                    merged = True
                    break
            if merged:
                break
    return [remove_collinear(poly[p]) for p in parts]


def convex_hull(points: np.ndarray) -> np.ndarray:
    """Counter-clockwise convex hull (Andrew's monotone chain)."""
    pts = sorted(map(tuple, np.asarray(points, dtype=float)))
    if len(pts) < 3:
        return np.array(pts)

    def half(seq):
        out = []
        for p in seq:
            while len(out) >= 2 and _cross(out[-2], out[-1], p) <= _EPS:
                out.pop()
            out.append(p)
        return out[:-1]

    return np.array(half(pts) + half(reversed(pts)))


def contains(poly: np.ndarray, point) -> bool:
    """Even-odd point-in-polygon test."""
    x, y = float(point[0]), float(point[1])
    inside = False
    n = len(poly)
    for i in range(n):
        (x1, y1), (x2, y2) = poly[i], poly[(i + 1) % n]
        if (y1 > y) != (y2 > y) and x < x1 + (y - y1) * (x2 - x1) / (y2 - y1):
            inside = not inside
    return inside


def distance_to_boundary(poly: np.ndarray, point) -> float:
    """Distance from a point to the polygon's boundary (m)."""
    p = np.asarray(point, dtype=float)
    a, b = poly, np.roll(poly, -1, axis=0)
    ab = b - a
    t = np.clip(np.sum((p - a) * ab, axis=1) / np.maximum(np.sum(ab * ab, axis=1), _EPS), 0, 1)
    return float(np.min(np.linalg.norm(a + t[:, None] * ab - p, axis=1)))
