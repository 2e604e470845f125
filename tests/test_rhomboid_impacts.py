"""Single rhomboid impacts on Al6061-T6 in 2D plane strain (data/rhomboid_impacts_al6061.csv),
through the whole pipeline: spec -> rendered input -> LAMMPS -> crater measurement."""

import numpy as np
import pytest

from erosim.spec.rhomboid import impact_for_case
from erosim.workflow import single_impact


def _impact(tmp_path, point, spacing, **overrides):
    # a fixed 6 x 2 mm target keeps these checks of the erodent's response cheap; the automatic
    # size is larger (it is chosen for crater metrics that do not depend on the target)
    overrides = {"target_width_m": 6.0e-3, "target_depth_m": 2.0e-3, **overrides}
    spec = impact_for_case(point, spacing_m=spacing, **overrides)
    run_dir = tmp_path / f"row{point}"
    run_dir.mkdir()
    single_impact.prepare(spec, run_dir)
    single_impact.run(run_dir, nprocs=1, progress=False)
    return run_dir, single_impact.analyze(run_dir)


@pytest.fixture(scope="module")
def row1(tmp_path_factory):
    # dumped every 20 steps, for the rate field
    return _impact(tmp_path_factory.mktemp("normal"), 1, 60e-6, dump_every=20)


def test_square_at_normal_incidence_leaves_a_symmetric_crater(row1):
    """Row 1 (square, corner first, 29 m/s, 90 deg): the crater profile is mirror-symmetric about
    the impact point to within one particle spacing, and the erodent rebounds straight up."""
    from erosim.analysis.surface import surface_profile

    dx = 60e-6
    run_dir, summary = row1
    assert summary["depth_um"] > 1e6 * dx
    initial = np.loadtxt(run_dir / "target_initial.dump", skiprows=9)
    final = np.loadtxt(run_dir / "target_final.dump", skiprows=9)
    surface = initial[:, 3].max() + 0.5 * dx
    centres, profile = surface_profile(final[:, 2], final[:, 3], dx, -3e-3, 3e-3)
    assert np.nanmax(np.abs(profile - profile[::-1])) <= dx
    below = np.where(profile < surface - 0.25 * dx)[0]
    assert abs(centres[below[0]] + centres[below[-1]]) <= dx
    # and so are its two rims, whose higher one is the lip
    assert abs(summary["lip_front_um"] - summary["lip_rear_um"]) <= 1e6 * dx
    assert summary["lip_um"] == max(summary["lip_front_um"], summary["lip_rear_um"]) > 0.0
    traj = np.loadtxt(run_dir / "erodent.txt")
    v, w = traj[-1][6:9], traj[-1][11]
    assert v[1] > 0.0 and abs(v[0]) < 1e-3 * 29.0
    assert abs(w) * 4.75e-3 < 1e-3 * 29.0
    assert summary["tumbling"] == "none"


def test_the_dumped_plastic_strain_rate_integrates_to_the_plastic_strain(row1):
    """The plugin's per-particle rate is the plastic strain increment of the step over the step:
    integrated in time over the dump frames (every 20 steps), summed over the particles, it must
    give the plastic strain they accrued (to 2 %: the trapezoid rule over 20-step intervals).  And
    the rate at which half of that strain is accrued must lie below the speed over the crater depth,
    the rate at the tip, but within a decade and a half of it: the plastic zone is a few crater
    depths across (rows 1 and 2 at 60 and 40 um: 0.14 and 0.16 of it)."""
    from erosim.workflow.rate_field import analyze_rate_field

    run_dir, summary = row1
    field = analyze_rate_field(run_dir)
    assert field["sampling_ratio"] == pytest.approx(1.0, abs=0.02)
    tip_rate = 29.0 / (1e-6 * summary["depth_um"])
    assert 0.03 < field["rate_percentiles_per_s"]["p50"] / tip_rate < 1.0
    # Cowper-Symonds (D 6500 1/s, P 4) at these rates: the factor of the median rate, within what
    # the spread of rates (p10 to p99) allows
    cs = field["mean_factors"]["cowper_symonds"]
    lo, hi = (1.0 + (field["rate_percentiles_per_s"][p] / 6500.0) ** 0.25 for p in ("p10", "p99"))
    assert lo < cs < hi


@pytest.fixture(scope="module")
def oblique(tmp_path_factory):
    """Rows 6 and 8 at 40 um, run once for the tests below."""
    base = tmp_path_factory.mktemp("oblique")
    return {6: _impact(base, 6, 40e-6)[1], 8: _impact(base, 8, 40e-6, max_time_s=30e-6)[1]}


def test_row6_piles_up_and_leaves_spinning_forward(oblique):
    s = oblique[6]
    assert s["mechanism"] == "pile-up" and s["removed_particles"] == 0
    assert s["lip_um"] > 20.0 and s["depth_um"] > 40.0
    # rolling forward, it piles the material up ahead of it (measured: a 203 um lip)
    assert s["lip_um"] == s["lip_front_um"] > s["lip_rear_um"]
    assert s["rebound_tumbling"] == "forward" and s["final_spin_rad_per_s"] < 0.0


def test_row8_rotates_backward_while_it_machines_a_chip(oblique):
    """Row 8 (diagonal along the flight path at 51 deg): the square turns backward while loaded
    (its leading vertex swings up through the target) and a chip of failed material separates."""
    s = oblique[8]
    assert s["tumbling"] == "backward" and s["rotation_during_impact_deg"] > 2.0
    assert s["rebound_tumbling"] == "forward"         # after the trailing-vertex strike
    assert s["peak_spin_rad_per_s"] > 0.0
    assert s["mechanism"] == "chip separation" and s["failed_particles"] > 10


def test_rows_6_and_8_tumble_in_opposite_senses(oblique):
    """The measured modes: row 6 (diagonal 14 deg from the normal) rolls forward and piles up, row 8
    (39 deg) rotates backward and machines a chip.  The sense is that of the angular impulse of
    the primary contact (erosim.analysis.tumbling): row 6 turns back a little while its tip enters
    and the crater's front wall then spins it forward within the same contact; row 8 spins backward
    through its cut and only a later, separate strike of its trailing vertex reverses it (with
    the exact contact surface a brief second touch of the cut comes between them, 6.1-11.8 us,
    slowing the backward spin from 13 200 to 10 500 rad/s; the trailing vertex at 12.2-15.0 us
    turns it to -4 800)."""
    s6, s8 = oblique[6], oblique[8]
    assert s6["tumbling"] == "forward" and s6["primary_spin_change_rad_per_s"] < 0.0
    assert s6["contact_episodes"] == 1
    assert s8["tumbling"] == "backward" and s8["primary_spin_change_rad_per_s"] > 0.0
    assert s8["contact_episodes"] >= 2
    # and the target shows the two modes: a lip and nothing removed, a machined chip.  The lip
    # over the depth tells them apart: 0.48 for row 6 here (0.94 measured), about 0.1 for a chip
    assert s6["mechanism"] == "pile-up" and s6["lip_um"] > 0.3 * s6["depth_um"]
    assert s8["mechanism"] == "chip separation" and s8["removed_particles"] > 0


def test_a_thin_3d_slice_stays_in_plane_and_conserves_energy(tmp_path):
    """Row 1 as a periodic 3D slice of two layers at a coarse 120 um (seconds): the erodent moves
    and turns only in the x-y plane (periodicity along z is plane strain), the total energy
    stays within 1 %, and the square leaves straight up as at normal incidence it must."""
    run_dir, s = _impact(tmp_path, 1, 120e-6, dimension=3, slice_layers=2)
    traj = np.loadtxt(run_dir / "erodent.txt")
    v0 = 29.0
    assert np.max(np.abs(traj[:, 8])) < 1e-9 * v0                         # vz
    assert np.max(np.abs(traj[:, 9:11])) * 4.75e-3 < 1e-9 * v0           # wx, wy
    assert s["energy_drift_percent"] < 1.0
    assert s["depth_um"] > 0.0 and s["rebound_angle_deg"] == pytest.approx(90.0, abs=0.01)
    assert "dimension 3" in (run_dir / "in.lammps").read_text()


def test_a_whole_prism_in_full_3d_cuts_a_trench_as_long_as_itself(tmp_path):
    """A small square prism (1.2 mm diagonal, 0.8 mm thick) at 150 m/s, normal incidence, in full
    3D at 100 um (out_of_plane free: free end faces, 0.5 mm of target beyond each).  The impact
    is symmetric about z = 0, so the erodent keeps vz = 0 and turns about no axis; the total
    energy stays within 2 %; and the crater is a trench as long as the prism, to two spacings,
    nowhere shallower than in its mid-section (the depth is the largest over the sections, the
    middle one among them)."""
    from erosim.spec.rhomboid import RhomboidImpact

    dx, thickness, v0 = 100e-6, 0.8e-3, 150.0
    spec = RhomboidImpact(long_diagonal_m=1.2e-3, thickness_m=thickness, speed_mps=v0, spacing_m=dx,
                          target_width_m=4e-3, target_depth_m=2e-3, dimension=3, out_of_plane="free",
                          end_margin_m=0.5e-3)
    run_dir = tmp_path / "prism"
    run_dir.mkdir()
    single_impact.prepare(spec, run_dir)
    text = (run_dir / "in.lammps").read_text()
    assert "boundary s s s" in text and "variable T index 0.0008" in text
    single_impact.run(run_dir, nprocs=1, progress=False)
    s = single_impact.analyze(run_dir)
    traj = np.loadtxt(run_dir / "erodent.txt")
    assert np.max(np.abs(traj[:, 8])) < 1e-6 * v0                          # vz
    assert np.max(np.abs(traj[:, 9:11])) * 1.2e-3 < 1e-6 * v0             # wx, wy
    assert traj[-1, 7] > 0.0                                               # it rebounds
    assert s["energy_drift_percent"] < 2.0
    # a crater (half a spacing: the flat far field reads within 2 um), deepest not in the middle
    assert s["depth_um"] > 0.5e6 * dx and s["depth_um"] >= s["depth_mid_section_um"] > 0.0
    assert s["lip_um"] >= s["lip_mid_section_um"]
    assert s["lip_um"] == max(s["lip_front_um"], s["lip_rear_um"])
    assert abs(s["crater_length_um"] - 1e6 * thickness) <= 2e6 * dx
    assert s["crater_volume_mm3"] > 0.0
