"""Planar outlines and polyhedra of erodents: areas, perimeters, convex splitting, extrusion."""

from __future__ import annotations

import numpy as np


def polygon_area(pts: np.ndarray):
    """Signed area (counter-clockwise positive) by the shoelace formula: a float for one polygon
    (n x 2), an array for a stack of them (... x n x 2, as the candidate pool's quads)."""
    x, y = pts[..., 0], pts[..., 1]
    area = 0.5 * ((x * np.roll(y, -1, axis=-1)).sum(axis=-1) - (y * np.roll(x, -1, axis=-1)).sum(axis=-1))
    return float(area) if np.ndim(area) == 0 else area


def polygon_perimeter(pts: np.ndarray):
    """Perimeter: a float for one polygon, an array for a stack (as polygon_area)."""
    edges = np.linalg.norm(pts - np.roll(pts, -1, axis=-2), axis=-1).sum(axis=-1)
    return float(edges) if np.ndim(edges) == 0 else edges


def _segments_cross(p1, p2, p3, p4) -> bool:
    def orient(a, b, c):
        return np.sign((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]))
    return orient(p1, p2, p3) * orient(p1, p2, p4) < 0 and orient(p3, p4, p1) * orient(p3, p4, p2) < 0


def is_simple_quad(q: np.ndarray) -> bool:
    """A quadrilateral whose opposite edges do not cross."""
    return not (_segments_cross(q[0], q[1], q[2], q[3]) or _segments_cross(q[1], q[2], q[3], q[0]))


def reflex_vertex(q: np.ndarray) -> int | None:
    """Index of the reflex vertex of a counter-clockwise simple quadrilateral (None if convex)."""
    for k in range(4):
        a, b, c = q[k - 1], q[k], q[(k + 1) % 4]
        if (b[0] - a[0]) * (c[1] - b[1]) - (b[1] - a[1]) * (c[0] - b[0]) < 0.0:
            return k
    return None


def convex_parts(q: np.ndarray) -> list[np.ndarray]:
    """A convex quadrilateral stays whole; a concave one is cut along the diagonal from its
    reflex vertex into two convex triangles."""
    k = reflex_vertex(q)
    if k is None:
        return [q]
    order = [(k + i) % 4 for i in range(4)]
    r, a, b, c = (q[i] for i in order)
    return [np.array([r, a, b]), np.array([r, b, c])]


def prism(outline: np.ndarray, thickness: float) -> tuple[np.ndarray, list[list[int]]]:
    """Vertices and faces (counter-clockwise seen from outside) of an outline extruded over
    z in [-t/2, t/2]; the outline must be counter-clockwise."""
    m = len(outline)
    verts = np.vstack([np.column_stack([outline, np.full(m, -0.5 * thickness)]),
                       np.column_stack([outline, np.full(m, 0.5 * thickness)])])
    faces = [list(range(m - 1, -1, -1)), list(range(m, 2 * m))]
    faces += [[k, (k + 1) % m, m + (k + 1) % m, m + k] for k in range(m)]
    return verts, faces


def random_rotation(rng: np.random.Generator) -> np.ndarray:
    """Uniformly random unit quaternion (w, x, y, z) (Shoemake 1992)."""
    u1, u2, u3 = rng.random(3)
    a, b = np.sqrt(1.0 - u1), np.sqrt(u1)
    q = np.array([b * np.cos(2 * np.pi * u3), a * np.sin(2 * np.pi * u2), a * np.cos(2 * np.pi * u2),
                  b * np.sin(2 * np.pi * u3)])
    return q / np.linalg.norm(q)


def quat_matrix(q: np.ndarray) -> np.ndarray:
    w, x, y, z = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])
