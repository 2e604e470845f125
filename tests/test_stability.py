"""Stability at the extremes (issue 7, item 3): the quick part of the stability matrix, and each
run guard provoked on purpose.  Every run must either keep its total energy within the
tolerance or stop with a diagnostic naming what went wrong, and never write a NaN or inf."""

import re
import textwrap

import pytest

from erosim.stability.matrix import quick_matrix
from erosim.stability.nonfinite import nonfinite_files
from erosim.stability.run import OK, acceptable, run_case


@pytest.fixture(scope="module")
def quick(tmp_path_factory):
    """The nine runs of `erosim stability --quick` (120 um; about 25 s in all)."""
    root = tmp_path_factory.mktemp("stability")
    return {c.name: run_case(c, root) for c in quick_matrix()}


def test_every_quick_run_is_within_tolerance_or_stopped_and_nan_free(quick):
    for name, r in quick.items():
        assert acceptable(r), f"{name}: {r['outcome']}, NaN/inf in {r['nonfinite_files']}: {r['message']}"


def test_healthy_impacts_run_on_and_conserve_energy(quick):
    """45 m/s at 90 and at 10 deg (grazing): no guard fires on a sound run, and the total energy
    (kinetic + internal + erodent + contact + friction and damping work) stays within 2 %."""
    for name in ("quick_v45_a90", "quick_v45_a10"):
        r = quick[name]
        assert r["outcome"] == OK, r["message"]
        assert r["energy_drift_percent"] < 2.0
        assert r["simulated_time_us"] > 5.0     # it ran the impact, not just the set-up


def test_fixed_step_past_the_stable_limit_stops_with_the_cfl_number(quick):
    r = quick["quick_cfl1.5"]
    assert r["diagnostic"] == "cfl"
    assert "CFL number dt (c + |v|)/h = 1.5 exceeds cfl_limit = 1 at step 0" in r["message"]


def test_blow_up_past_the_limit_is_stopped_before_any_nan(quick):
    """A fixed step three times the stable one with cfl_limit 10: the run goes unstable and
    must be stopped by a guard (the CFL number grows with the signal speed) before NaNs."""
    r = quick["quick_cfl3_limit10"]
    assert r["diagnostic"] is not None, r["message"]
    assert r["nonfinite_files"] == []


def test_too_soft_contact_stops_as_tunnelling_naming_erodent_speed_and_remedy(quick):
    """stiffness_factor 0.001 at 150 m/s: target particles end up deep inside the erodent."""
    r = quick["quick_soft_v150"]
    assert r["diagnostic"] == "tunnelling", r["message"]
    m = re.search(r"erodent 1 \(speed ([0-9.eE+-]+)\)", r["message"])
    assert m, r["message"]
    # caught early: the erodent has lost almost none of its 150 m/s
    assert 140.0 < float(m.group(1)) <= 150.0
    assert "stiffness_factor (now 0.001)" in r["message"]


def test_cfl_at_the_limit_gains_energy_and_the_guard_says_by_how_much(quick):
    """A CFL-controlled step at cfl 1.0 is past what the explicit SPH update tolerates (the
    matrix finds 0.6 safe): the total energy grows, and the energy guard stops the run.  Its
    figures must agree with each other: (E - E0) / E0 is the percentage it prints."""
    r = quick["quick_cfl1"]
    assert r["diagnostic"] == "energy_growth", r["message"]
    m = re.search(r"v_etot = ([0-9.eE+-]+) at step \d+ .* initial value ([0-9.eE+-]+) by ([0-9.eE+-]+) %",
                  r["message"])
    e, e0, pct = (float(g) for g in m.groups())
    assert pct == pytest.approx(100.0 * (e - e0) / e0, rel=5e-3)    # printed to 3 digits
    assert pct > 2.0
    assert "lower cfl" in r["message"]


def test_thin_target_at_500_mps_is_stopped_not_exploded(quick):
    """500 m/s on a target three spacings thick (two of them held): whatever gives way first,
    a guard must stop it."""
    r = quick["quick_thin3_v500"]
    assert r["diagnostic"] is not None, r["message"]
    assert r["nonfinite_files"] == []


def test_tensile_clumping_stops_and_the_artificial_stress_named_as_remedy_cures_it(quick):
    """500 m/s at normal incidence on the 10 x 4 mm target: the release behind the compression
    wave puts the target in tension, and without the artificial stress intact particles pair up
    (the tensile instability of SPH).  The stop names both particles and the remedy; with the
    artificial stress (Gray, Monaghan & Swift: eps 0.3, n 4) the same run finishes within 2 %."""
    r = quick["quick_v500_a90"]
    assert r["diagnostic"] == "clumping", r["message"]
    m = re.search(r"particles (\d+) and (\d+) are ([0-9.]+) x the initial spacing apart \(limit 0.3\)", r["message"])
    assert m, r["message"]
    assert float(m.group(3)) <= 0.3 and m.group(1) != m.group(2)      # printed to 6 digits; the stop is < 0.3
    assert "artificial_stress" in r["message"]
    cured = quick["quick_v500_a90_as0.3"]
    assert cured["outcome"] == OK, cured["message"]
    assert cured["energy_drift_percent"] < 2.0


# ---------------------------------------------------------------- the energy guard alone

GUARD = """
units si
atom_style atomic
region box block 0 1 0 1 0 1
create_box 1 box
create_atoms 1 single 0.5 0.5 0.5
mass 1 1.0
variable e equal {energy}
fix nve all nve
fix guard all sph/solid/energy_guard 5 v_e tolerance 0.02 {extra}
run 100
"""


@pytest.mark.parametrize("energy, extra, stop_step, kind", [
    ("1.0+step*0.9e-3", "", 25, "energy growth"),        # 1.8 % at step 20, 2.25 % > 2 % at 25
    ("1.0-step*0.9e-3", "", None, None),                  # a loss is not a fault by default
    ("1.0-step*0.9e-3", "loss yes", 25, "energy loss"),
    ("1.0+step*0.9e-3", "scale 10.0", None, None),        # 9 % of 1 over a scale of 10 = 0.9 %
    # a resumed run starting 0.45 % above the whole run's E0 = 1: 2.25 % at step 20, not at 25
    ("1.0045+step*0.9e-3", "reference 1.0", 20, "energy growth"),
])
def test_energy_guard_stops_at_the_first_check_past_the_tolerance(lammps, tmp_path, energy, extra, stop_step, kind):
    script = tmp_path / "in.guard"
    script.write_text(textwrap.dedent(GUARD.format(energy=energy, extra=extra)))
    result = lammps(script, check=False)
    if stop_step is None:
        assert result.ok, result.error_message()
        return
    msg = result.error_message()
    assert not result.ok
    assert kind in msg and f"at step {stop_step} " in msg
    assert "2.25 %" in msg and "tolerance 2 %" in msg


# ---------------------------------------------------------------- the NaN scan itself

def test_nonfinite_scan_finds_nan_and_inf_but_not_words(tmp_path):
    (tmp_path / "a.dump").write_text("ITEM: ATOMS id x\n1 0.5\n2 nan\n")
    (tmp_path / "b.txt").write_text("# time etot info\n0 1.0\n")
    (tmp_path / "c.json").write_text('{"x": [1.0, Infinity]}')
    (tmp_path / "d.txt").write_text("1 -inf\n")
    assert nonfinite_files(tmp_path) == ["a.dump", "c.json", "d.txt"]
