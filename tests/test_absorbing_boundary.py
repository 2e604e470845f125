"""fix sph/solid/absorbing: non-reflecting target boundaries.

A Lysmer dashpot of impedance rho c_p matches the half-space exactly for a plane P wave at normal
incidence, so a pulse reaching an absorbing face leaves the target (reflection coefficient
(Z - Z)/(Z + Z) = 0), while a held face reflects all of it; the energy the dashpots take is
tallied, so the balance target + boundary closes.  The isolated-impact case (a small target
standing in for a plate) is in test_isolated_3d.py.
"""

import numpy as np
import pytest

import datafiles
from erosim.analysis.lammps_output import read_ave_time


def _energies(run):
    e = read_ave_time(run / "energy.txt")
    return e["v_etarget"], e["v_EBOUND"], e["v_etot"]


def test_a_plane_pulse_leaves_through_an_absorbing_face_and_a_held_face_reflects_it(lammps):
    """Column of 4 x 240 particles, Gaussian velocity pulse (0.1 m/s, 10 spacings): after both
    halves have reached the bottom, the absorbing face has taken at least 97 % of the pulse
    energy and the target keeps at most 3 % (the residue is the discrete lattice's mismatch);
    the held face keeps at least 97 % in the target.  The balance target + absorbed holds within
    0.5 % throughout."""
    absorbing = lammps(datafiles.ABSORBING_BAR, {"BOUNDARY": "absorbing"}, subdir="absorbing")
    target, bound, total = _energies(absorbing)
    e0 = target[0]
    assert e0 > 0.0
    assert target[-1] <= 0.03 * e0
    assert bound[-1] >= 0.97 * e0
    assert np.max(np.abs(total - e0)) <= 0.005 * e0

    held = lammps(datafiles.ABSORBING_BAR, {"BOUNDARY": "held"}, subdir="held")
    target_h, _, _ = _energies(held)
    assert target_h[-1] >= 0.97 * target_h[0]


def test_the_viscous_spring_boundary_tallies_its_spring_energy(lammps):
    """With springs (Deeks-Randolph, alpha 1.0 / 0.5, R from the column's top centre) the
    balance still closes within 0.5 % and the pulse is still mostly absorbed (>= 90 %)."""
    run = lammps(datafiles.ABSORBING_BAR, {"BOUNDARY": "absorbing", "SPRING": "on"})
    target, bound, total = _energies(run)
    e0 = target[0]
    assert np.max(np.abs(total - e0)) <= 0.005 * e0
    assert bound[-1] >= 0.90 * e0


def test_restart_keeps_reference_positions_faces_and_the_absorbed_energy(lammps):
    """Viscous-spring boundary, run in two pieces through write_restart/read_restart: the final
    positions, velocities and the boundary's energy agree with the uninterrupted run (1e-3 of
    their scales; the pair's viscous forces are re-derived at the restart, as for any run)."""
    full = lammps(datafiles.ABSORBING_BAR, {"SPRING": "on", "PHASE": "full"}, subdir="full")
    lammps(datafiles.ABSORBING_BAR, {"SPRING": "on", "PHASE": "first"}, subdir="pieces")
    pieces = lammps(datafiles.ABSORBING_BAR, {"SPRING": "on", "PHASE": "second"}, subdir="pieces")
    a, b = np.loadtxt(full / "final.dump", skiprows=9), np.loadtxt(pieces / "final.dump", skiprows=9)
    np.testing.assert_array_equal(a[:, 0], b[:, 0])
    assert np.max(np.abs(a[:, 1:3] - b[:, 1:3])) <= 1e-3 * 1.0e-3            # of a spacing
    assert np.max(np.abs(a[:, 3:5] - b[:, 3:5])) <= 1e-3 * 0.1               # of the pulse speed
    _, bound_full, _ = _energies(full)
    _, bound_pieces, _ = _energies(pieces)
    assert bound_pieces[0] > 0.3 * bound_full[-1]          # the second piece starts with energy taken
    assert bound_pieces[-1] == pytest.approx(bound_full[-1], rel=1e-3)


@pytest.mark.parametrize("args, expected", [
    ("0 6000 3000 area 1e-3 layer 5e-4", "density rho = 0 must be > 0"),
    ("2800 3000 3000 area 1e-3 layer 5e-4", "S-wave speed c_s = 3000 must be in (0, c_p = 3000)"),
    ("2800 6000 3000 layer 5e-4", "keyword 'area A' is required"),
    ("2800 6000 3000 area 1e-3", "keyword 'layer L' is required"),
    ("2800 6000 3000 area 1e-3 layer 5e-4 faces yz", "face letter 'z' in 'yz' is not one of xXyY (2D)"),
    ("2800 6000 3000 area 1e-3 layer 5e-4 faces x", "face 'x' lies across a periodic boundary"),
    ("2800 6000 3000 area 1e-3 layer 5e-4 spring 26e9 1.0", "keyword 'spring' needs G alpha_n alpha_t x y z"),
    ("2800 6000 3000 area 1e-3 layer 5e-4 damping_limit 3", "damping_limit = 3 must be in (0, 2)"),
    ("2800 6000 3000 area 1e-3 layer 5e-4 colour red", "unknown keyword 'colour'"),
])
def test_bad_arguments_are_named(lammps, tmp_path, args, expected):
    script = tmp_path / "in.bad"
    script.write_text(datafiles.ABSORBING_BAR.read_text().split("if \"${SPRING}")[0]
                      + f"fix hold all sph/solid/absorbing {args}\nrun 1\n")
    result = lammps(script, check=False)
    assert not result.ok and expected in result.error_message()


def test_a_2d_rhomboid_scene_runs_on_absorbing_faces_with_its_energy_balanced(tmp_path):
    """tests/scenes/square_60um.toml with target.boundary = "absorbing": the rendered input uses
    the fix on every face but the top, the waves take a measurable share of the impact energy
    (> 0.1 %), and the balance including it stays within 1 % (the held base does no work, so
    without the tally the absorbed share would read as an energy loss)."""
    import json

    from erosim.cli import main as cli

    scene = tmp_path / "absorbing.toml"
    scene.write_text(datafiles.SQUARE_60UM.read_text().replace("spacing_um = 60", "spacing_um = 60\nboundary = \"absorbing\""))
    out = tmp_path / "out"
    assert cli(["run", str(scene), "--out", str(out), "--np", "1", "--no-progress"]) == 0
    (run_dir,) = [p for p in out.iterdir() if p.is_dir()]
    assert "fix hold all sph/solid/absorbing" in (run_dir / "log.lammps").read_text()
    e = read_ave_time(run_dir / "energy.txt")
    assert e["v_EBOUND"][-1] > 1e-3 * e["v_etot"][0]
    summary = json.loads((run_dir / "summary.json").read_text())
    assert summary["energy_drift_percent"] < 1.0 and summary["depth_um"] > 0.0
