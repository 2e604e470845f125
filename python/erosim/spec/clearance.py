"""How far back along a common flight path one convex-piece particle must start to clear another
by a gap: the setback of a launch group's later members (spec.overlapping, launch = together).

Particle B (pieces with vertices relative to its centroid, at offset d from A's centroid) moved
back by s along the unit direction u overlaps A where s u lies in the Minkowski difference
M = d + B - A of each pair of convex pieces.  M is convex, so the line s u meets it in one
interval, whose upper end is where B comes clear.  Offsetting every facet of M's hull outward by
the gap gives a polytope containing M grown by a ball of that radius: past its upper end the two
particles are at least the gap apart (exact across faces, conservative across edges and corners).
At a sharp corner of M that offset reaches further than the bounding spheres of the two would, so
the setback is the lesser of the two rules; each alone keeps the gap.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import ConvexHull, QhullError


def _sphere_end(centre: np.ndarray, reach: float, u: np.ndarray) -> float | None:
    """Upper end of {s : |s u - centre| < reach}, None when the line misses the ball."""
    du = float(centre @ u)
    disc = du * du - float(centre @ centre) + reach * reach
    return du + float(np.sqrt(disc)) if disc > 0.0 else None


def _interval_end(points: np.ndarray, u: np.ndarray, gap: float) -> float | None:
    """Upper end of {s : s u in hull(points) grown by gap}, None when the line misses it."""
    try:
        hull = ConvexHull(points)
    except QhullError:      # a flat or degenerate pair: the ball about its centre
        centre = points.mean(axis=0)
        return _sphere_end(centre, float(np.linalg.norm(points - centre, axis=1).max()) + gap, u)
    normal, offset = hull.equations[:, :3], hull.equations[:, 3]    # normal . x + offset <= 0 inside
    nu = normal @ u
    bound = gap - offset                                             # s (n . u) <= gap - offset
    along = np.abs(nu) > 1e-12
    if np.any(bound[~along] < 0.0):                                  # the line passes beside it
        return None
    upper = np.min(bound[along & (nu > 0)] / nu[along & (nu > 0)], initial=np.inf)
    lower = np.max(bound[along & (nu < 0)] / nu[along & (nu < 0)], initial=-np.inf)
    return float(upper) if lower <= upper else None


def setback_to_clear(pieces_behind: list[np.ndarray], pieces_ahead: list[np.ndarray], offset: np.ndarray,
                     direction: np.ndarray, gap: float) -> float:
    """Least s >= 0 such that the particle behind, moved back by s along the unit direction (and
    any further back), is at least `gap` from the one ahead.  pieces_*: each convex piece's
    vertices (n x 3, metres) relative to its particle's centroid; offset: the centroid behind
    less the centroid ahead, before the move."""
    u = np.asarray(direction, dtype=float)
    d = np.asarray(offset, dtype=float)
    back = 0.0
    for b in pieces_behind:
        for a in pieces_ahead:
            m = (d + b[:, None, :] - a[None, :, :]).reshape(-1, 3)
            end = _interval_end(m, u, gap)
            if end is not None:
                back = max(back, end)
    radius = [max(float(np.linalg.norm(p, axis=1).max()) for p in pieces) for pieces in (pieces_behind, pieces_ahead)]
    spheres = _sphere_end(d, radius[0] + radius[1] + gap, u)
    return max(0.0, min(back, spheres if spheres is not None else 0.0))
