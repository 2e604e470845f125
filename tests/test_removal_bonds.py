"""Removal with the material's bonds (erosim.analysis.removal): hand-built 2D lattices whose
attached and removed particles can be counted by hand.  Spacing 1; link 1.5; support 2.4."""

import numpy as np
import pytest

from erosim.analysis.removal import detached, initial_bonds


def _slab(nx, ny):
    """An nx x ny square lattice, spacing 1, rows y = 0 .. ny-1; ids 1..n in row-major order."""
    x, y = np.meshgrid(np.arange(nx, dtype=float), np.arange(ny, dtype=float), indexing="xy")
    pos = np.column_stack([x.ravel(), y.ravel()])
    return np.arange(1, len(pos) + 1), pos


def _stretched(lift):
    """A 5 x 3 slab and a two-particle stack above its middle column; the stack, first bonded at
    spacing 1, is lifted by ``lift`` (its lower particle then sits 1 + lift above the slab)."""
    ids, pos = _slab(5, 3)
    stack = np.array([[2.0, 3.0], [2.0, 4.0]])
    ids = np.concatenate([ids, [100, 101]])
    start = np.vstack([pos, stack])
    now = np.vstack([pos, stack + [0.0, lift]])
    anchors = start[:, 1] == 0.0
    return ids, start, now, anchors


@pytest.mark.parametrize("lift, removed_with_bonds", [
    (0.3, False),     # 1.3 from the slab: within the link, attached either way
    (0.6, False),     # 1.6: past the link, but the bond holds within the support 2.4
    (1.5, True),      # 2.5: past the support, the bond is broken
])
def test_a_stretched_bond_holds_within_the_kernel_support(lift, removed_with_bonds):
    ids, start, now, anchors = _stretched(lift)
    damage = np.zeros(len(now))
    bonds = initial_bonds(ids, start, 1.0)
    removed, labels = detached(now, damage, anchors, 1.0, ids=ids, bonds=bonds)
    assert removed[-2:].tolist() == [removed_with_bonds] * 2
    assert not removed[:-2].any()
    # without the bonds the present distance alone links: the stack leaves at 1.6 already
    plain, _ = detached(now, damage, anchors, 1.0)
    assert plain[-2:].tolist() == [lift > 0.5] * 2
    if removed_with_bonds:
        assert len(set(labels[removed])) == 1       # one fragment of two particles


def test_initial_bonds_are_nearest_and_diagonal_neighbours():
    """On a 3 x 3 lattice: 12 nearest-neighbour and 8 diagonal bonds (sqrt 2 < 1.5 < 2)."""
    ids, pos = _slab(3, 3)
    bonds = initial_bonds(ids, pos, 1.0)
    assert len(bonds) == 20
    assert set(np.unique(bonds)) == set(ids)


def test_failed_particles_carry_no_bonds():
    """A failed particle bonded at the start follows its nearest intact neighbour within the link
    only: lifted to 1.6 it is removed, though its bond would still be within the support."""
    ids, start, now, anchors = _stretched(0.6)
    damage = np.zeros(len(now))
    damage[-2] = 1.0                                  # the lower particle of the stack failed
    removed, _ = detached(now, damage, anchors, 1.0, ids=ids, bonds=initial_bonds(ids, start, 1.0))
    # the slab is 1.6 below the failed particle; its nearest intact neighbour is the upper one,
    # 1.0 above, which is cut off: its only bond ran through the failed particle
    assert removed[-2:].tolist() == [True, True]


def test_an_intact_particle_bonded_only_through_a_failed_one_is_removed():
    """The lower particle of the stack fails, resting on the slab (0.9 above its top row); the
    upper one, 1.1 above it and 2.0 above the slab, was bonded to the lower one alone."""
    ids, start, now, anchors = _stretched(0.0)
    now[-2, 1] -= 0.1
    damage = np.zeros(len(now))
    damage[-2] = 1.0
    removed, _ = detached(now, damage, anchors, 1.0, ids=ids, bonds=initial_bonds(ids, start, 1.0))
    # the failed particle's nearest intact neighbour is the slab's: attached
    assert np.nonzero(removed)[0].tolist() == [len(now) - 1]


def test_bonds_of_particles_the_frame_lacks_are_dropped():
    ids, start, now, anchors = _stretched(0.6)
    bonds = np.vstack([initial_bonds(ids, start, 1.0), [[101, 9999]]])
    removed, _ = detached(now, np.zeros(len(now)), anchors, 1.0, ids=ids, bonds=bonds)
    assert not removed.any()


def test_bonds_without_the_frame_ids_are_refused():
    ids, start, now, anchors = _stretched(0.6)
    with pytest.raises(ValueError, match="bonds need the ids of the frame's 17 particles"):
        detached(now, np.zeros(len(now)), anchors, 1.0, bonds=initial_bonds(ids, start, 1.0))
