"""Which impact removed each fragment, and how: chip, lip knock-off or tunnelling pry-out (2D).

A multi-impact run is cut into *stages*, one per launch group (a single impact is one stage):
the target state before the stage (positions), the state after it (positions, damage D), the
erodents launched in it and its time window.  For each stage:

1. **Removed material** is found with :func:`erosim.analysis.removal.detached` on the state
   after the stage.  A particle is *newly removed* in the first stage after which it is
   detached; it is never counted again (a loose chip resting on the surface may reconnect).
   The newly removed particles sharing a fragment label (a connected cluster after the stage)
   form one **fragment**, with mass = particles x particle mass.
2. **Attribution**: the fragment's particles are placed where they were *before* the stage (on
   the target, before the erodent got there).  The impact that detached it is the erodent of
   the stage whose outline, over its active trajectory rows in the stage's window, came
   closest to those positions (distance 0: it swept through them).
3. **Classification**, in this order, with y0 the original surface (top of the initial target)
   and s the sign of the erodent's horizontal velocity:

   * ``lip``: at least half of the fragment's particles had their centre above y0 before the
     stage: material raised by an earlier impact (a lip, pile-up) knocked off or forged away
     by this one.
   * ``pry-out``: at least half of the fragment's particles lay over the erodent's back
     while the erodent was below the surface there: at some trajectory row the vertical line
     through the particle's pre-stage position crosses the erodent, the highest point of
     that chord is more than half a spacing below the pre-stage surface at that x (the
     erodent has tunnelled under it), the particle is above that point, and the edge that
     forms it faces backwards or up (outward normal n with s n_x <= 0: not the rake face
     that pushes a chip ahead).  The roof over a tunnelling erodent, pried out.
   * ``chip``: otherwise, when the erodent moves along the surface (its velocity entering the
     stage has a tangential part: a launch along the normal cuts nothing, as in Finnie's
     micro-cutting) and at least half of the particles were intact surface material ahead of the
     erodent's cutting point at first contact (s (x - x_tip) >= -dx, with x_tip the lowest
     vertex): cut by the impacting particle in the same impact.  At normal incidence there is
     no "ahead": material failing at a lip crest is ``other``, not a chip.
   * ``other``: none of these (e.g. spall from below the crater); reported, not guessed.

Positions are (n, 2), or (n, 3) with z out of the flight plane for a prism in full 3D: removal
links particles in space, the rules read x and y (the prism's outline is the same along z).

Positions before a stage are those of the dump written when the previous group ended, so the
rules need no time series of the target, only the per-group dumps and the trajectories.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .erodents import COL, ErodentShape, outlines
from .removal import detached
from .surface import surface_profile

MECHANISMS = ("chip", "lip", "pry-out", "other")
# a launch whose tangential speed is below this fraction of its speed is along the normal (the
# round-off of a velocity set from an angle of exactly 90 deg): it has no cutting direction
TANGENTIAL_ROUNDOFF = 1e-6


@dataclass(frozen=True)
class Stage:
    """One launch group: particle ids (the same set before and after), positions before
    (n, 2), positions and damage after, the erodents launched and the time window (s)."""

    group: int
    ids: np.ndarray
    before: np.ndarray
    after: np.ndarray
    damage_after: np.ndarray
    erodents: tuple[int, ...]
    t_start: float
    t_end: float


def _top_edges(polys: np.ndarray, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """For outlines (rows, k, 2), counter-clockwise, and abscissae x (n): the highest y of each
    outline's chord at each x and the x component of the outward normal of the edge forming it,
    both (rows, n), NaN where x misses the outline."""
    top = np.full((len(polys), len(x)), -np.inf)
    nx = np.full(top.shape, np.nan)
    k = polys.shape[1]
    for i in range(k):
        a, b = polys[:, i], polys[:, (i + 1) % k]
        x1, y1, x2, y2 = a[:, 0:1], a[:, 1:2], b[:, 0:1], b[:, 1:2]
        length = np.hypot(x2 - x1, y2 - y1)
        n_x, n_y = (y2 - y1) / length, -(x2 - x1) / length      # outward for a counter-clockwise outline
        on = (x >= np.minimum(x1, x2)) & (x <= np.maximum(x1, x2)) & (n_y > 0) & (x1 != x2)
        with np.errstate(invalid="ignore", divide="ignore"):
            y = np.where(on, y1 + (y2 - y1) * (x - x1) / (x2 - x1), -np.inf)
        higher = y > top
        top = np.where(higher, y, top)
        nx = np.where(higher, np.broadcast_to(n_x, top.shape), nx)
    top[np.isinf(top)] = np.nan
    return top, nx


def _distances(polys: np.ndarray, p: np.ndarray) -> np.ndarray:
    """Distance (rows, n) of each point to each counter-clockwise convex outline (0 inside)."""
    k = polys.shape[1]
    d = np.full((len(polys), len(p)), np.inf)
    inside = np.ones(d.shape, bool)
    for i in range(k):
        a, b = polys[:, i][:, None, :], polys[:, (i + 1) % k][:, None, :]
        ab, ap = b - a, p[None, :, :] - a
        t = np.clip(np.sum(ap * ab, axis=2) / np.sum(ab * ab, axis=2), 0.0, 1.0)
        d = np.minimum(d, np.linalg.norm(ap - t[..., None] * ab, axis=2))
        inside &= ab[..., 0] * ap[..., 1] - ab[..., 1] * ap[..., 0] >= 0.0
    d[inside] = 0.0
    return d


def _chunks(rows: int, points: int, budget: int = 2_000_000):
    """Slices of trajectory rows so that rows x points arrays stay within `budget` elements."""
    step = max(1, budget // max(points, 1))
    return [slice(i, i + step) for i in range(0, rows, step)]


def _ccw_all(polys: np.ndarray) -> np.ndarray:
    """Outlines (rows, k, 2) counter-clockwise (a rigid motion keeps the sense of the first)."""
    if not len(polys):
        return polys
    x, y = polys[0, :, 0], polys[0, :, 1]
    area2 = np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)
    return polys if area2 > 0 else polys[:, ::-1]


def _window(rows: np.ndarray, stage: Stage) -> np.ndarray:
    t = rows[:, COL["time"]]
    return rows[(t >= stage.t_start) & (t <= stage.t_end) & (rows[:, COL["active"]] > 0.5)]


def attribute(stages: list[Stage], trajectories: dict[int, np.ndarray], shapes: dict[int, ErodentShape],
              anchor_ids: np.ndarray, spacing: float, original_surface: float, particle_mass: float,
              link: float | None = None, bonds: np.ndarray | None = None) -> list[dict]:
    """Fragments removed in each stage, attributed and classified (rules in the module doc)."""
    dx = spacing
    ever_removed: set[int] = set()
    fragments: list[dict] = []
    for stage in stages:
        ids = np.asarray(stage.ids).astype(int)
        anchors = np.isin(ids, anchor_ids)
        removed, labels = detached(stage.after, stage.damage_after, anchors, dx, link, ids=ids, bonds=bonds)
        previously = np.isin(ids, list(ever_removed))
        new = removed & ~previously
        ever_removed.update(ids[removed].tolist())
        if not new.any():
            continue
        # the surface before the stage, without material already removed
        kept = ~previously
        bx, by = stage.before[kept, 0], stage.before[kept, 1]
        centres, prev_surface = surface_profile(bx, by, dx, bx.min() - dx, bx.max() + dx)
        windows = {}
        for e in stage.erodents:
            if e in trajectories:
                rows = _window(trajectories[e], stage)
                if len(rows):
                    windows[e] = (rows, _ccw_all(outlines(shapes[e], rows)))
        for label in np.unique(labels[new]):
            members = new & (labels == label)
            p = stage.before[members]
            record = {"group": stage.group, "particles": int(members.sum()),
                      "mass_kg": float(members.sum() * particle_mass), "ids": ids[members].tolist(),
                      "centroid_before_m": p.mean(axis=0).tolist()}
            record.update(_classify(p[:, :2], windows, shapes, dx, original_surface, centres, prev_surface))
            fragments.append(record)
    return fragments


def _classify(p, windows, shapes, dx, y0, centres, prev_surface) -> dict:
    best, best_d = None, np.inf
    for e, (rows, polys) in windows.items():
        d = min(float(_distances(polys[c], p).min()) for c in _chunks(len(polys), len(p)))
        if d < best_d:
            best, best_d = e, d
    raised = float(np.mean(p[:, 1] > y0))
    out = {"erodent": best, "distance_m": None if best is None else float(best_d), "raised_fraction": raised}
    if best is None:
        out.update({"roofed_fraction": 0.0, "ahead_fraction": 0.0, "mechanism": "lip" if raised >= 0.5 else "other"})
        return out
    rows, polys = windows[best]
    local = np.interp(p[:, 0], centres[np.isfinite(prev_surface)], prev_surface[np.isfinite(prev_surface)])
    s = np.where(rows[:, COL["vx"]] >= 0.0, 1.0, -1.0)[:, None]
    touching = np.nonzero(rows[:, COL["contacts"]] > 0)[0]
    tip_x, s_tip = None, 1.0
    if len(touching):
        first = polys[touching[0]]
        tip_x, s_tip = first[np.argmin(first[:, 1]), 0], float(s[touching[0], 0])
    roofed = np.zeros(len(p), bool)
    for c in _chunks(len(polys), len(p)):
        top, nx = _top_edges(polys[c], p[:, 0])
        with np.errstate(invalid="ignore"):
            roofed |= np.any((top < local - 0.5 * dx) & (p[:, 1] > top) & (s[c] * nx <= 0.0), axis=0)
    v_in = rows[0, COL["vx"]], rows[0, COL["vy"]]
    sliding = abs(v_in[0]) > TANGENTIAL_ROUNDOFF * math.hypot(*v_in)
    ahead = 0.0 if tip_x is None or not sliding else float(np.mean(s_tip * (p[:, 0] - tip_x) >= -dx))
    out.update({"roofed_fraction": float(roofed.mean()), "ahead_fraction": ahead})
    if raised >= 0.5:
        out["mechanism"] = "lip"
    elif roofed.mean() >= 0.5:
        out["mechanism"] = "pry-out"
    elif ahead >= 0.5:
        out["mechanism"] = "chip"
    else:
        out["mechanism"] = "other"
    return out


def totals(fragments: list[dict]) -> dict:
    """Removed mass and fragment count per mechanism and per group."""
    by_mech = {m: {"fragments": 0, "mass_kg": 0.0} for m in MECHANISMS}
    by_group: dict[int, float] = {}
    for f in fragments:
        by_mech[f["mechanism"]]["fragments"] += 1
        by_mech[f["mechanism"]]["mass_kg"] += f["mass_kg"]
        by_group[f["group"]] = by_group.get(f["group"], 0.0) + f["mass_kg"]
    return {"by_mechanism": by_mech, "removed_mass_by_group_kg": {str(k): v for k, v in sorted(by_group.items())}}
