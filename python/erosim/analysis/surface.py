"""Top-surface profiles and maps of a particle target, measured as a profilometer would.

A stylus (or an optical profilometer) sees the highest material above each point.  Each
particle stands for a square (2D) or cube (3D) of side ``dx`` centred on its position; the
surface height at a cell centre is the highest particle top (``y + dx/2``) among the particles
whose footprint (``x +- dx/2``) contains the centre (in 2D also neighbours within a spacing,
seen by the flank of a virtual stylus: see :func:`surface_profile`).  Taking the highest top of a whole column means the profile does
not see through voids or gaps below the surface.  A cell with no particle centre but material
on both sides (a gap narrower than the cells around it) takes the height interpolated from its
neighbours; cells beyond the outermost particles stay NaN.
"""

from __future__ import annotations

import math

import numpy as np


def _footprint_max(top: np.ndarray, coords, origins, cell: float, dx: float, values: np.ndarray) -> None:
    """top[cell] = max over particles whose footprint [c - dx/2, c + dx/2) (per axis) holds the
    cell centre origin + (i + 1/2) cell."""
    shape = top.shape
    lo = [np.ceil((c - 0.5 * dx - o) / cell - 0.5).astype(int) for c, o in zip(coords, origins)]
    hi = [np.ceil((c + 0.5 * dx - o) / cell - 0.5).astype(int) for c, o in zip(coords, origins)]
    span = [int((h - l).max(initial=0)) for l, h in zip(lo, hi)]
    offsets = np.stack(np.meshgrid(*[np.arange(s) for s in span], indexing="ij"), -1).reshape(-1, len(span))
    for off in offsets:
        idx = [l + o for l, o in zip(lo, off)]
        ok = np.ones(len(values), bool)
        for i, h, n in zip(idx, hi, shape):
            ok &= (i < h) & (i >= 0) & (i < n)
        if ok.any():
            np.maximum.at(top, tuple(i[ok] for i in idx), values[ok])


STYLUS_SLOPE = 4.0    # flank of the virtual stylus: height falls 4 units per unit distance
STYLUS_REACH = 0.75   # particles up to 0.75 spacings from a cell centre can touch the stylus


def surface_profile(x: np.ndarray, height: np.ndarray, dx: float, x_min: float, x_max: float,
                    cell: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Profile z(x) at cell centres (cells of width ``cell``, default dx) from particle centres.

    The surface over a cell centre c is the highest particle top ``y + dx/2`` among particles
    whose footprint contains c; particles a little further (up to ``STYLUS_REACH`` spacings
    from c) count with their top lowered by ``STYLUS_SLOPE`` times their distance beyond the
    footprint, as the flank of a stylus would touch them.  A column of particles shifted half a
    cell, so that its centres sit on a cell edge, is then still seen by both cells it touches,
    while the next column (one spacing away) is out of reach, so vertical and 45 deg walls are
    traced without rounding."""
    cell = cell or dx
    edges = np.arange(x_min, x_max + 0.5 * cell, cell)
    centres = 0.5 * (edges[1:] + edges[:-1])
    top = np.full(centres.shape, -np.inf)
    tops = height + 0.5 * dx
    reach = STYLUS_REACH * dx
    lo = np.floor((x - reach - x_min) / cell - 0.5).astype(int)
    hi = np.ceil((x + reach - x_min) / cell - 0.5).astype(int)
    for k in range(int((hi - lo).max(initial=0)) + 1):
        idx = lo + k
        ok = (idx >= 0) & (idx < len(centres)) & (idx <= hi)
        dist = np.abs(x[ok] - centres[idx[ok]])
        near = dist <= reach
        value = tops[ok] - STYLUS_SLOPE * np.clip(dist - 0.5 * dx, 0.0, None)
        np.maximum.at(top, idx[ok][near], value[near])
    top[np.isneginf(top)] = np.nan
    filled = ~np.isnan(top)
    if filled.sum() >= 2:
        first, last = np.argmax(filled), len(top) - 1 - np.argmax(filled[::-1])
        gaps = ~filled & (np.arange(len(top)) > first) & (np.arange(len(top)) < last)
        top[gaps] = np.interp(centres[gaps], centres[filled], top[filled])
    return centres, top


def top_face_edges(ids: np.ndarray, positions: np.ndarray, spacing: float) -> list[tuple[np.ndarray, np.ndarray]]:
    """Ids of the outermost particles of the top layer along each horizontal axis (low side,
    high side), from the initial target (positions (n, d), the last column vertical): the
    particles a profilometer scan of the top face starts and ends on."""
    ids, positions = np.asarray(ids), np.asarray(positions, dtype=float)
    top = positions[:, -1] > positions[:, -1].max() - 0.5 * spacing
    out = []
    for axis in range(positions.shape[1] - 1):
        a = positions[top, axis]
        out.append((ids[top][a < a.min() + 0.5 * spacing], ids[top][a > a.max() - 0.5 * spacing]))
    return out


def scan_limits(edges: list[tuple[np.ndarray, np.ndarray]], ids: np.ndarray, positions: np.ndarray,
                spacing: float, default: list[tuple[float, float]], cell: float | None = None
                ) -> list[tuple[float, float]]:
    """Per horizontal axis, the limits of a scan over the top face as it stands in this frame,
    on the cells (of width ``cell``, default the spacing) of the `default` grid.

    The scan's outermost cells are the grid cells whose centres lie within half a cell of the
    innermost of the low-side and of the high-side edge particles (:func:`top_face_edges`), so
    that they sit on the top face.  A side face that has drawn in (the target's free sides move
    under the impact's waves, by more than a spacing on fine lattices) then leaves no outermost
    cell whose only material is the held base far below, which would read as the deepest point
    of the surface.  The cells stay those of the `default` grid, so that a profile is sampled at
    the same places with or without the trimming.  Edge particles not in the frame (removed) are
    ignored; an axis with none left keeps its `default` limits."""
    ids, positions = np.asarray(ids), np.asarray(positions, dtype=float)
    cell = cell or spacing
    out = []
    for axis, ((low, high), (lo, hi)) in enumerate(zip(edges, default)):
        at_low, at_high = positions[np.isin(ids, low), axis], positions[np.isin(ids, high), axis]
        start = lo + cell * math.floor((float(at_low.max()) - 0.5 * spacing - lo) / cell + 0.5) if len(at_low) else lo
        end = lo + cell * math.floor((float(at_high.min()) + 0.5 * spacing - lo) / cell + 0.5) if len(at_high) else hi
        out.append((start, end))
    return out


def top_face_profile(edges: list[tuple[np.ndarray, np.ndarray]], ids: np.ndarray, positions: np.ndarray,
                     spacing: float, x_min: float, x_max: float) -> tuple[np.ndarray, np.ndarray]:
    """:func:`surface_profile` of particles (positions (n, 2): x, height) over the top face as it
    stands, on the cells of the grid from x_min to x_max trimmed by :func:`scan_limits`."""
    positions = np.asarray(positions, dtype=float)
    [(lo, hi)] = scan_limits(edges, ids, positions, spacing, [(x_min, x_max)])
    return surface_profile(positions[:, 0], positions[:, 1], spacing, lo, hi)


def bridge_slits(profile: np.ndarray, dx: float) -> tuple[np.ndarray, int]:
    """A stylus cannot enter a gap one cell wide: a cell lower than both neighbours by more than
    one particle spacing (a crack opened between two particle columns) takes the lower of its
    neighbours' heights.  Returns the bridged profile and the number of such cells."""
    z = profile.copy()
    count = 0
    for i in range(1, len(z) - 1):
        left, right = z[i - 1], z[i + 1]
        if np.isfinite(z[i]) and np.isfinite(left) and np.isfinite(right) and z[i] < min(left, right) - dx:
            z[i] = min(left, right)
            count += 1
    return z, count


def far_field_level(centres: np.ndarray, profile: np.ndarray, fraction: float = 0.2) -> float:
    """Level of the undisturbed surface: the median height of the outer `fraction` of the
    profile on each side, as a profilometer levels a scan on the unaffected surface."""
    n = len(profile)
    k = max(1, int(fraction * n))
    edge = np.concatenate([profile[:k], profile[-k:]])
    return float(np.nanmedian(edge))


def _run_around(mask: np.ndarray, i: int) -> tuple[int, int]:
    lo = i
    while lo > 0 and mask[lo - 1]:
        lo -= 1
    hi = i
    while hi < len(mask) - 1 and mask[hi + 1]:
        hi += 1
    return lo, hi


def crater_metrics_2d(centres: np.ndarray, profile: np.ndarray, surface: float, tolerance: float = 0.0) -> dict:
    """Depth, lip height, crater and pile-up areas of a profile against the reference level.

    The crater is the contiguous stretch below the level (by more than `tolerance`) around the
    deepest point; the pile-up the contiguous stretches above it that border the crater, so
    that far-field ripples of the surface do not add to either; without a crater every raised
    stretch is pile-up.  The lip height is the highest pile-up point; the two rims' heights, left
    (-x) and right (+x) of the deepest point, go beside it, since at normal incidence their
    difference shows how far one lip reading can be trusted."""
    below = surface - profile
    cell = float(centres[1] - centres[0])
    i_min = int(np.nanargmax(below))
    lo, hi = _run_around(np.nan_to_num(below, nan=0.0) > tolerance, i_min)
    crater = np.clip(below[lo:hi + 1], 0.0, None)
    above = np.nan_to_num(profile - surface, nan=0.0)
    up = above > tolerance
    # pile-up: raised stretches that start within one crater width (at least 3 cells) of the
    # crater's edges; with no crater, every raised stretch
    has_crater = below[i_min] > tolerance
    reach = max(3, hi - lo + 1)
    pile, k = 0.0, 0
    rims = [0.0, 0.0]  # the highest raised point left (-x) and right (+x) of the deepest one
    while k < len(up):
        if up[k]:
            a, b = _run_around(up, k)
            near = (not has_crater) or (lo - reach <= b + 1 and a - 1 <= hi + reach)
            if near:
                pile += float(above[a:b + 1].sum() * cell)
                top = a + int(np.argmax(above[a:b + 1]))
                side = 0 if top < i_min else 1
                rims[side] = max(rims[side], float(above[top]))
            k = b + 1
        else:
            k += 1
    if not has_crater:
        lo, hi = i_min, i_min - 1
        crater = np.zeros(0)
    return {
        "depth": float(max(below[i_min], 0.0)),
        "lip_height": max(rims),
        "lip_left_height": rims[0],
        "lip_right_height": rims[1],
        "crater_area": float(crater.sum() * cell),
        "pileup_area": pile,
        "x_deepest": float(centres[i_min]),
        "crater_width": float((hi - lo + 1) * cell),
    }


def height_map(x: np.ndarray, y: np.ndarray, height: np.ndarray, dx: float, bounds: tuple[float, float, float, float],
               cell: float | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Top-surface map z(x, y) of a 3D particle set over cells of side ``cell`` (default dx):
    the highest particle top in each cell's column; empty cells inside the covered area take
    the mean of their filled neighbours, cells outside stay NaN."""
    cell = cell or dx
    x0, x1, y0, y1 = bounds
    nx, ny = int(round((x1 - x0) / cell)), int(round((y1 - y0) / cell))
    top = np.full((nx, ny), -np.inf)
    _footprint_max(top, [x, y], [x0, y0], cell, dx, height + 0.5 * dx)
    top[np.isneginf(top)] = np.nan
    for _ in range(2):    # bridge isolated empty cells
        empty = np.isnan(top)
        if not empty.any():
            break
        padded = np.pad(top, 1, constant_values=np.nan)
        neigh = np.stack([padded[1:-1, :-2], padded[1:-1, 2:], padded[:-2, 1:-1], padded[2:, 1:-1]])
        count = np.sum(~np.isnan(neigh), axis=0)
        fill = empty & (count >= 3)
        with np.errstate(invalid="ignore"):
            top[fill] = np.nanmean(neigh, axis=0)[fill]
    xc = x0 + (np.arange(nx) + 0.5) * cell
    yc = y0 + (np.arange(ny) + 0.5) * cell
    return xc, yc, top


def crater_metrics_3d(surface_map: np.ndarray, surface: float, cell: float) -> dict:
    """Depth, lip height, crater volume (below the original plane) and pile-up volume (above)."""
    below = np.clip(surface - surface_map, 0.0, None)
    above = np.clip(surface_map - surface, 0.0, None)
    return {"depth": float(np.nanmax(below)), "lip_height": float(np.nanmax(above)),
            "crater_volume": float(np.nansum(below) * cell * cell),
            "pileup_volume": float(np.nansum(above) * cell * cell)}


def isolated_crater_metrics_3d(surface_map: np.ndarray, surface: float, cell: float, tolerance: float = 0.0) -> dict:
    """Depth, lip height, crater and pile-up volumes of one crater in a height map.

    The 3D analogue of :func:`crater_metrics_2d`: the crater is the connected region (4-neighbour
    cells) below the level by more than ``tolerance`` that holds the deepest cell; the pile-up
    the connected raised regions that touch the crater grown by its own mean radius (at least 3
    cells), so that far-field ripples add to neither."""
    from scipy import ndimage

    below = np.nan_to_num(surface - surface_map, nan=0.0)
    above = np.nan_to_num(surface_map - surface, nan=0.0)
    i_min = np.unravel_index(int(np.argmax(below)), below.shape)
    labels, _ = ndimage.label(below > tolerance)
    crater = labels == labels[i_min] if below[i_min] > tolerance else np.zeros(below.shape, bool)
    reach = max(3, int(np.ceil(np.sqrt(crater.sum() / np.pi))))
    near = ndimage.binary_dilation(crater, iterations=reach) if crater.any() else np.ones(below.shape, bool)
    up_labels, _ = ndimage.label(above > tolerance)
    touching = np.setdiff1d(np.unique(up_labels[near]), [0])
    pile = np.isin(up_labels, touching)
    return {"depth": float(max(below[i_min], 0.0)), "lip_height": float(above[pile].max(initial=0.0)),
            "crater_volume": float(np.clip(below[crater], 0.0, None).sum() * cell * cell),
            "pileup_volume": float(above[pile].sum() * cell * cell),
            "crater_area": float(crater.sum() * cell * cell),
            # the crater's span along each axis of the map (cells from first to last, times the cell)
            "crater_extent": [float(np.ptp(i) + 1) * cell if crater.any() else 0.0 for i in np.nonzero(crater)]}
