"""The distance between two convex point sets, exactly and independently of spec.clearance
(which offsets facet planes): the origin's distance to the surface triangles of their Minkowski
difference.  Used as the oracle of the setback tests."""

import numpy as np
from scipy.spatial import ConvexHull


def _segment_distance(p, a, b):
    t = np.clip((p - a) @ (b - a) / ((b - a) @ (b - a)), 0.0, 1.0)
    return float(np.linalg.norm(p - (a + t * (b - a))))


def _triangle_distance(p, a, b, c):
    """Distance from point p to the triangle abc: to its plane where p projects inside, else to
    the nearest edge."""
    n = np.cross(b - a, c - a)
    n /= np.linalg.norm(n)
    q = p - ((p - a) @ n) * n
    inside = all(np.cross(y - x, q - x) @ n >= 0.0 for x, y in ((a, b), (b, c), (c, a)))
    if inside:
        return abs(float((p - a) @ n))
    return min(_segment_distance(p, x, y) for x, y in ((a, b), (b, c), (c, a)))


def hull_distance(a: np.ndarray, b: np.ndarray) -> float:
    """Distance between hull(a) and hull(b), when apart, independently of spec.clearance's
    offset facet planes: the origin's distance to the surface triangles of hull(b - a)."""
    m = (b[:, None, :] - a[None, :, :]).reshape(-1, 3)
    hull = ConvexHull(m)
    if np.all(hull.equations[:, 3] <= 0.0):     # origin inside: they overlap
        return 0.0
    return min(_triangle_distance(np.zeros(3), *m[tri]) for tri in hull.simplices)
