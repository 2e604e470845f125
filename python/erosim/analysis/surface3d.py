"""The surface of a 3D target dump measured as a profilometer would: a height map over a grid
(:func:`erosim.analysis.surface.height_map`, highest material in each cell's column, gaps
bridged, never seen through), after detached fragments are taken away
(:func:`erosim.analysis.removal.detached`, anchored on the bottom layers); then crater depth
and volume, lip height and pile-up volume against the original surface
(:func:`erosim.analysis.surface.crater_metrics_3d`) and the areal roughness Sa, Sq over the
mapped area (:func:`erosim.analysis.roughness.areal_roughness`).  The vertical axis is z.

The original surface is the top of the initial target (its highest particle centre plus half
a spacing) when the initial dump is given, otherwise the level of the undisturbed border: the
median height of the outer fifth of the map on every side.
"""

from __future__ import annotations

import numpy as np

from .dumps import DumpFrame
from .removal import detached, held_base_ids, initial_bonds
from .roughness import areal_roughness
from .surface import crater_metrics_3d, height_map, scan_limits, top_face_edges


def analyze_frame(final: DumpFrame, spacing: float, initial: DumpFrame | None = None,
                  cell: float | None = None, bonds: np.ndarray | None = None) -> dict:
    dx = spacing
    cell = cell or dx
    ref = initial if initial is not None else final
    pos = final.stack("x", "y", "z")
    damage = final["d_sph_D"] if "d_sph_D" in final.columns else np.zeros(len(pos))
    base_ids = held_base_ids(ref["id"], ref["z"], dx)
    # the material's bonds come from the initial frame (unless given); without one, present
    # distances alone link
    if bonds is None and initial is not None:
        bonds = initial_bonds(initial["id"], initial.stack("x", "y", "z"), dx)
    gone, labels = detached(pos, damage, np.isin(final["id"], base_ids), dx, ids=final["id"], bonds=bonds)
    keep = ~gone
    bounds = (float(ref["x"].min() - 0.5 * dx), float(ref["x"].max() + 0.5 * dx),
              float(ref["y"].min() - 0.5 * dx), float(ref["y"].max() + 0.5 * dx))
    if initial is not None:     # the map covers the top face as it stands (its sides may have drawn in)
        edges = top_face_edges(initial["id"], initial.stack("x", "y", "z"), dx)
        (x0, x1), (y0, y1) = scan_limits(edges, final["id"][keep], pos[keep], dx, [bounds[:2], bounds[2:]], cell)
        bounds = (x0, x1, y0, y1)
    xc, yc, zmap = height_map(pos[keep, 0], pos[keep, 1], pos[keep, 2], dx, bounds, cell)
    if initial is not None:
        level = float(initial["z"].max() + 0.5 * dx)
    else:
        kx, ky = max(1, len(xc) // 5), max(1, len(yc) // 5)
        border = np.ones(zmap.shape, bool)
        border[kx:-kx, ky:-ky] = False
        level = float(np.nanmedian(zmap[border]))
    m = crater_metrics_3d(zmap, level, cell)
    rough = areal_roughness(xc, yc, zmap)
    return {"depth_um": 1e6 * m["depth"], "lip_um": 1e6 * m["lip_height"],
            "crater_volume_mm3": 1e9 * m["crater_volume"], "pileup_volume_mm3": 1e9 * m["pileup_volume"],
            "Sa_um": 1e6 * rough["Sa"], "Sq_um": 1e6 * rough["Sq"],
            "evaluation_area_mm2": 1e6 * rough["evaluation_area"],
            "original_surface_m": level, "cell_um": 1e6 * cell, "spacing_um": 1e6 * dx,
            "removed_particles": int(gone.sum()), "fragments": int(len(set(labels[gone].tolist()))),
            "map": (xc, yc, zmap)}
