"""Fragment attribution on hand-built particle sets and erodent paths whose answers can be
counted: which erodent removed what, and whether it was a chip, a lip or a tunnelling pry-out."""

import math

import numpy as np
import pytest

from erosim.analysis.attribution import Stage, attribute, totals
from erosim.analysis.erodents import COL, TRAJECTORY_COLUMNS, ErodentShape, rhomboid_outline

DX = 1.0
MASS = 2.5          # per particle


def _target(nx=30, ny=8):
    """A square lattice, tops at y = 0 (centres at -0.5, -1.5, ...), x centres +-0.5, +-1.5, ..."""
    x, y = np.meshgrid((np.arange(nx) + 0.5) * DX - 0.5 * nx * DX, -(np.arange(ny) + 0.5) * DX)
    return np.column_stack([x.ravel(), y.ravel()])


def _rows(eid, t, x, y, vx, vy=0.0, contacts=1, active=1):
    """Trajectory rows of one erodent moving along (x(t), y(t)) without turning."""
    n = len(t)
    rows = np.zeros((n, len(TRAJECTORY_COLUMNS)))
    rows[:, COL["step"]] = np.arange(n)
    rows[:, COL["time"]] = t
    rows[:, COL["id"]] = eid
    rows[:, COL["x"]], rows[:, COL["y"]] = x, y
    rows[:, COL["vx"]], rows[:, COL["vy"]] = vx, vy
    rows[:, COL["qw"]] = 1.0
    rows[:, COL["contacts"]] = contacts
    rows[:, COL["active"]] = active
    return rows


def _fly_off(positions, members, dy=20.0):
    """The members carried well clear of the target (detached, intact)."""
    after = positions.copy()
    after[members, 1] += dy
    return after


def _anchors(ids, pos):
    return ids[pos[:, 1] < pos[:, 1].min() + 0.6]


def test_chip_ahead_of_the_cutting_vertex_is_the_impacting_erodents():
    """A square with a vertex down cuts along y = -1.5 from x = -6 to x = 4; the two surface
    particles at x = -2.5 and -1.5 (ahead of the vertex at first contact, x = -6) leave."""
    pos = _target()
    ids = np.arange(1, len(pos) + 1)
    square = ErodentShape(rhomboid_outline(45.0, 6.0), math.pi / 2)       # vertices at +-3 on x and y
    t = np.linspace(0.0, 1.0, 41)
    traj = {1: _rows(1, t, -6.0 + 10.0 * t, np.full_like(t, 1.5), vx=10.0),
            2: _rows(2, t, 10.0 + 0 * t, np.full_like(t, 30.0), vx=10.0, contacts=0)}   # far above
    chip = np.isclose(pos[:, 1], -0.5) & np.isin(pos[:, 0], [-2.5, -1.5])
    stage = Stage(1, ids, pos, _fly_off(pos, chip), np.zeros(len(pos)), (1, 2), 0.0, 1.0)
    frags = attribute([stage], traj, {1: square, 2: square}, _anchors(ids, pos), DX, 0.0, MASS)
    assert len(frags) == 1
    f = frags[0]
    assert f["erodent"] == 1 and f["mechanism"] == "chip"
    assert f["particles"] == 2 and f["mass_kg"] == pytest.approx(2 * MASS)
    assert f["raised_fraction"] == 0.0 and f["roofed_fraction"] == 0.0 and f["ahead_fraction"] == 1.0


def test_lip_of_an_earlier_impact_knocked_off_by_the_next_one_counted_once():
    """Stage 1 leaves a 3-particle lip above the surface (nothing removed); stage 2 carries it
    away together with one particle that stage 1 had already removed (not counted again)."""
    pos = _target()
    ids = np.arange(1, len(pos) + 1)
    lip = np.array([[4.5, 0.5], [5.5, 0.5], [5.5, 1.5]])               # centres above y0 = 0
    # stage 1 (hand-built, not a simulation): the lip is there from the start; a surface
    # particle under the first erodent leaves
    start = np.vstack([pos, lip])
    flyer = np.nonzero(np.isclose(start[:, 0], -12.5) & np.isclose(start[:, 1], -0.5))[0]
    after1 = _fly_off(start, flyer, dy=30.0)
    ids = np.arange(1, len(start) + 1)
    anchors = _anchors(ids, start)
    t1, t2 = np.linspace(0.0, 1.0, 21), np.linspace(1.0, 2.0, 21)
    square = ErodentShape(rhomboid_outline(45.0, 4.0), math.pi / 2)
    traj = {1: _rows(1, t1, -12.5 + 0 * t1, 2.0 - 3.0 * (t1 - 0.0), vx=0.0, vy=-3.0),
            2: _rows(2, t2, 2.0 + 4.0 * (t2 - 1.0), np.full_like(t2, 2.4), vx=4.0)}
    lip_ids = ids[-3:]
    after2 = after1.copy()
    after2[-3:, 1] += 25.0
    after2[flyer, 1] += 5.0
    stages = [Stage(1, ids, start, after1, np.zeros(len(ids)), (1,), 0.0, 1.0),
              Stage(2, ids, after1, after2, np.zeros(len(ids)), (2,), 1.0, 2.0)]
    frags = attribute(stages, traj, {1: square, 2: square}, anchors, DX, 0.0, MASS)
    assert [(f["group"], f["erodent"], f["particles"]) for f in frags] == [(1, 1, 1), (2, 2, 3)]
    assert frags[0]["mechanism"] == "other"          # erodent 1 falls along the normal: it cuts no chip
    assert frags[1]["mechanism"] == "lip" and frags[1]["raised_fraction"] == 1.0
    assert sorted(frags[1]["ids"]) == sorted(lip_ids.tolist())
    tot = totals(frags)
    assert tot["by_mechanism"]["lip"]["mass_kg"] == pytest.approx(3 * MASS)
    assert tot["by_mechanism"]["other"]["mass_kg"] == pytest.approx(MASS)
    assert tot["removed_mass_by_group_kg"] == {"1": pytest.approx(MASS), "2": pytest.approx(3 * MASS)}


def test_roof_over_a_tunnelling_erodent_is_a_pry_out():
    """A flat rhombus (diagonals 6 and 2) travels right entirely below the surface (centre at
    y = -3.5, top vertex at -2.5); the two columns of surface material over its back half
    (x = -0.5 and -1.5 when its centre is at x = 0, two particles deep) are pried out."""
    pos = _target(ny=10)
    ids = np.arange(1, len(pos) + 1)
    flat = ErodentShape(rhomboid_outline(math.degrees(math.atan(3.0)) - 0.0, 6.0), 0.0)
    np.testing.assert_allclose(flat.vertices[1], [0.0, 1.0])           # short half-diagonal 1
    t = np.linspace(0.0, 1.0, 41)
    traj = {1: _rows(1, t, -4.0 + 4.0 * t, np.full_like(t, -3.5), vx=4.0)}
    roof = np.isin(pos[:, 0], [-1.5, -0.5]) & (pos[:, 1] > -2.0)
    assert roof.sum() == 4
    stage = Stage(1, ids, pos, _fly_off(pos, roof), np.zeros(len(pos)), (1,), 0.0, 1.0)
    frags = attribute([stage], traj, {1: flat}, _anchors(ids, pos), DX, 0.0, MASS)
    assert len(frags) == 1
    assert frags[0]["mechanism"] == "pry-out" and frags[0]["roofed_fraction"] == 1.0
    assert frags[0]["mass_kg"] == pytest.approx(4 * MASS)


def test_fragment_goes_to_the_nearest_of_two_erodents_of_a_group():
    """Two erodents in one launch group, 10 apart; the chip is cut in front of the second."""
    pos = _target(nx=40)
    ids = np.arange(1, len(pos) + 1)
    square = ErodentShape(rhomboid_outline(45.0, 4.0), math.pi / 2)
    t = np.linspace(0.0, 1.0, 21)
    traj = {1: _rows(1, t, -14.0 + 4.0 * t, np.full_like(t, 1.0), vx=4.0),
            2: _rows(2, t, 2.0 + 4.0 * t, np.full_like(t, 1.0), vx=4.0)}
    chip = np.isclose(pos[:, 1], -0.5) & np.isin(pos[:, 0], [3.5, 4.5, 5.5])
    stage = Stage(1, ids, pos, _fly_off(pos, chip), np.zeros(len(pos)), (1, 2), 0.0, 1.0)
    frags = attribute([stage], traj, {1: square, 2: square}, _anchors(ids, pos), DX, 0.0, MASS)
    assert [(f["erodent"], f["mechanism"], f["particles"]) for f in frags] == [(2, "chip", 3)]
    assert frags[0]["distance_m"] == 0.0                               # the square swept through it


def test_failed_particles_left_behind_are_not_a_fragment():
    """A failed (D = 1) particle still resting on the crater floor stays attached: no fragment."""
    pos = _target()
    ids = np.arange(1, len(pos) + 1)
    damage = np.zeros(len(pos))
    damage[np.isclose(pos[:, 1], -0.5) & np.isclose(pos[:, 0], 0.5)] = 1.0
    t = np.linspace(0.0, 1.0, 5)
    traj = {1: _rows(1, t, t, np.full_like(t, 5.0), vx=1.0)}
    stage = Stage(1, ids, pos, pos, damage, (1,), 0.0, 1.0)
    square = ErodentShape(rhomboid_outline(45.0, 4.0), 0.0)
    assert attribute([stage], traj, {1: square}, _anchors(ids, pos), DX, 0.0, MASS) == []


def test_material_over_the_front_of_a_buried_erodent_is_not_a_pry_out():
    """The same buried flat rhombus; the removed columns (x = 0.5 and 1.5) stayed over its
    front faces, whose normals point along the travel: pushed ahead, a chip, not a roof."""
    pos = _target(ny=10)
    ids = np.arange(1, len(pos) + 1)
    flat = ErodentShape(rhomboid_outline(math.degrees(math.atan(3.0)), 6.0), 0.0)
    t = np.linspace(0.0, 1.0, 41)
    traj = {1: _rows(1, t, -4.0 + 4.0 * t, np.full_like(t, -3.5), vx=4.0)}
    front = np.isin(pos[:, 0], [0.5, 1.5]) & (pos[:, 1] > -2.0)
    stage = Stage(1, ids, pos, _fly_off(pos, front), np.zeros(len(pos)), (1,), 0.0, 1.0)
    frags = attribute([stage], traj, {1: flat}, _anchors(ids, pos), DX, 0.0, MASS)
    assert [(f["mechanism"], f["roofed_fraction"]) for f in frags] == [("chip", 0.0)]


def test_the_mechanism_of_an_impact_is_the_one_that_removed_most():
    from erosim.workflow.sequence_analysis import dominant_mechanism

    assert dominant_mechanism([]) == "pile-up"
    frags = [{"mechanism": "chip", "mass_kg": 1.0}, {"mechanism": "pry-out", "mass_kg": 0.7},
             {"mechanism": "pry-out", "mass_kg": 0.7}]
    assert dominant_mechanism(frags) == "tunnelling pry-out"


@pytest.mark.parametrize("vx, mechanism", [(0.0, "other"), (-1.0, "other"), (1.0, "chip")])
def test_a_chip_needs_a_cutting_direction(vx, mechanism):
    """A square, vertex down, descends onto the surface; a rim particle right of the vertex
    (x = 2.5) leaves.  Falling along the normal (vx = 0) there is no "ahead": lip-crest failure,
    ``other``.  Moving right it lies ahead of the cutting vertex: a chip.  Moving left it lies
    behind: ``other``."""
    pos = _target()
    ids = np.arange(1, len(pos) + 1)
    square = ErodentShape(rhomboid_outline(45.0, 4.0), math.pi / 2)       # vertices at +-2
    t = np.linspace(0.0, 1.0, 21)
    traj = {1: _rows(1, t, vx * t, 3.0 - 4.0 * t, vx=vx, vy=-4.0, contacts=(t > 0.25).astype(float))}
    rim = np.isclose(pos[:, 1], -0.5) & np.isclose(pos[:, 0], 2.5)
    stage = Stage(1, ids, pos, _fly_off(pos, rim), np.zeros(len(pos)), (1,), 0.0, 1.0)
    frags = attribute([stage], traj, {1: square}, _anchors(ids, pos), DX, 0.0, MASS)
    assert [(f["erodent"], f["particles"], f["mechanism"]) for f in frags] == [(1, 1, mechanism)]
