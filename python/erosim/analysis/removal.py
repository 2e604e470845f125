"""Removed material: particles no longer attached to the target through intact material.

Attachment runs through intact particles (damage < 1).  Two intact particles are linked when
they are closer than ``link`` (default 1.5 spacings) now, or when they were bonded at the start
(closer than ``link`` in the initial frame, :func:`initial_bonds`) and still interact: closer
than the kernel support 2h.  A bond held by intact material in tension outlasts the 1.5-spacing
link (intact particles dragged down a crater wall and stretched to 1.51 spacings from the
floor still feel it through the kernel); past the support it feels nothing and the bond is broken.  The
intact particles connected in this way to the base of the target (the given anchor particles,
e.g. the bottom layer) are attached.  A failed particle belongs to the target when its nearest
intact neighbour within ``link`` is attached; a failed particle with no intact neighbour, or whose
nearest one is detached, is removed.  Each detached cluster is one removed fragment.

Failed particles carry no bonds: they hold to the target by pressure alone, so they follow their
nearest intact neighbour.  Whether one in contact is flying off cannot be told from its velocity
in one frame: at the end of the rhomboid runs at 20 um the separation speeds of failed particles
from their intact neighbours (the least over those within ``link``) run from 0 to 16 m/s without a
gap, and intact neighbours in the ringing target part at 2-12 m/s (99.9th percentile of each run;
the fastest pairs at 14-52 m/s): any escape speed would be a tuning knob, so there is none.
"""

from __future__ import annotations

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

# the templates' kernel: smoothing length h = 1.2 spacings (pair_style sph/solid $(1.2*v_DX)),
# so particles interact within 2h = 2.4 spacings
KERNEL_SUPPORT = 2.4
LINK = 1.5


def initial_bonds(ids: np.ndarray, positions: np.ndarray, spacing: float, link: float | None = None) -> np.ndarray:
    """The material's bonds: id pairs (M, 2) of the particles closer than ``link`` (default 1.5
    spacings: the nearest and the diagonal neighbours of a lattice) in the initial frame."""
    link = link or LINK * spacing
    ids = np.asarray(ids).astype(np.int64)
    pairs = cKDTree(np.asarray(positions, dtype=float)).query_pairs(link, output_type="ndarray")
    return ids[pairs] if len(pairs) else np.empty((0, 2), np.int64)


def _bond_indices(ids: np.ndarray, bonds: np.ndarray) -> np.ndarray:
    """The bonds as index pairs into ``ids``; bonds of particles the frame does not hold are dropped."""
    ids = np.asarray(ids).astype(np.int64)
    if not len(ids):
        return np.empty((0, 2), np.int64)
    order = np.argsort(ids)
    where = np.searchsorted(ids[order], bonds)
    where = np.minimum(where, len(ids) - 1)
    index = order[where]
    present = np.all(ids[index] == bonds, axis=1)
    return index[present]


def detached(positions: np.ndarray, damage: np.ndarray, anchors: np.ndarray, spacing: float,
             link: float | None = None, *, ids: np.ndarray | None = None, bonds: np.ndarray | None = None,
             support: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Boolean mask of removed particles and a fragment label per particle (-1: attached).

    ``bonds`` (id pairs from :func:`initial_bonds`, with the frame's ``ids``) keep intact pairs
    linked while they are closer than ``support`` (default the kernel support, 2.4 spacings);
    without them only the present distance links."""
    link = link or LINK * spacing
    support = support or KERNEL_SUPPORT * spacing
    positions = np.asarray(positions, dtype=float)
    n = len(positions)
    intact = np.asarray(damage) < 1.0
    pairs = cKDTree(positions).query_pairs(link, output_type="ndarray").reshape(-1, 2)
    if bonds is not None and len(bonds):
        if ids is None or len(ids) != n:
            raise ValueError(f"detached: bonds need the ids of the frame's {n} particles")
        b = _bond_indices(ids, np.asarray(bonds, dtype=np.int64))
        b = b[intact[b[:, 0]] & intact[b[:, 1]]]
        held = b[np.linalg.norm(positions[b[:, 0]] - positions[b[:, 1]], axis=1) < support]
    else:
        held = np.empty((0, 2), np.int64)
    both = intact[pairs[:, 0]] & intact[pairs[:, 1]]
    p = np.vstack([pairs[both], held])
    graph = coo_matrix((np.ones(len(p)), (p[:, 0], p[:, 1])), shape=(n, n))
    _, comp = connected_components(graph, directed=False)
    attached_comps = set(comp[anchors & intact])
    attached = intact & np.isin(comp, list(attached_comps))
    # failed particles follow their nearest intact neighbour
    failed = np.nonzero(~intact)[0]
    if len(failed) and intact.any():
        itree = cKDTree(positions[intact])
        dist, idx = itree.query(positions[failed], distance_upper_bound=link)
        intact_index = np.nonzero(intact)[0]
        has = np.isfinite(dist)
        attached[failed[has]] = attached[intact_index[idx[has]]]
    removed = ~attached
    labels = np.full(n, -1)
    if removed.any():
        # a fragment holds together by the same links (its stretched bonds included)
        sub = np.nonzero(removed)[0]
        local = np.full(n, -1)
        local[sub] = np.arange(len(sub))
        edges = np.vstack([pairs, held])
        edges = local[edges[removed[edges[:, 0]] & removed[edges[:, 1]]]]
        g = coo_matrix((np.ones(len(edges)), (edges[:, 0], edges[:, 1])), shape=(len(sub), len(sub)))
        _, frag = connected_components(g, directed=False)
        labels[sub] = frag
    return removed, labels


# the templates hold the bottom two particle layers (fix setforce 0); within 2.5 spacings of the
# lowest particle catches both layers on any lattice without reaching the third
HELD_LAYERS_REACH = 2.5


def held_base_ids(ids: np.ndarray, height: np.ndarray, spacing: float) -> np.ndarray:
    """Ids of the held base of a target (its anchors for :func:`detached`) from the initial
    positions: the particles within 2.5 spacings of the lowest one along the vertical."""
    ids, height = np.asarray(ids), np.asarray(height, dtype=float)
    return ids[height < height.min() + HELD_LAYERS_REACH * spacing]


def anchor_ids(ids: np.ndarray, height: np.ndarray, spacing: float, fine_depth: float | None = None) -> np.ndarray:
    """The particles that hold a target in place for the removal: its held base and, in a graded
    target (its surface at height 0, a fine band ``fine_depth`` deep above coarser particles;
    ``height`` is y in 2D, z in 3D), every particle below the band and the band's two lowest
    rows, initially lower than 2.5 fine spacings above the band's floor.  The band is deeper
    than any crater, so nothing below it comes loose, and the removal's links, sized by the fine
    spacing, need not span the coarse one."""
    ids = np.asarray(ids)
    base = held_base_ids(ids, height, spacing)
    if fine_depth is None:
        return base
    return np.union1d(base, ids[np.asarray(height) < -fine_depth + HELD_LAYERS_REACH * spacing])


def removed_mass(masses: np.ndarray, removed: np.ndarray) -> float:
    return float(masses[removed].sum())
