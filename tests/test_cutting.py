"""The chip rule of 3D impacts (erosim.analysis.cutting) on hand-built trajectories."""

import math

import numpy as np

from erosim.analysis.cutting import chip_cut, cutting_direction, lowest_vertex_at_first_contact
from erosim.analysis.erodents import COL, TRAJECTORY_COLUMNS

CUBE = np.array([[x, y, z] for x in (-1.0, 1.0) for y in (-1.0, 1.0) for z in (-1.0, 1.0)])   # side 2


def _traj(velocity, q_touch=(1.0, 0.0, 0.0, 0.0)):
    """Two rows: the launch (no contact) and the first contact at centre (5, 0, 1.5), turned by q_touch."""
    rows = np.zeros((2, len(TRAJECTORY_COLUMNS)))
    rows[:, COL["vx"]:COL["vz"] + 1] = velocity
    rows[0, COL["qw"]] = 1.0
    rows[1, COL["qw"]:COL["qz"] + 1] = q_touch
    rows[1, COL["x"]:COL["z"] + 1] = (5.0, 0.0, 1.5)
    rows[1, COL["contacts"]] = 3
    return rows


def test_a_launch_along_the_normal_has_no_cutting_direction():
    assert cutting_direction((0.0, 0.0, -100.0)) is None
    np.testing.assert_allclose(cutting_direction((30.0, 40.0, -100.0)), (0.6, 0.8, 0.0))


def test_the_lowest_vertex_follows_the_rotation_since_launch():
    """Turned 45 deg about y at first contact, the cube stands on an edge: its lowest points are
    sqrt(2) below the centre (z = 1.5 - 1.414), at x = 5."""
    h = math.sin(math.pi / 8)
    tip = lowest_vertex_at_first_contact(_traj((10.0, 0.0, -10.0), (math.cos(math.pi / 8), 0.0, h, 0.0)), CUBE)
    np.testing.assert_allclose(tip[[0, 2]], (5.0, 1.5 - math.sqrt(2.0)), atol=1e-12)


def test_removed_material_ahead_of_the_tip_is_a_chip_only_when_sliding():
    """Tip at (4, -1, 0.5) moving +x: particles at x = 6, 7 and 3.5 (within one spacing behind)
    are ahead; at x = 2 and 1 behind.  3 of 5 ahead is a chip; 2 of 5 is not; the same particles
    under a launch along the normal are never a chip."""
    ahead = np.array([[6.0, 0.0, 0.0], [7.0, 0.0, 0.0], [3.5, 0.0, 0.0]])
    behind = np.array([[2.0, 0.0, 0.0], [1.0, 0.0, 0.0]])
    sliding = _traj((50.0, 0.0, -50.0))
    assert chip_cut(np.vstack([ahead, behind]), sliding, CUBE, 1.0)
    assert not chip_cut(np.vstack([ahead[:2], behind, [[0.0, 0.0, 0.0]]]), sliding, CUBE, 1.0)
    assert not chip_cut(np.vstack([ahead, behind]), _traj((0.0, 0.0, -70.0)), CUBE, 1.0)
    assert not chip_cut(np.zeros((0, 3)), sliding, CUBE, 1.0)
