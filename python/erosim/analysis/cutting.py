"""Whether a 3D impact cut a chip: the rule of the 2D fragment attribution
(:mod:`erosim.analysis.attribution`, ``chip``) for one particle on a flat target, z up.

Removed material is a chip when the particle moves along the surface (its launch velocity has a
tangential part: a launch along the normal has no "ahead" and cuts nothing, as in Finnie's
micro-cutting) and at least half of the removed particles lay, before the impact, ahead of the
particle's lowest vertex at first contact along that direction (within one spacing).  Anything
else removed (lip-crest debris, spall) leaves the crater a pile-up one.
"""

from __future__ import annotations

import numpy as np

from ..samples.geometry import quat_matrix
from .attribution import TANGENTIAL_ROUNDOFF
from .erodents import COL


def cutting_direction(velocity: np.ndarray) -> np.ndarray | None:
    """Unit vector of the tangential (x, y) part of a launch velocity, None along the normal."""
    v = np.asarray(velocity, dtype=float)
    tangential = np.array([v[0], v[1], 0.0])
    speed = np.linalg.norm(tangential)
    return None if speed <= TANGENTIAL_ROUNDOFF * np.linalg.norm(v) else tangential / speed


def lowest_vertex_at_first_contact(traj: np.ndarray, lab_vertices: np.ndarray) -> np.ndarray | None:
    """The lowest vertex (lab frame, m) at the first trajectory row in contact, None if none.

    lab_vertices: (n, 3) relative to the centroid at the first row; the rotation since then is
    R(q_k) R(q_0)^T whatever frame the trajectory's quaternion refers to."""
    touching = np.nonzero(traj[:, COL["contacts"]] > 0)[0]
    if not len(touching):
        return None
    q = slice(COL["qw"], COL["qz"] + 1)
    row = traj[touching[0]]
    turn = quat_matrix(row[q]) @ quat_matrix(traj[0, q]).T
    verts = np.asarray(lab_vertices, dtype=float) @ turn.T + row[COL["x"]:COL["z"] + 1]
    return verts[np.argmin(verts[:, 2])]


def chip_cut(removed_before: np.ndarray, traj: np.ndarray, lab_vertices: np.ndarray, spacing: float) -> bool:
    """True when the removed particles (their positions before the impact, (n, 3)) are a chip."""
    if not len(removed_before):
        return False
    direction = cutting_direction(traj[0, COL["vx"]:COL["vz"] + 1])
    tip = lowest_vertex_at_first_contact(traj, lab_vertices)
    if direction is None or tip is None:
        return False
    ahead = (np.asarray(removed_before) - tip) @ direction >= -spacing
    return bool(np.mean(ahead) >= 0.5)
