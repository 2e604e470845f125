"""Surface profiles on hand-built particle sets with answers that can be counted."""

import numpy as np
import pytest

from erosim.analysis.surface import crater_metrics_2d, surface_profile


def _lattice(nx, ny, dx):
    x, y = np.meshgrid((np.arange(nx) + 0.5) * dx - 0.5 * nx * dx, -(np.arange(ny) + 0.5) * dx)
    return x.ravel(), y.ravel()


def test_flat_surface_is_at_the_particle_tops():
    x, y = _lattice(20, 5, 1.0)
    c, p = surface_profile(x, y, 1.0, -10.0, 10.0)
    np.testing.assert_allclose(p, 0.0)


def test_notch_of_known_depth_and_area():
    """Remove the top 3 particles of 4 adjacent columns: depth 3 dx, crater area 12 dx^2."""
    dx = 2.0
    x, y = _lattice(20, 8, dx)
    notch = (np.abs(x) < 4.0) & (y > -3 * dx)
    c, p = surface_profile(x[~notch], y[~notch], dx, -20.0, 20.0)
    m = crater_metrics_2d(c, p, 0.0)
    assert m["depth"] == pytest.approx(3 * dx)
    assert m["crater_area"] == pytest.approx(12 * dx * dx)
    assert m["lip_height"] == 0.0


def test_the_two_rims_are_read_on_their_own_sides_of_the_crater():
    """A notch 2 deep with a rim 3 particles high on its left and 1 high on its right: lip 3 dx,
    left rim 3 dx, right rim 1 dx; a far raised bump is not a rim."""
    dx = 1.0
    x, y = _lattice(30, 6, dx)
    notch = (np.abs(x) < 2.0) & (y > -2 * dx)
    x, y = x[~notch], y[~notch]
    x = np.append(x, [-2.5, -2.5, -2.5, 2.5, 13.5])        # rims beside the notch, a bump far off
    y = np.append(y, [0.5, 1.5, 2.5, 0.5, 0.5])
    c, p = surface_profile(x, y, dx, -15.0, 15.0)
    m = crater_metrics_2d(c, p, 0.0, tolerance=0.02 * dx)
    assert m["depth"] == pytest.approx(2 * dx)
    assert m["lip_height"] == pytest.approx(3 * dx)
    assert m["lip_left_height"] == pytest.approx(3 * dx)
    assert m["lip_right_height"] == pytest.approx(1 * dx)


def test_pileup_and_subsurface_void_are_seen_as_a_profilometer_would():
    dx = 1.0
    x, y = _lattice(10, 6, dx)
    keep = ~((x > 0) & (x < 2) & (y < -1) & (y > -4))      # a buried void: invisible from above
    x, y = x[keep], y[keep]
    x = np.append(x, [3.5, 3.5])                             # a lip two particles high
    y = np.append(y, [0.5, 1.5])
    c, p = surface_profile(x, y, dx, -5.0, 5.0)
    m = crater_metrics_2d(c, p, 0.0)
    assert m["depth"] == 0.0
    assert m["lip_height"] == pytest.approx(2.0)
    assert m["pileup_area"] == pytest.approx(2.0)


def test_a_gap_between_particles_is_bridged_not_seen_through():
    dx = 1.0
    x, y = _lattice(10, 3, dx)
    keep = np.abs(x - 0.5) > 0.1                             # one empty column, full depth
    c, p = surface_profile(x[keep], y[keep], dx, -5.0, 5.0)
    assert np.all(np.isfinite(p))
    np.testing.assert_allclose(p, 0.0)


def test_a_one_cell_crack_is_bridged_like_a_stylus_would():
    from erosim.analysis.surface import bridge_slits

    z = np.array([0.0, -1.0, -2.0, -9.0, -2.0, -1.0, 0.0])
    bridged, n = bridge_slits(z, 1.0)
    assert n == 1 and bridged[3] == -2.0
    v = np.array([0.0, -1.0, -2.0, -2.5, -2.0, -1.0, 0.0])       # a real V bottom is kept
    assert bridge_slits(v, 1.0)[1] == 0


def test_columns_shifted_onto_cell_edges_do_not_open_false_dips():
    """Columns displaced by half a cell (their centres on cell edges, with 1 % jitter either
    way) still give a flat surface, as a stylus would see it."""
    dx = 1.0
    x, y = _lattice(20, 6, dx)
    rng = np.random.default_rng(0)
    x = x + 0.5 * dx + rng.uniform(-0.01, 0.01, len(x))
    c, p = surface_profile(x, y, dx, -10.0, 10.0)
    inner = p[1:-1]
    assert np.nanmax(np.abs(inner)) < 0.1 * dx


def test_side_faces_drawn_in_are_not_read_as_a_deep_crater():
    """A notch 2 deep and 4 wide in a 20 x 8 lattice whose free side columns have drawn in above
    the held base (the bottom two rows): the left one by 1.2 spacings, the right one by 1.5.  The
    outermost cells of the original width then hold only the base, 6 below the surface, which
    used to be the 'deepest point'; the scan over the top face as it stands finds the notch."""
    from erosim.analysis.surface import scan_limits, top_face_edges

    dx = 1.0
    x, y = _lattice(20, 8, dx)
    ids = np.arange(len(x))
    edges = top_face_edges(ids, np.c_[x, y], dx)
    [(low, high)] = edges
    assert x[low].tolist() == [-9.5] and x[high].tolist() == [9.5]
    notch = (np.abs(x) < 2.0) & (y > -2 * dx)
    above_base = y > -6 * dx
    moved = x.copy()
    moved[(x == -9.5) & above_base] += 1.2
    moved[(x == 9.5) & above_base] -= 1.5
    keep = ~notch
    c, p = surface_profile(moved[keep], y[keep], dx, -10.0, 10.0)
    assert crater_metrics_2d(c, p, 0.0)["depth"] == pytest.approx(6.0)     # the fault
    [(lo, hi)] = scan_limits(edges, ids[keep], np.c_[moved, y][keep], dx, [(-10.0, 10.0)])
    assert (lo, hi) == (pytest.approx(-9.0), pytest.approx(9.0))      # the innermost edge particles: -8.3, 8.0
    c, p = surface_profile(moved[keep], y[keep], dx, lo, hi)
    m = crater_metrics_2d(c, p, 0.0)
    assert m["depth"] == pytest.approx(2.0)
    assert m["crater_area"] == pytest.approx(8.0)
    assert np.nanmin(p) == pytest.approx(-2.0)


def test_scan_limits_keep_the_default_where_the_edge_particles_are_gone():
    from erosim.analysis.surface import scan_limits, top_face_edges

    x, y = _lattice(6, 3, 1.0)
    ids = np.arange(len(x))
    edges = top_face_edges(ids, np.c_[x, y], 1.0)
    gone = (x == -2.5) & (y == -0.5)
    [(lo, hi)] = scan_limits(edges, ids[~gone], np.c_[x, y][~gone], 1.0, [(-4.0, 4.0)])
    assert (lo, hi) == (-4.0, 3.0)
