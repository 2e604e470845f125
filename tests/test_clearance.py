"""The setback that lets one particle of a launch group start clear of another
(spec.clearance): hand-counted cube cases, and random convex pieces checked against an
exact distance computed independently (tests/hull_distance.py)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hull_distance import hull_distance

from erosim.spec.clearance import setback_to_clear

DOWN = np.array([0.0, 0.0, -1.0])      # flight at 90 deg: moving back is moving up


def _cube(side):
    c = 0.5 * side
    return np.array([[x, y, z] for x in (-c, c) for y in (-c, c) for z in (-c, c)])


def test_face_to_face_cubes_go_back_by_their_side_plus_the_gap():
    """Two 40 um cubes at one place, flying straight down: the one behind starts one side plus
    the gap higher (their faces meet squarely, where the rule is exact); the bounding spheres
    would put it sqrt(3) sides plus the gap back."""
    side, gap = 40e-6, 5e-6
    s = setback_to_clear([_cube(side)], [_cube(side)], np.zeros(3), DOWN, gap)
    assert s == pytest.approx(side + gap, rel=1e-12)
    # a little nearer and the faces are closer than the gap
    a, b = _cube(side), _cube(side) + (s - 0.01e-6) * -DOWN
    assert (b[:, 2].min() - a[:, 2].max()) < gap


def test_particles_already_clear_or_beside_the_path_stay_where_they_are():
    side, gap = 40e-6, 5e-6
    above = np.array([0.0, 0.0, side + 2 * gap])          # already behind, clear by two gaps
    assert setback_to_clear([_cube(side)], [_cube(side)], above, DOWN, gap) == 0.0
    beside = np.array([side + 2 * gap, 0.0, 0.0])         # off to the side: the path never meets it
    assert setback_to_clear([_cube(side)], [_cube(side)], beside, DOWN, gap) == 0.0
    # half a side to the side and overlapping: still one side plus the gap up (the faces overlap)
    half = np.array([0.5 * side, 0.0, 0.0])
    assert setback_to_clear([_cube(side)], [_cube(side)], half, DOWN, gap) == pytest.approx(side + gap, rel=1e-12)


def test_a_particle_of_two_pieces_clears_by_its_farthest_piece():
    """An L of two cubes (one on top of the other) behind one cube: the lower cube of the L
    decides, so it goes back by one side plus the gap."""
    side, gap = 20e-6, 2e-6
    low = _cube(side) + np.array([0.0, 0.0, -0.5 * side])
    high = _cube(side) + np.array([0.0, 0.0, 0.5 * side])
    s = setback_to_clear([low, high], [_cube(side)], np.array([0.0, 0.0, 0.5 * side]), DOWN, gap)
    assert s == pytest.approx(side + gap, rel=1e-12)


_points = st.lists(st.tuples(*[st.floats(-25.0, 25.0)] * 3), min_size=5, max_size=12)


@settings(max_examples=40, deadline=None)
@given(a=_points, b=_points, offset=st.tuples(*[st.floats(-30.0, 30.0)] * 3),
       theta=st.floats(0.05, 1.52), phi=st.floats(0.0, 6.28), gap=st.floats(0.5, 5.0))
def test_random_convex_pieces_start_at_least_the_gap_apart(a, b, offset, theta, phi, gap):
    """For convex pieces of any shape, the one behind set back by the rule (and further) is at
    least the gap from the other (their distance from the surface triangles of the Minkowski
    difference), and never further back than the bounding spheres would put it."""
    a, b = np.array(a) * 1e-6, np.array(b) * 1e-6
    if np.linalg.matrix_rank(a - a.mean(0)) < 3 or np.linalg.matrix_rank(b - b.mean(0)) < 3:
        return
    a, b = a - a.mean(0), b - b.mean(0)
    d, g = np.array(offset) * 1e-6, gap * 1e-6
    u = np.array([np.sin(theta) * np.cos(phi), np.sin(theta) * np.sin(phi), -np.cos(theta)])
    s = setback_to_clear([b], [a], d, u, g)
    assert s >= 0.0
    reach = np.linalg.norm(a, axis=1).max() + np.linalg.norm(b, axis=1).max() + g
    du = d @ u
    sphere = max(0.0, du + np.sqrt(max(du * du - d @ d + reach * reach, 0.0)))
    assert s <= sphere * (1 + 1e-12) + 1e-18
    for extra in (0.0, 0.5 * g, 10e-6, 60e-6):
        behind = b + d - (s + extra) * u
        assert hull_distance(a, behind) >= g * (1 - 1e-9)
