"""Erodent trajectories (``fix erodent ... trajectory``) and erodent outlines in the lab frame.

Trajectory files have one row per erodent per output step with the columns of
:data:`TRAJECTORY_COLUMNS`.  A sequence run writes one file per launch (``erodent.0.txt``, then
``erodent.<k>.txt`` after a resume from group k), a single impact ``erodent.txt`` and then
``erodent.<k>.txt`` per resume from a checkpoint; :func:`read_trajectories` joins them, each part's
rows superseding those an earlier part wrote from its first step on (the killed part ran on past
the restart it is resumed from).

The quaternion in the trajectory turns the body's *principal* frame into the lab frame, and the
principal frame is an eigenbasis of the inertia tensor, which for a square (or any shape with
equal in-plane moments) is not unique.  The outline is therefore placed from what is known for
certain: the shape's vertices in its own frame, the shape-to-lab rotation it was given
(``quaternion`` of the erodent file, angle ``phi0``), and the rotation the body has made since
its first trajectory row (before any contact), ``psi(t) - psi(t0)`` with ``psi = 2 atan2(qz, qw)``
in 2D.  Lab vertices: ``x(t) + R(phi0 + psi(t) - psi(t0)) v``.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .lammps_output import current_rows, numeric_rows, run_parts

TRAJECTORY_COLUMNS = ("step", "time", "id", "x", "y", "z", "vx", "vy", "vz", "wx", "wy", "wz", "qw", "qx", "qy",
                      "qz", "fx", "fy", "fz", "ke", "contacts", "active")
COL = {name: i for i, name in enumerate(TRAJECTORY_COLUMNS)}


def trajectory_files(run_dir: str | Path) -> list[Path]:
    """erodent.txt, then erodent.<k>.txt in order of k (the parts of a resumed run)."""
    files = run_parts(run_dir, "erodent")
    if files:
        return files
    raise FileNotFoundError(f"{run_dir}: no erodent trajectory (erodent.txt or erodent.<k>.txt)")


def read_trajectories(paths) -> dict[int, np.ndarray]:
    """Rows per erodent id (time order), joined over the files in the order given (the parts
    of a run: each part's rows supersede an earlier part's from its first step on)."""
    tables = []
    paths = list(paths)
    for i, path in enumerate(paths):
        table = numeric_rows(path, torn_end_ok=i + 1 < len(paths))
        if table.size == 0:
            continue
        if table.shape[1] != len(TRAJECTORY_COLUMNS):
            raise ValueError(f"{path}: {table.shape[1]} columns, a trajectory has {len(TRAJECTORY_COLUMNS)} "
                             f"({' '.join(TRAJECTORY_COLUMNS)})")
        tables.append(table)
    out: dict[int, np.ndarray] = {}
    for eid in sorted({int(e) for table in tables for e in np.unique(table[:, COL["id"]])}):
        rows = [table[table[:, COL["id"]] == eid] for table in tables]
        keep = current_rows([r[:, COL["step"]] for r in rows])
        out[eid] = np.vstack([r[k] for r, k in zip(rows, keep)])
    return out


@dataclass(frozen=True)
class ErodentShape:
    """In-plane outline of an erodent in its own frame (centroid at the origin, vertices
    counter-clockwise) and the shape-to-lab rotation it was launched with."""

    vertices: np.ndarray      # (k, 2)
    phi0: float               # rad


def rhomboid_outline(angularity_deg: float, long_diagonal: float) -> np.ndarray:
    """The rhombus of fix erodent's ``shape rhomboid A h w``: long diagonal h along x, vertex
    angle 180 - 2A at its ends (A = 45: a square)."""
    half_short = 0.5 * long_diagonal * math.tan(math.radians(90.0 - angularity_deg))
    h = 0.5 * long_diagonal
    return np.array([[h, 0.0], [0.0, half_short], [-h, 0.0], [0.0, -half_short]])


def box_outline(lx: float, ly: float) -> np.ndarray:
    return np.array([[-0.5 * lx, -0.5 * ly], [0.5 * lx, -0.5 * ly], [0.5 * lx, 0.5 * ly], [-0.5 * lx, 0.5 * ly]])


def _centred(vertices: np.ndarray) -> np.ndarray:
    """Vertices about the polygon's area centroid (fix erodent places the centroid at `position`)."""
    x, y = vertices[:, 0], vertices[:, 1]
    cross = x * np.roll(y, -1) - np.roll(x, -1) * y
    area = 0.5 * cross.sum()
    cx = ((x + np.roll(x, -1)) * cross).sum() / (6.0 * area)
    cy = ((y + np.roll(y, -1)) * cross).sum() / (6.0 * area)
    return vertices - np.array([cx, cy])


def parse_erodent_file(text: str) -> dict[int, ErodentShape]:
    """Shapes of an erodent file (rhomboid, box; a 2D outline is the z-extruded base)."""
    shapes: dict[int, ErodentShape] = {}
    eid, phi0, verts = None, 0.0, None
    for raw in text.splitlines():
        words = raw.split("#")[0].split()
        if not words:
            continue
        key = words[0]
        if key == "erodent":
            eid, phi0, verts = int(words[1]), 0.0, None
        elif key == "quaternion":
            qw, qx, qy, qz = (float(w) for w in words[1:5])
            phi0 = 2.0 * math.atan2(qz, qw)
        elif key == "shape" and words[1] == "rhomboid":
            verts = rhomboid_outline(float(words[2]), float(words[3]))
        elif key == "shape" and words[1] == "box":
            verts = box_outline(float(words[2]), float(words[3]))
        elif key == "end" and eid is not None:
            if verts is None:
                raise ValueError(f"erodent {eid}: only 'shape rhomboid' and 'shape box' outlines can be drawn")
            shapes[eid] = ErodentShape(_centred(verts), phi0)
            eid = None
    return shapes


def run_erodent_shapes(run_dir: str | Path) -> dict[int, ErodentShape]:
    """Erodent outlines of a run directory: erodents.txt (sequence) or the single rhomboid of
    scene.json (its template turns the long diagonal to theta - 90 deg)."""
    run_dir = Path(run_dir)
    if (run_dir / "erodents.txt").is_file():
        return parse_erodent_file((run_dir / "erodents.txt").read_text())
    scene = json.loads((run_dir / "scene.json").read_text())
    return {1: ErodentShape(rhomboid_outline(scene["angularity_deg"], scene["long_diagonal_m"]),
                            math.radians(scene["theta_deg"] - 90.0))}


def spin_angle(rows: np.ndarray) -> np.ndarray:
    """Rotation angle about z of the principal frame per row, unwrapped (rad)."""
    return np.unwrap(2.0 * np.arctan2(rows[:, COL["qz"]], rows[:, COL["qw"]]))


def outline_at(shape: ErodentShape, rows: np.ndarray, time: float) -> np.ndarray:
    """Lab-frame vertices (k, 2) of the erodent at `time`, linearly interpolated between its
    trajectory rows (clamped to the first and last)."""
    t = rows[:, COL["time"]]
    psi = spin_angle(rows)
    x = np.interp(time, t, rows[:, COL["x"]])
    y = np.interp(time, t, rows[:, COL["y"]])
    angle = shape.phi0 + np.interp(time, t, psi) - psi[0]
    c, s = math.cos(angle), math.sin(angle)
    return shape.vertices @ np.array([[c, s], [-s, c]]) + np.array([x, y])


def outlines(shape: ErodentShape, rows: np.ndarray) -> np.ndarray:
    """Lab-frame vertices at every trajectory row, shape (rows, k, 2)."""
    angle = shape.phi0 + spin_angle(rows) - spin_angle(rows)[0] if len(rows) else np.zeros(0)
    c, s = np.cos(angle), np.sin(angle)
    vx, vy = shape.vertices[:, 0], shape.vertices[:, 1]
    x = rows[:, COL["x"], None] + c[:, None] * vx - s[:, None] * vy
    y = rows[:, COL["y"], None] + s[:, None] * vx + c[:, None] * vy
    return np.stack([x, y], axis=-1)


def impact_states(rows: np.ndarray) -> dict:
    """Incoming and rebound velocity of one erodent: the first active row and the last row."""
    active = rows[rows[:, COL["active"]] > 0.5]
    if not len(active):
        return {"active": False}
    v_in, v_out = active[0, [COL["vx"], COL["vy"]]], active[-1, [COL["vx"], COL["vy"]]]
    speed_out = float(np.hypot(*v_out))
    touched = active[active[:, COL["contacts"]] > 0]
    return {"active": True, "impact_speed_mps": float(np.hypot(*v_in)),
            "impact_angle_deg": float(math.degrees(math.atan2(-v_in[1], abs(v_in[0])))),
            "rebound_speed_mps": speed_out,
            "rebound_angle_deg": float(math.degrees(math.atan2(v_out[1], abs(v_out[0])))) if speed_out > 0 else None,
            "final_spin_rad_per_s": float(active[-1, COL["wz"]]),
            "first_contact_time_s": float(touched[0, COL["time"]]) if len(touched) else None,
            "last_contact_time_s": float(touched[-1, COL["time"]]) if len(touched) else None}

