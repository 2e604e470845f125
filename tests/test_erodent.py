"""fix erodent: conservation, rigid-body response, MPI, restarts, and bad input."""

import textwrap

import numpy as np
import pytest

import datafiles
from erosim.analysis.lammps_output import read_ave_time

CUBE = 6.0e-4
CUBE_MASS = 7800.0 * CUBE**3
CUBE_INERTIA = CUBE_MASS * CUBE**2 / 6.0


def _totals(dump, row):
    """Linear and angular momentum (about the origin) of target + erodent (a cube)."""
    m, x, v = dump[:, 1], dump[:, 2:5], dump[:, 5:8]
    p = (m[:, None] * v).sum(0) + CUBE_MASS * row[6:9]
    ang = (m[:, None] * np.cross(x, v)).sum(0) + CUBE_MASS * np.cross(row[3:6], row[6:9]) + CUBE_INERTIA * row[9:12]
    return p, ang


@pytest.mark.parametrize("mu", [0.0, 0.1])
def test_oblique_spinning_impact_conserves_momentum_and_energy(lammps, mu):
    """A tilted, spinning steel cube hits a free Al6061-T6 block at 40 m/s and 60 deg: linear and
    angular momentum of erodent plus target conserved to 1e-6 relative (contact forces act on
    the erodent at the particle, the kernel-corrected SPH forces carry no net torque), total
    energy (kinetic + internal + contact + erodent + friction and damping work) within 1 %."""
    run = lammps(datafiles.ERODENT_BLOCK,
                 {"ANGLE": 60.0, "TILT": 30.0, "OMEGA": 2.0e4, "STRENGTH": "johnson_cook", "MU": mu, "NSTEP": 2000})
    traj = np.loadtxt(run / "erodent.txt")
    p0, l0 = _totals(np.loadtxt(run / "initial.dump", skiprows=9), traj[0])
    p1, l1 = _totals(np.loadtxt(run / "final.dump", skiprows=9), traj[-1])
    np.testing.assert_allclose(p1, p0, rtol=0, atol=1e-6 * np.abs(p0).max())
    np.testing.assert_allclose(l1, l0, rtol=0, atol=1e-6 * np.abs(l0).max())
    e = read_ave_time(run / "momentum.txt")
    etot = e["v_etot"]
    assert np.max(np.abs(etot - etot[0])) < 0.01 * etot[0]
    assert e["v_econtacts"].max() >= 5             # there was an impact (an edge first)
    assert np.linalg.norm(traj[-1][6:9]) < 0.5 * 40.0   # that took most of the cube's speed
    if mu > 0:
        # friction did work, tallied as sliding energy: 0.95 % of the total with the exact contact
        # surface (11.3 % with the plane distance, whose normal flips across the edge's diagonal
        # and makes the particles under the leading edge slide along the face they are held to)
        assert e["f_ero[2]"][-1] > 0.005 * etot[0]
    else:
        assert e["f_ero[2]"][-1] == 0.0


def test_cube_landing_flat_rebounds_without_rotation(lammps):
    """A cube landing flat on a stiff elastic block rebounds straight: no spurious spin."""
    run = lammps(datafiles.ERODENT_BLOCK, {"ANGLE": 90.0, "TILT": 0.0, "STRENGTH": "elastic", "NSTEP": 1500})
    traj = np.loadtxt(run / "erodent.txt")
    v_end, w_end = traj[-1][6:9], traj[-1][9:12]
    assert v_end[2] > 2.0                                   # rebounding, 40 m/s impact
    assert np.abs(v_end[:2]).max() < 1e-6 * 40.0
    assert np.abs(w_end).max() * CUBE < 1e-6 * 40.0        # rim speed from spin negligible


@pytest.mark.mpi
def test_mpi_two_ranks_give_the_same_trajectory(lammps):
    kw = {"ANGLE": 60.0, "TILT": 30.0, "OMEGA": 2.0e4, "STRENGTH": "johnson_cook", "MU": 0.1, "NSTEP": 800}
    one = np.loadtxt(lammps(datafiles.ERODENT_BLOCK, kw, subdir="np1") / "erodent.txt")
    two = np.loadtxt(lammps(datafiles.ERODENT_BLOCK, kw, nprocs=2, subdir="np2") / "erodent.txt")
    for cols in (slice(3, 6), slice(6, 9), slice(9, 12)):    # position, velocity, spin
        scale = np.abs(one[:, cols]).max()
        assert np.max(np.abs(two[:, cols] - one[:, cols])) <= 1e-8 * scale


# ---------------------------------------------------------------- bad input and restarts

TARGET = """
units si
atom_style sphere
atom_modify map array
comm_modify vel yes
lattice sc 1.0e-4 origin 0.5 0.5 0.5
region box block 0 8 0 8 0 16
create_box 1 box
region t block 0 8 0 8 0 4
create_atoms 1 region t
set group all mass $(2800*1e-12)
set group all diameter 1e-4
pair_style sph/solid 1.2e-4
pair_coeff 1 1 density 2800 shear 26e9 eos mie_gruneisen 5240 1.4 1.97 strength johnson_cook 335e6 85e6 0.11 1 296 925
neighbor 3e-5 bin
fix integrate all sph/solid/integrate cfl 0.3
"""


def _script(tmp_path, body, files=None):
    for name, text in (files or {}).items():
        (tmp_path / name).write_text(textwrap.dedent(text))
    path = tmp_path / "in.test"
    path.write_text(textwrap.dedent(TARGET) + textwrap.dedent(body))
    return path


@pytest.mark.parametrize(
    "definition, expected",
    [
        ("erodent 7\n density 7800\n position 4e-4 4e-4 3.5e-4\n shape box 2e-4 2e-4 2e-4\nend\n",
         "erodent 7 starts inside the target: particle"),
        ("erodent 3\n density 7800\n position 4e-4 4e-4 1e-3\n"
         " piece 4 4\n 0 0 0\n 1e-4 0 0\n 0 1e-4 0\n 0 0 1e-4\n 3 0 1 2\n 3 0 1 3\n 3 0 3 2\n 3 1 2 3\nend\n",
         "erodent 3 piece 1"),
        ("erodent 3\n density 7800\n position 4e-4 4e-4 1e-3\n"
         " piece 4 4\n 0 0 0\n 1e-4 0 0\n 0 1e-4 0\n 0 0 1e-4\n 3 0 1 2\n 3 0 3 1\n 3 0 2 3\n 3 1 3 2\nend\n",
         "erodent 3 piece 1: inside-out"),
        ("erodent 2\n density 7800\n position 4e-4 4e-4 1e-3\n"
         " piece 5 5\n 0 0 0\n 2e-4 1e-4 0\n 0 2e-4 0\n 5e-5 1e-4 0\n 1e-4 1e-4 1e-4\n"
         " 4 0 3 2 1\n 3 0 1 4\n 3 1 2 4\n 3 2 3 4\n 3 3 0 4\nend\n",
         "not convex"),
        ("erodent 1\n density 7800\n position 4e-4 4e-4 1e-3\n shape box 1e-4 1e-4\nend\n",
         "line 5: expected a number for box size z, found 'end'"),
        ("erodent 1\n density 7800\n mass 2\n position 4e-4 4e-4 1e-3\n shape box 1e-4 1e-4 1e-4\nend\n",
         "exactly one of 'density' or 'mass'"),
        ("erodent 1\n density 7800\n position 4e-4 4e-4 1e-3\n quaternion 1 1 0 0\n shape box 1e-4 1e-4 1e-4\nend\n",
         "quaternion norm"),
        # two 100 um boxes 50 um apart, both at t = 0: the second would start half inside the first
        ("erodent 1\n density 7800\n position 4e-4 4e-4 1e-3\n shape box 1e-4 1e-4 1e-4\nend\n"
         "erodent 2\n density 7800\n position 4.5e-4 4e-4 1e-3\n shape box 1e-4 1e-4 1e-4\nend\n",
         "erodent 2 is activated at step 0 overlapping erodent 1 by"),
    ],
)
def test_bad_erodents_are_named(lammps, tmp_path, definition, expected):
    script = _script(tmp_path, f"fix ero all erodent file {tmp_path / 'erodents.txt'} radius 5e-5\nrun 5\n",
                     {"erodents.txt": definition})
    result = lammps(script, check=False)
    assert not result.ok
    assert expected in result.error_message()


def test_missing_radius_is_reported(lammps, tmp_path):
    script = _script(tmp_path, "fix ero all erodent body 1 density 1 position 0 0 1 shape box 1e-4 1e-4 1e-4 end\nrun 1\n")
    script.write_text(script.read_text().replace("atom_style sphere", "atom_style atomic")
                      .replace("set group all diameter 1e-4\n", "")
                      .replace("set group all mass", "mass 1"))
    result = lammps(script, check=False)
    assert "give 'radius r'" in result.error_message()


def test_an_unknown_contact_surface_is_refused_with_the_choices(lammps, tmp_path):
    script = _script(tmp_path, "fix ero all erodent body 1 density 7800 position 4e-4 4e-4 1e-3 "
                               "shape box 1e-4 1e-4 1e-4 end radius 5e-5 surface rounded\nrun 1\n")
    result = lammps(script, check=False)
    assert "surface = 'rounded' must be exact or planes" in result.error_message()


def test_restart_keeps_erodent_state(lammps, tmp_path):
    """Erodent position, velocity, orientation and spin survive write_restart/read_restart."""
    ero = ("fix ero all erodent body 1 density 7800 position 4e-4 4e-4 6.5e-4 velocity 10 0 -40 "
           "omega 0 3e4 0 shape box 2e-4 2e-4 2e-4 end radius 5e-5 friction 0.1 trajectory 1 traj.txt\n")
    first = _script(tmp_path, ero + "run 300\nwrite_restart ero.restart\n")
    lammps(first, subdir="a")
    second = tmp_path / "in.second"
    second.write_text("read_restart ero.restart\npair_style sph/solid 1.2e-4\nneighbor 3e-5 bin\n"
                      "comm_modify vel yes\nfix integrate all sph/solid/integrate cfl 0.3\n" +
                      ero.replace("traj.txt", "traj2.txt") + "run 0\n")
    run_dir = tmp_path / "a"
    (run_dir / "in.second").write_text(second.read_text())
    from erosim.launch.local import run_lammps
    run_lammps(run_dir / "in.second", run_dir)
    before = np.loadtxt(run_dir / "traj.txt")[-1]
    after = np.loadtxt(run_dir / "traj2.txt", ndmin=2)[0]
    np.testing.assert_allclose(after[3:13], before[3:13], rtol=1e-12, atol=1e-14)
    assert np.linalg.norm(before[9:12]) > 1.0


def test_an_erodent_above_the_targets_reach_is_not_tested_and_still_flies(lammps, tmp_path):
    """Two active erodents: one descending onto the block (its reach, the cube grown by the
    contact radius, 2.6e-4 about its centre at 6e-4, overlaps the top particle row at 3.5e-4),
    one rising at 1.2e-3 (reach from 9.4e-4 up: wholly above the block).  Both are active
    (f_ero[6] = 2) but only the first is tested for contact (f_ero[8] = 1); the rising one keeps
    its free flight: 1.2e-3 + 10 m/s x the simulated time."""
    ero = ("fix ero all erodent body 1 density 7800 position 4e-4 4e-4 6e-4 velocity 0 0 -40 shape box 2e-4 2e-4 "
           "2e-4 end body 2 density 7800 position 4e-4 4e-4 1.2e-3 velocity 0 0 10 shape box 2e-4 2e-4 2e-4 end "
           "radius 5e-5 trajectory 10 traj.txt\n")
    script = _script(tmp_path, ero + "run 100\nprint \"COUNTS $(f_ero[6]) $(f_ero[8])\"\n")
    result = lammps(script, check=False)
    assert result.ok, result.error_message()
    line = next(ln for ln in result.stdout.splitlines() if ln.startswith("COUNTS"))
    assert [float(w) for w in line.split()[1:]] == [2.0, 1.0]
    traj = np.loadtxt(result.workdir / "traj.txt")
    rising = traj[traj[:, 2] == 2][-1]
    assert rising[0] == 100 and rising[5] == pytest.approx(1.2e-3 + 10.0 * rising[1], rel=1e-8)


# ---------------------------------------------------------------- contact between erodents

def _pair_run(lammps, tmp_path, bodies, keywords="", steps=400, subdir="run"):
    """Two erodents in flight above the block (no target contact); the trajectory and the final
    energy tallies: contact, friction and damping work, erodent kinetic energy, contact points."""
    ero = (f"fix ero all erodent {bodies} radius 5e-5 trajectory 1 traj.txt {keywords}\n"
           f"variable pts equal f_ero[9]\n"
           f"fix peak all ave/time 1 1 1 v_pts file pts.txt\n"
           f"run {steps}\n"
           "print \"TALLY $(f_ero[1]) $(f_ero[2]) $(f_ero[3]) $(f_ero[4])\"\n")
    result = lammps(_script(tmp_path, ero), check=False, subdir=subdir)
    assert result.ok, result.error_message()
    traj = np.loadtxt(result.workdir / "traj.txt")
    tally = next(ln for ln in result.stdout.splitlines() if ln.startswith("TALLY")).split()[1:]
    points = np.loadtxt(result.workdir / "pts.txt")[:, 1]
    return {e: traj[traj[:, 2] == e] for e in (1, 2)}, [float(w) for w in tally], points


SMALL, LARGE = 2.0e-4, 3.0e-4
M_SMALL, M_LARGE = 7800.0 * SMALL**3, 7800.0 * LARGE**3


def test_a_head_on_collision_of_two_cubes_is_elastic_and_conserves_momentum(lammps, tmp_path):
    """A 0.2 mm and a 0.3 mm steel cube meet face to face along x at 20 and -20 m/s (no friction,
    no damping, a stiffness of 1e6 N/m per point so that the contact spans ~30 steps): the 1D
    elastic-collision result v1' = ((m1 - 3 m2) / (m1 + m2)) 20 m/s = -41.71 m/s, v2' = -1.71
    m/s within 1 %, momentum to 1e-10, no spin (the forces act along the common axis), the
    kinetic energy back within 1 % and the penalty energy back to zero."""
    bodies = (f"body 1 density 7800 position 2.9e-4 4e-4 1.2e-3 velocity 20 0 0 shape box {SMALL} {SMALL} {SMALL} end "
              f"body 2 density 7800 position 5.6e-4 4e-4 1.2e-3 velocity -20 0 0 shape box {LARGE} {LARGE} {LARGE} end")
    traj, (contact, friction, damping, ke), points = _pair_run(lammps, tmp_path, bodies, "stiffness 1e6 friction 0")
    m1, m2 = M_SMALL, M_LARGE
    v1, v2 = 20.0 * (m1 - 3.0 * m2) / (m1 + m2), 20.0 * (3.0 * m1 - m2) / (m1 + m2)
    end1, end2 = traj[1][-1], traj[2][-1]
    assert points.max() > 0 and points[-1] == 0                     # they touched and parted
    assert end1[6] == pytest.approx(v1, rel=0.01) and end2[6] == pytest.approx(v2, rel=0.01)
    p0, p1 = m1 * 20.0 - m2 * 20.0, m1 * end1[6] + m2 * end2[6]
    assert abs(p1 - p0) < 1e-10 * m2 * 20.0
    assert np.abs(np.r_[end1[9:12], end2[9:12]]).max() * LARGE < 1e-9 * 20.0
    ke0 = 0.5 * (m1 + m2) * 20.0**2
    assert ke == pytest.approx(ke0, rel=0.01) and contact == 0.0 and friction == 0.0 and damping == 0.0


def test_an_oblique_frictional_collision_conserves_momentum_and_energy(lammps, tmp_path):
    """The small cube, turned and spinning, strikes the large one off-centre with friction 0.3
    and damping 0.5: linear and angular momentum (about the origin, spin included) conserved
    to 1e-9 relative, since every force acts on both bodies at the same point; the kinetic
    energy lost (about 60 %) is the friction plus damping work, within 0.5 % of the initial
    energy (the tally uses the end-of-step velocities; 0.02 % here)."""
    h = np.sin(np.radians(15.0))
    bodies = (f"body 1 density 7800 position 2.9e-4 4.6e-4 1.24e-3 velocity 20 -3 2 omega 1e4 -2e4 3e4 "
              f"quaternion {np.cos(np.radians(15.0))} 0 0 {h} shape box {SMALL} {SMALL} {SMALL} end "
              f"body 2 density 7800 position 6.3e-4 4e-4 1.2e-3 velocity -20 0 0 shape box {LARGE} {LARGE} {LARGE} end")
    traj, (contact, friction, damping, ke), points = _pair_run(lammps, tmp_path, bodies,
                                                               "stiffness 1e6 friction 0.3 damping 0.5", steps=800)
    assert points.max() > 0 and points[-1] == 0
    inertia = {1: M_SMALL * SMALL**2 / 6.0, 2: M_LARGE * LARGE**2 / 6.0}
    mass = {1: M_SMALL, 2: M_LARGE}

    def totals(k):
        p = sum(mass[e] * traj[e][k, 6:9] for e in (1, 2))
        ang = sum(mass[e] * np.cross(traj[e][k, 3:6], traj[e][k, 6:9]) + inertia[e] * traj[e][k, 9:12] for e in (1, 2))
        kin = sum(0.5 * mass[e] * traj[e][k, 6:9] @ traj[e][k, 6:9] + 0.5 * inertia[e] * traj[e][k, 9:12] @ traj[e][k, 9:12]
                  for e in (1, 2))
        return p, ang, kin

    (p0, l0, k0), (p1, l1, k1) = totals(0), totals(-1)
    np.testing.assert_allclose(p1, p0, rtol=0, atol=1e-9 * np.abs(p0).max())
    np.testing.assert_allclose(l1, l0, rtol=0, atol=1e-9 * np.abs(l0).max())
    assert k1 < 0.99 * k0 and friction > 0.0 and damping > 0.0       # it was not elastic
    assert k1 + friction + damping + contact == pytest.approx(k0, rel=0.005)
    assert ke == pytest.approx(k1, rel=1e-9)


def _stiff_pair(lammps, tmp_path, substeps):
    """A 0.2 mm steel cube turned 45 deg about z and a 0.3 mm one turned 45 deg about x, 0.6 mm
    apart, meet edge to edge at +-20 m/s with friction 0.3 at the automatic stiffness; per step:
    points in contact, substeps planned, and the erodents' total energy (kinetic + penalty +
    friction and damping work)."""
    c, s = np.cos(np.radians(22.5)), np.sin(np.radians(22.5))
    bodies = (f"body 1 density 7800 position 1e-4 4.3e-4 1.2e-3 velocity 20 0 0 quaternion {c} 0 0 {s} "
              f"shape box {SMALL} {SMALL} {SMALL} end "
              f"body 2 density 7800 position 7e-4 4e-4 1.2e-3 velocity -20 0 0 quaternion {c} {s} 0 0 "
              f"shape box {LARGE} {LARGE} {LARGE} end")
    ero = (f"fix ero all erodent {bodies} radius 5e-5 friction 0.3 erodent_substeps {substeps}\n"
           "variable e equal f_ero[1]+f_ero[2]+f_ero[3]+f_ero[4]\n"
           "fix log all ave/time 1 1 1 f_ero[9] f_ero[10] v_e file e.txt\n"
           "run 1500\n")
    result = lammps(_script(tmp_path, ero), check=False, subdir=f"substeps_{substeps}")
    assert result.ok, result.error_message()
    d = np.loadtxt(result.workdir / "e.txt")
    return d[:, 1], d[:, 2], d[:, 3]


def test_a_stiff_collision_of_two_cubes_is_substepped_and_conserves_energy(lammps, tmp_path):
    """Edge to edge, the pair's contact lasts 16 steps on at most 5 points: its springs press on
    the little mass of the cubes' edges, too stiff for the target's step.  On that step alone
    (erodent_substeps 1) the energy swings by 0.65 % during the contact (more than 0.2 % is
    asserted, so the case does need the substeps); with the automatic substeps (22, planned from
    the moment the bounding spheres overlap, 1 before) it stays within 1e-5 (asserted: 1e-4,
    the Verlet error of a contact advanced 0.1 rad a substep is about 0.1^2 / 8 of its peak
    penalty energy)."""
    for substeps, swing in (("1", None), ("auto", 1e-4)):
        points, planned, energy = _stiff_pair(lammps, tmp_path, substeps)
        contact = points > 0
        assert 10 <= contact.sum() <= 30 and points.max() <= 8 and points[-1] == 0
        deviation = np.abs(energy - energy[0]).max() / energy[0]
        if swing is None:
            assert planned.max() == 1 and deviation > 2e-3
        else:
            assert planned[0] == 1 and planned[contact].min() > 10
            assert deviation < swing


def test_erodents_pass_through_each_other_when_their_contact_is_off(lammps, tmp_path):
    bodies = (f"body 1 density 7800 position 2.9e-4 4e-4 1.2e-3 velocity 20 0 0 shape box {SMALL} {SMALL} {SMALL} end "
              f"body 2 density 7800 position 5.6e-4 4e-4 1.2e-3 velocity -20 0 0 shape box {LARGE} {LARGE} {LARGE} end")
    traj, _, points = _pair_run(lammps, tmp_path, bodies, "stiffness 1e6 erodent_contact no")
    assert points.max() == 0
    assert traj[1][-1][6] == 20.0 and traj[2][-1][6] == -20.0


def test_interpenetrating_erodents_stop_the_run_naming_both(lammps, tmp_path):
    """With a stiffness far too soft for 2 x 200 m/s the cubes sink into each other: the run stops
    naming both erodents and what to change, instead of letting them pass through."""
    bodies = (f"body 1 density 7800 position 2.9e-4 4e-4 1.2e-3 velocity 200 0 0 shape box {SMALL} {SMALL} {SMALL} end "
              f"body 2 density 7800 position 5.6e-4 4e-4 1.2e-3 velocity -200 0 0 shape box {LARGE} {LARGE} {LARGE} end")
    script = _script(tmp_path, f"fix ero all erodent {bodies} radius 5e-5 stiffness 1 friction 0\nrun 400\n")
    result = lammps(script, check=False)
    message = result.error_message()
    assert not result.ok and "erodents 1 and 2 interpenetrate by" in message and "raise stiffness (now 1)" in message


SQUARE_2D = f"""\
include {datafiles.HELD_BLOCK_2D}
fix ero all erodent &
  body 1 density 7800 position -3.3e-4 1.55e-3 0 velocity 20 1 0 omega 0 0 2e4 shape rhomboid 45 6e-4 1.0 end &
  body 2 density 7800 position 3.3e-4 1.5e-3 0 velocity -20 0 0 quaternion 0.9659258 0 0 0.2588190 &
    shape rhomboid 45 6e-4 1.0 end &
  radius 5e-5 friction 0.3 damping 0.3 trajectory 1 traj.txt
variable pts equal f_ero[9]
fix points all ave/time 1 1 1 v_pts file pts.txt
fix integrate all sph/solid/integrate cfl 0.3
run 900
print "TALLY $(f_ero[2]) $(f_ero[3])"
"""


def test_two_squares_colliding_in_2d_conserve_momentum_and_energy(lammps, tmp_path):
    """Two 0.42 mm steel squares (plane strain, per metre of thickness) meet corner to edge,
    one spinning, with friction and damping: the forces stay in the plane, linear momentum and
    the angular momentum about z (spin included) are conserved to 1e-9, and the kinetic energy
    lost is the friction plus damping work within 0.5 %."""
    script = tmp_path / "in.squares"
    script.write_text(SQUARE_2D)
    result = lammps(script, check=False)
    assert result.ok, result.error_message()
    traj = np.loadtxt(result.workdir / "traj.txt")
    points = np.loadtxt(result.workdir / "pts.txt")[:, 1]
    friction, damping = (float(w) for w in next(ln for ln in result.stdout.splitlines()
                                                if ln.startswith("TALLY")).split()[1:])
    assert points.max() > 0 and points[-1] == 0
    mass = 7800.0 * 0.5 * 6e-4**2
    inertia = mass * (0.5 * 6e-4**2) / 6.0
    rows = {e: traj[traj[:, 2] == e] for e in (1, 2)}
    assert np.abs(np.r_[rows[1][:, [5, 8, 9, 10]], rows[2][:, [5, 8, 9, 10]]]).max() == 0.0   # z, vz, wx, wy

    def totals(k):
        p = sum(mass * rows[e][k, 6:8] for e in (1, 2))
        lz = sum(mass * (rows[e][k, 3] * rows[e][k, 7] - rows[e][k, 4] * rows[e][k, 6]) + inertia * rows[e][k, 11]
                 for e in (1, 2))
        kin = sum(0.5 * mass * rows[e][k, 6:8] @ rows[e][k, 6:8] + 0.5 * inertia * rows[e][k, 11] ** 2 for e in (1, 2))
        return p, lz, kin

    (p0, l0, k0), (p1, l1, k1) = totals(0), totals(-1)
    np.testing.assert_allclose(p1, p0, rtol=0, atol=1e-9 * mass * 20.0)
    # to 1e-9 of the orbital terms m y v_x, which the trajectory's ten digits resolve (their sum cancels to ~2 %)
    assert abs(l1 - l0) < 1e-9 * mass * 1.5e-3 * 20.0
    assert k1 < 0.99 * k0 and friction > 0.0 and damping > 0.0
    assert k1 + friction + damping == pytest.approx(k0, rel=0.005)


def _leaving_run(lammps, tmp_path, first, steps, subdir):
    """Erodent 1 as given (never touching the 0.8 x 0.8 x 0.4 mm block in a shrink-wrapped box),
    erodent 2 after_previous well above; the box's x high face, the final counts (contacts,
    active, left) and both trajectories."""
    ero = (f"fix ero all erodent body 1 density 7800 {first} shape box 2e-4 2e-4 2e-4 end body 2 density 7800 "
           "position 4e-4 4e-4 1.6e-3 velocity 0 0 -1 activate after_previous shape box 2e-4 2e-4 2e-4 end "
           "radius 5e-5 trajectory 1 traj.txt\n")
    script = _script(tmp_path, ero + f"run {steps}\nprint \"STATE $(xhi) $(f_ero[5]) $(f_ero[6]) $(f_ero[7])\"\n")
    script.write_text(script.read_text().replace("units si\n", "units si\nboundary s s s\n", 1))
    result = lammps(script, check=False, subdir=subdir)
    assert result.ok, result.error_message()
    xhi, *counts = (float(w) for w in next(
        ln for ln in result.stdout.splitlines() if ln.startswith("STATE")).split()[1:])
    traj = np.loadtxt(result.workdir / "traj.txt")
    return xhi, counts, traj[traj[:, 2] == 1], traj[traj[:, 2] == 2]


# the erodent's radius (sqrt(3) x 1e-4) plus two contact radii: how far beyond the box it must be
MARGIN = np.sqrt(3.0) * 1e-4 + 2 * 5e-5


def test_an_erodent_flown_off_past_the_targets_side_has_left(lammps, tmp_path):
    """A cube skimming sideways at 200 m/s just above the block never touches it; it has left,
    and the after_previous erodent behind it is activated, at the first step its centre is
    beyond the box face by MARGIN, and not before: from there its flight cannot reach the
    target.  Before, it held back every later erodent for ever (the 2D sequence of the
    stability matrix)."""
    xhi, counts, first, second = _leaving_run(lammps, tmp_path, "position 4e-4 4e-4 5.2e-4 velocity 200 0 0", 800,
                                              "skim")
    assert counts == [0, 2, 1]                                    # no contact, both active, one left
    assert np.all(first[:, 20] == 0)
    beyond = first[:, 3] > xhi + MARGIN
    k = int(np.argmax(beyond))                                    # the first row beyond
    assert beyond.any() and not beyond[:k].any()
    # activated in that step (the trajectory row is written after the activation check)
    assert second[:k, 21].max() == 0 and np.all(second[k:, 21] == 1)


@pytest.mark.parametrize("vx, left_at_once", [(300.0, True), (100.0, False)])
def test_an_erodent_whose_flight_misses_the_target_has_left_at_once(lammps, tmp_path, vx, left_at_once):
    """A cube above the block descending at 100 m/s: sideways at 300 m/s its straight flight
    passes beyond the box's x face (grown by MARGIN) before it comes down to the grown top, so it
    has left at step 0 and the next is activated; at 100 m/s it comes down onto the block, so it
    has not, and the next waits."""
    xhi, counts, first, second = _leaving_run(lammps, tmp_path, f"position 4e-4 4e-4 9e-4 velocity {vx} 0 -100", 20,
                                              f"vx{vx:g}")
    top = 3.5e-4 + MARGIN                       # the highest particle centre, grown
    x_down = 4e-4 + vx * (9e-4 - top) / 100.0    # where the flight reaches the grown top
    assert (x_down > xhi + MARGIN) == left_at_once
    assert second[0, 21] == (1 if left_at_once else 0) and second[-1, 21] == second[0, 21]


def test_an_erodent_at_rest_in_contact_is_done_and_releases_the_next(lammps, tmp_path):
    """at_rest 0.5 T: a cube pressed into the block at 20 m/s counts as done once it has stayed in
    contact with less than half its launch kinetic energy for T (the rule a lodged erodent
    needs, asked here at a fraction every plastic impact reaches).  Checked against its own
    trajectory: the stop step closes the first span of rows, each in contact and below the
    fraction, that is T long; the after_previous erodent behind it is activated then; and the
    state survives a restart."""
    ke0 = 0.5 * 7800.0 * (2e-4) ** 3 * 20.0**2
    rest_time = 1.0e-7
    ero = ("fix ero all erodent body 1 density 7800 position 4e-4 4e-4 5.1e-4 velocity 0 0 -20 "
           "shape box 2e-4 2e-4 2e-4 end body 2 density 7800 position 4e-4 4e-4 1.6e-3 velocity 0 0 -1 "
           f"activate after_previous shape box 2e-4 2e-4 2e-4 end radius 5e-5 at_rest 0.5 {rest_time} "
           "trajectory 1 traj.txt\n")
    script = _script(tmp_path, ero + "run 400\n"
                     "print \"STATE $(f_ero[7]) $(f_ero[11]) $(f_ero[6])\"\nwrite_restart rest.restart\n")
    result = lammps(script, check=False)
    assert result.ok, result.error_message()
    done, at_rest, active = (float(w) for w in next(
        ln for ln in result.stdout.splitlines() if ln.startswith("STATE")).split()[1:])
    assert (done, at_rest, active) == (1.0, 1.0, 2.0)
    message = next(ln for ln in result.stdout.splitlines() if "erodent 1 at rest at step" in ln)
    stop_step = int(message.split("at step")[1].split()[0])
    traj = np.loadtxt(result.workdir / "traj.txt")
    first, second = traj[traj[:, 2] == 1], traj[traj[:, 2] == 2]
    assert first[0, 19] == pytest.approx(ke0, rel=1e-9)
    resting = (first[:, 20] > 0) & (first[:, 19] < 0.5 * ke0)
    k = int(np.flatnonzero(first[:, 0] == stop_step)[0])
    start = k
    while start > 0 and resting[start - 1]:
        start -= 1
    assert resting[start:k + 1].all() and start > 0
    span = first[start:, 1] - first[start, 1]
    assert span[k - start] >= rest_time * (1 - 1e-9) and span[k - start - 1] < rest_time
    assert first[:start, 20].max() > 0          # it had struck before it came to rest
    # the rule is applied at the end of the step, so the next of the launch group starts in the step after
    assert second[second[:, 0] <= stop_step, 21].max() == 0 and second[second[:, 0] == stop_step + 1, 21][0] == 1
    # read back, it is still at rest (and done): the latched state is in the restart file
    again = tmp_path / "in.again"
    again.write_text("read_restart rest.restart\npair_style sph/solid 1.2e-4\nneighbor 3e-5 bin\n"
                     "comm_modify vel yes\nfix integrate all sph/solid/integrate cfl 0.3\n"
                     + ero.replace("traj.txt", "traj2.txt") + "run 0\nprint \"AGAIN $(f_ero[11]) $(f_ero[7])\"\n")
    (result.workdir / "in.again").write_text(again.read_text())
    from erosim.launch.local import run_lammps
    run_lammps(result.workdir / "in.again", result.workdir)
    log = (result.workdir / "log.lammps").read_text()
    assert "AGAIN 1 " in log or "AGAIN 1\n" in log
