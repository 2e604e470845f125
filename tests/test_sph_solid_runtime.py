"""pair sph/solid at run time: conservation, MPI, restarts, the fault guard and bad arguments."""

import math
import textwrap

import numpy as np
import pytest

import datafiles
from erosim.analysis.lammps_output import read_ave_time, read_thermo


def _dump(path):
    return np.loadtxt(path, skiprows=9)


def _taylor_result(run):
    out = {}
    for line in (run / "taylor_result.txt").read_text().splitlines():
        key, value = line.split()
        out[key] = float(value)
    return out


# ---------------------------------------------------------------- plugin loading

@pytest.mark.parametrize("nprocs", [1, 2])
def test_styles_load_without_plugin_command(lammps, tmp_path, nprocs):
    """Plain `lmp -in` (and mpirun -np 2) finds the styles through the lammps.plugins entry point."""
    script = tmp_path / "in.list"
    script.write_text("plugin list\n")
    run = lammps(script, nprocs=nprocs)
    log = (run / "log.lammps").read_text()
    for style in ("pair style plugin sph/solid", "fix style plugin sph/solid/integrate",
                  "compute style plugin sph/solid/energy"):
        assert style in log


# ---------------------------------------------------------------- Taylor bar

@pytest.mark.mpi
def test_taylor_bar_final_length_and_energy(lammps):
    """OFHC copper, L0 = 25.4 mm, D0 = 7.6 mm, 190 m/s on a rigid frictionless wall.

    Measured final length 16.2 mm: the cylinder-impact test of Johnson & Cook (1983, Proc. 7th
    Int. Symp. Ballistics, The Hague, 541-547) from which the OFHC copper constants in
    data/materials.toml come, re-evaluated by Johnson & Holmquist (1988, J. Appl. Phys. 64,
    3901) and used as the standard SPH check since Libersky et al. (1993, J. Comput. Phys. 109,
    67).  (Cited from the literature; the primary papers could not be re-read from this
    machine.)  `make taylor-convergence` gives 17.13, 17.10, 17.02, 16.97 mm at 0.6, 0.4, 0.3,
    0.25 mm spacing (+5.7, +5.6, +5.1, +4.8 %): the 5 % band is reached at 0.25 mm, which this
    test runs on two ranks (74,664 particles; 653 s in the suite of 2026-12-18, its longest
    test).  Artificial viscosity is off: no strong shock needs it and its dissipation is not
    physics (the benchmark measures it).
    """
    run = lammps(datafiles.TAYLOR_BAR, {"DX": 0.25e-3, "ALPHA": 0.0, "BETA": 0.0}, nprocs=2)
    res = _taylor_result(run)
    assert res["final_length_m"] == pytest.approx(16.2e-3, rel=0.05)
    assert 1.5 * 7.6e-3 < res["final_diameter_m"] < 2.5 * 7.6e-3
    e = read_ave_time(run / "energy.txt")
    ke0 = e["c_en[1]"][0]
    assert ke0 == pytest.approx(0.5 * res["initial_volume_m3"] * 8960.0 * 190.0**2, rel=1e-6)
    drift = np.max(np.abs(e["v_etot"] - e["v_etot"][0]))
    assert drift <= 0.01 * ke0
    # the impact is over: almost all kinetic energy went into plastic work
    assert e["c_en[1]"][-1] < 0.01 * ke0
    assert e["c_en[4]"][-1] > 0.9 * ke0


@pytest.mark.mpi
def test_mpi_decomposition_invariance(lammps):
    """The same Taylor-bar run on 1 and 2 ranks: final positions agree to 1e-8 relative."""
    one = lammps(datafiles.TAYLOR_BAR, {"DX": 0.8e-3, "TEND": 30e-6}, subdir="np1")
    two = lammps(datafiles.TAYLOR_BAR, {"DX": 0.8e-3, "TEND": 30e-6}, nprocs=2, subdir="np2")
    a, b = _dump(one / "final.dump"), _dump(two / "final.dump")
    np.testing.assert_array_equal(a[:, 0], b[:, 0])
    size = np.ptp(a[:, 1:4])
    assert np.max(np.abs(a[:, 1:4] - b[:, 1:4])) <= 1e-8 * size
    # and the run did something: the bar has shortened by more than a millimetre
    assert np.ptp(a[:, 3]) < 25.4e-3 - 1e-3


# ---------------------------------------------------------------- restarts and conservation

@pytest.mark.parametrize("av", [0.0, 1.0])
def test_restart_keeps_state(lammps, av):
    """write_restart / read_restart keeps every per-particle state exactly; the continued run
    stays with the uninterrupted one (bitwise equality is not expected: forces are re-derived in
    the set-up of the new run, the viscous part at full-step instead of mid-step velocities)."""
    full = lammps(datafiles.RESTART_BLOCK, {"PHASE": "full", "AV": av}, subdir="full")
    lammps(datafiles.RESTART_BLOCK, {"PHASE": "first", "AV": av}, subdir="pieces")
    pieces = lammps(datafiles.RESTART_BLOCK, {"PHASE": "second", "AV": av}, subdir="pieces")
    before, after = _dump(pieces / "before.dump"), _dump(pieces / "after.dump")
    np.testing.assert_array_equal(before, after)
    assert np.max(before[:, 12]) > 0.05        # plastic strain: there was state to lose
    a, b = _dump(full / "final.dump"), _dump(pieces / "final.dump")
    scale = np.max(np.abs(a), axis=0) + 1e-300
    tol = 1e-3 if av == 0.0 else 1e-2
    assert np.max(np.abs(a - b) / scale) < tol


def test_momentum_and_energy_conserved_in_free_block(lammps):
    """Free block hit by a fast layer (every model on, artificial stress too): linear momentum
    to 1e-10 of the initial momentum (pair forces are equal and opposite); total energy
    (kinetic + internal) to 3 % of the initial kinetic energy.  The energy error is that of the
    impulsive start, a 300 m/s velocity jump between neighbouring layers (0.9 % without, 1.9 %
    with the artificial stress, whose weight (W/W(dx))^4 varies steeply); smooth loading, as in
    the Taylor bar through its penalty wall, keeps the total to 0.1 %."""
    run = lammps(datafiles.RESTART_BLOCK, {"PHASE": "full", "NSTEP": 150})
    table = read_thermo(run / "log.lammps")[-1]
    etot = table["TotEng"]
    assert np.max(np.abs(etot - etot[0])) < 0.03 * table["KinEng"][0]
    # momentum: the moving layers started at -300 m/s, so p0 = -2 KE0 / 300
    dump = _dump(run / "final.dump")
    mass = 2800.0 * 1e-4**3
    p0 = -2.0 * table["KinEng"][0] / 300.0
    pz = mass * dump[:, 6].sum()
    assert pz == pytest.approx(p0, rel=1e-10)
    assert abs(mass * dump[:, 4].sum()) < 1e-10 * abs(p0)


BLOCK_2D = """
units si
dimension 2
boundary s s p
atom_style atomic
atom_modify map array
comm_modify vel yes
lattice sq 1.0e-4
region box block 0 8 0 10 -0.5 0.5
create_box 1 box
create_atoms 1 box
mass 1 $(2800*1e-8)
pair_style sph/solid 1.2e-4 {pair_extra}
pair_coeff 1 1 density 2800 shear 26e9 eos mie_gruneisen 5240 1.4 1.97 &
  strength johnson_cook 335e6 85e6 0.11 1.0 296 925 rate cowper_symonds 6500 4 &
  thermal 885 0.9 damage johnson_cook -0.77 1.45 -0.47 0.0 1.6 1.0
neighbor 3.0e-5 bin
region top block INF INF 7.5 INF INF INF
group top region top
velocity top set 0 -300.0 0 units box
fix integrate all sph/solid/integrate cfl 0.3
thermo 20
thermo_style custom step time dt ke pe etotal
run 300
write_dump all custom final.dump id x y z vx vy vz fx fy fz modify sort id format float %.17g
"""


@pytest.mark.parametrize("pair_extra, held_after_start", [("", 0.002), ("artificial_stress 0.3 4 1.0e-4", 0.03)],
                         ids=["plain", "artificial-stress"])
def test_plane_strain_block_conserves_momentum_and_energy(lammps, tmp_path, pair_extra, held_after_start):
    """The 2D passes leave out the z terms, so they must still conserve what the 3D ones do: a
    plane-strain block (every model on) hit by a layer at 300 m/s keeps its linear momentum to
    1e-10 (pair forces equal and opposite), its z velocities and forces exactly zero, and its
    total energy, after the impulsive start's loss (1.2 % of the kinetic energy by step 20, as
    in 3D), to 0.2 % (plain; measured 0.03 %) and 3 % (with the artificial stress, whose steep
    weight lets it drift; measured 1.8 %).  A force pass that dropped or mis-signed an in-plane
    term breaks the balance between the stress power of the gradient pass and the work of the
    forces, which the energy shows (scaling one in-plane stress term by 0.9 gains 4.3 %)."""
    script = tmp_path / "in.block2d"
    script.write_text(textwrap.dedent(BLOCK_2D.format(pair_extra=pair_extra)))
    run = lammps(script)
    table = read_thermo(run / "log.lammps")[-1]
    ke0, etot = table["KinEng"][0], table["TotEng"]
    assert abs(etot[1] - etot[0]) < 0.02 * ke0                 # the impulsive start (step 20)
    assert np.max(np.abs(etot[1:] - etot[1])) < held_after_start * ke0
    dump = _dump(run / "final.dump")
    mass = 2800.0 * 1e-8
    p0 = -2.0 * ke0 / 300.0
    assert mass * dump[:, 5].sum() == pytest.approx(p0, rel=1e-10)
    assert abs(mass * dump[:, 4].sum()) < 1e-10 * abs(p0)
    assert np.all(dump[:, 3] == 0.0) and np.all(dump[:, 6] == 0.0) and np.all(dump[:, 9] == 0.0)


# ---------------------------------------------------------------- graded targets (per-type h)

def _graded_mass(dump, dimension=2):
    # columns id type ...: 100 um particles of type 1, 200 um ones of type 2, 2800 kg/m^3
    return np.where(dump[:, 1] == 1, 2800.0 * 1e-4**dimension, 2800.0 * 2e-4**dimension)


@pytest.mark.parametrize("dimension", [2, 3], ids=["2d", "3d"])
@pytest.mark.parametrize("artificial_stress, held_after_start", [(0.0, 0.003), (0.3, 0.03)],
                         ids=["plain", "artificial-stress"])
def test_graded_block_conserves_momentum_and_energy(lammps, artificial_stress, held_after_start, dimension):
    """Two spacings in one body (pair_coeff ... smoothing): a pair of types interacts with the
    mean h_ij of its two, so its terms stay equal and opposite and the stress power stays the
    work of the forces.  The graded block keeps its linear momentum to 1e-10 and, after the
    impulsive start (1.6 % of the kinetic energy by step 20 in 2D, 1.4 % in 3D, as in a uniform
    block), its total energy to 0.3 % (plain; measured 0.10 % in 2D and in 3D) and 3 %
    (artificial stress; measured 2.2 % in 2D, as the uniform 2D block's 1.8 %, and 1.3 % in
    3D).  A pair that took either particle's own h would push unequally."""
    script = datafiles.GRADED_BLOCK if dimension == 2 else datafiles.GRADED_BLOCK_3D
    run = lammps(script, {"AS": artificial_stress})
    table = read_thermo(run / "log.lammps")[-1]
    ke0, etot = table["KinEng"][0], table["TotEng"]
    assert abs(etot[1] - etot[0]) < 0.02 * ke0
    assert np.max(np.abs(etot[1:] - etot[1])) < held_after_start * ke0
    dump = _dump(run / "final.dump")
    assert set(dump[:, 1]) == {1.0, 2.0}
    mass = _graded_mass(dump, dimension)
    p0 = -2.0 * ke0 / 300.0
    assert (mass * dump[:, 6]).sum() == pytest.approx(p0, rel=1e-10)
    assert abs((mass * dump[:, 5]).sum()) < 1e-10 * abs(p0)
    assert abs((mass * dump[:, 7]).sum()) < 1e-10 * abs(p0)


def test_graded_block_restart_keeps_each_types_smoothing_length(lammps):
    """The per-type h goes into the restart file: the block continued from it (no pair_coeff
    given again) matches the uninterrupted run as a uniform block does (1e-2 of each column's
    range with viscosity), where a coarse part read back with the fine h would not."""
    full = lammps(datafiles.GRADED_BLOCK, {"PHASE": "full", "NSTEP": 100}, subdir="full")
    lammps(datafiles.GRADED_BLOCK, {"PHASE": "first", "NSTEP": 100}, subdir="pieces")
    pieces = lammps(datafiles.GRADED_BLOCK, {"PHASE": "second", "NSTEP": 100}, subdir="pieces")
    before, after = _dump(pieces / "before.dump"), _dump(pieces / "after.dump")
    np.testing.assert_array_equal(before[:, :8], after[:, :8])
    a, b = _dump(full / "final.dump"), _dump(pieces / "final.dump")
    scale = np.max(np.abs(a), axis=0) + 1e-300
    assert np.max(np.abs(a - b) / scale) < 1e-2


@pytest.mark.parametrize("dimension", [2, 3], ids=["2d", "3d"])
def test_a_pulse_crosses_from_fine_to_coarse_particles_with_little_reflection(lammps, dimension):
    """A 2 mm elastic pulse runs from 100 um particles into 200 um ones: the coarse part
    receives within 2 % of the energy it receives when the column is uniform (measured 1.2 %
    less in 2D and in 3D, the reflection and the coarser lattice's dispersion together), and
    the kinetic energy left behind in the fine part, which a reflected wave would carry, is
    under 0.5 % of the pulse's (measured 0.11 % in 2D, 0.13 % in 3D; 0.03 and 0.04 % uniform).
    Total energy holds to 0.5 % in both.  A 3D gradient pass that gave a cross pair the h of
    its first particle passes 11.8 % less and leaves 1.9 % behind."""
    script = datafiles.GRADED_WAVE if dimension == 2 else datafiles.GRADED_WAVE_3D
    uniform = read_thermo(lammps(script, {"CF": 1}, subdir="uniform") / "log.lammps")[-1]
    graded = read_thermo(lammps(script, {"CF": 2}, subdir="graded") / "log.lammps")[-1]
    # the top 1 mm: 10 layers of 8 (2D) or 8 x 8 (3D) particles
    pulse = 0.5 * 2800.0 * 1e-4**dimension * 10.0**2 * 8**(dimension - 1) * 10
    for t in (uniform, graded):
        assert t["TotEng"][0] == pytest.approx(pulse, rel=1e-9)
        assert abs(t["TotEng"][-1] - pulse) < 0.005 * pulse

    def sent(t):
        return t["c_ke_coarse"][-1] + t["c_e_coarse"][-1]

    assert sent(uniform) > 0.8 * pulse                     # the pulse has crossed
    assert sent(graded) == pytest.approx(sent(uniform), rel=0.02)
    assert graded["c_ke_fine"][-1] < 0.005 * pulse


def test_a_type_smoothing_length_out_of_range_is_refused(lammps, tmp_path):
    script = tmp_path / "in.badh"
    script.write_text(textwrap.dedent("""
        units si
        dimension 2
        boundary s s p
        atom_style atomic
        region box block 0 1e-3 0 1e-3 -1e-4 1e-4 units box
        create_box 1 box
        pair_style sph/solid 1.2e-4
        pair_coeff 1 1 density 2800 shear 26e9 eos linear 7.0e10 smoothing 1.0e-2
        """))
    result = lammps(script, check=False)
    assert not result.ok
    msg = result.error_message()
    assert "smoothing" in msg and "type 1" in msg and "h/16" in msg and "16 h" in msg


# ---------------------------------------------------------------- fault guard

BLOCK = """
units si
atom_style atomic
atom_modify map array
comm_modify vel yes
lattice sc 1.0e-4
region box block 0 6 0 6 0 6
create_box 1 box
create_atoms 1 box
mass 1 $(2800*1e-12)
pair_style sph/solid 1.2e-4 {pair_extra}
pair_coeff 1 1 {coeff}
neighbor 3.0e-5 bin
region top block INF INF INF INF 4.5 INF
group top region top
velocity top set 0 0 -400 units box
"""
AL = "density 2800 shear 26e9 eos mie_gruneisen 5240 1.4 1.97 strength johnson_cook 335e6 85e6 0.11 1 296 925"


def _block(tmp_path, tail, coeff=AL, pair_extra=""):
    script = tmp_path / "in.block"
    script.write_text(textwrap.dedent(BLOCK.format(coeff=coeff, pair_extra=pair_extra)) + textwrap.dedent(tail))
    return script


def test_unstable_step_stops_with_diagnostic_and_no_nan_in_dump(lammps, tmp_path):
    """A fixed time step twenty times the stable one: the run stops naming the particle, the step
    and what to change, and the dump written so far holds no NaN."""
    script = _block(tmp_path, """
        timestep 1.0e-7
        fix 1 all sph/solid/integrate cfl_limit 10
        dump d all custom 1 out.dump id x y z vx vy vz d_sph_p d_sph_rho
        run 2000
        """)
    result = lammps(script, check=False)
    assert not result.ok
    msg = result.error_message()
    assert "particle" in msg and "step" in msg
    assert any(hint in msg for hint in ("time step", "cfl", "timestep"))
    text = (result.workdir / "out.dump").read_text().lower()
    assert "nan" not in text and "inf" not in text


def test_cfl_limit_stops_a_too_large_fixed_step(lammps, tmp_path):
    script = _block(tmp_path, """
        timestep 2.0e-8
        fix 1 all sph/solid/integrate
        run 10
        """)
    result = lammps(script, check=False)
    assert not result.ok
    assert "CFL number" in result.error_message() and "cfl_limit" in result.error_message()


def test_cfl_control_sets_the_step(lammps, tmp_path):
    script = _block(tmp_path, """
        fix 1 all sph/solid/integrate cfl 0.25
        thermo 10
        thermo_style custom step dt f_1[2]
        run 20
        """)
    run = lammps(script)
    table = read_thermo(run / "log.lammps")[-1]
    c = math.sqrt((2800 * 5240.0**2 + 4.0 / 3.0 * 26e9) / 2800)
    assert table["Dt"][0] == pytest.approx(0.25 * 1.2e-4 / (c + 400.0), rel=0.02)
    np.testing.assert_allclose(table["f_1[2]"], 0.25, rtol=1e-6)


# ---------------------------------------------------------------- bad arguments

@pytest.mark.parametrize(
    "pair_extra, coeff, expected",
    [
        ("kernel gauss", AL, "kernel 'gauss' unknown; allowed: wendland, cubic"),
        ("viscosity -1 2", AL, "allowed 0 <= alpha <= 10"),
        ("bogus 1", AL, "unknown keyword 'bogus'"),
        ("", AL.replace("shear 26e9", "shear -26e9"), "shear = -2.6e+10 must be > 0"),
        ("", AL.replace("0.11 1 296", "-0.2 1 296"), "n = -0.2 must be in [0, 1]"),
        ("", AL.replace("1.4 1.97", "2.6 1.97"), "singular"),
        ("", AL.replace("eos mie_gruneisen 5240 1.4 1.97 ", ""), "missing keyword 'eos'"),
        ("", AL + " rate cowper_symonds 0 4", "cowper_symonds: D = 0 must be > 0"),
        ("", AL + " thermal 0 0.9", "thermal: cp = 0 must be > 0"),
        ("", AL + " colour red", "unknown keyword 'colour'"),
        ("", AL + " damage johnson_cook 0.1 0.2", "keyword 'damage' needs 7 value(s)"),
        ("", AL.replace("density 2800", "density abc"), "Expected floating point parameter"),
    ],
)
def test_bad_arguments_name_the_keyword(lammps, tmp_path, pair_extra, coeff, expected):
    script = _block(tmp_path, "run 1\n", coeff=coeff, pair_extra=pair_extra)
    result = lammps(script, check=False)
    assert not result.ok
    assert expected in result.error_message()


def test_missing_comm_velocity_is_reported(lammps, tmp_path):
    script = _block(tmp_path, "fix 1 all sph/solid/integrate cfl 0.3\nrun 1\n")
    script.write_text(script.read_text().replace("comm_modify vel yes\n", ""))
    result = lammps(script, check=False)
    assert "comm_modify vel yes" in result.error_message()


# ---------------------------------------------------------------- artificial stress weight

def test_integer_exponent_of_the_artificial_stress_weight_matches_pow(lammps, tmp_path):
    """The weight (W/W(dx))^n of an integer n is taken by multiplication, any other n by pow():
    n = 4 and n = 4 + 1e-9 (the pow path, a weight smaller by a factor (W/W(dx))^1e-9, within
    1e-8 of 1 over the kernel support) must give the same run to 1e-7 of the largest velocity,
    while n = 3 moves it by far more, so that the comparison can tell the weights apart."""
    tail = """
        fix 1 all sph/solid/integrate cfl 0.25
        run 150
        write_dump all custom final.dump id x y z vx vy vz d_sph_eas modify format float %.17g sort id
        """
    runs = {}
    for n in ("4", "4.000000001", "3"):
        script = _block(tmp_path, tail, pair_extra=f"artificial_stress 0.3 {n} 1.0e-4")
        runs[n] = _dump(lammps(script, subdir=f"n{n}") / "final.dump")
    assert np.max(np.abs(runs["4"][:, 7])) > 0.0          # the artificial stress did work
    scale = np.max(np.abs(runs["4"][:, 4:7]))
    assert np.max(np.abs(runs["4"][:, 4:7] - runs["4.000000001"][:, 4:7])) < 1e-7 * scale
    assert np.max(np.abs(runs["4"][:, 4:7] - runs["3"][:, 4:7])) > 1e-4 * scale
