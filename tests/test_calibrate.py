"""erosim calibrate: synthetic recovery, identifiability, errors, the fitted material in use.

The forward model here is the rigid-plastic rung (a second or less a row) at 50 columns per
crater scale (depth within 1 % of 400 columns, bench/models_results.json); what is checked does
not depend on the resolution, because the synthetic measurements come from the same model."""

import json
import math
import tomllib

import numpy as np
import pytest

from erosim.calibration.fit import analyse_at, fit_stage
from erosim.calibration.forward import RigidPlasticForward
from erosim.calibration.objective import DEFAULT_SIGMA_PERCENT
from erosim.calibration.parameters import PARAMETERS, parse_bounds, parse_fit, with_values
from erosim.calibration.stages import _bootstrap, choose_fidelity, hardness_of, synthetic_cases
from erosim.calibration.toml_out import dumps
from erosim.cli import main as cli
from erosim.cli.validate import read_cases
from erosim.spec.materials import MATERIALS, target_material
from erosim.spec.rhomboid import RHOMBOID_CASES, RhomboidImpact
from erosim.spec.scene import parse_scene

CELLS = 50
STRENGTH = ["A", "B", "n", "D", "P"]


@pytest.fixture(scope="module")
def rows():
    cases = read_cases(RHOMBOID_CASES)
    return [c for c in cases if int(c["point"]) in (1, 3, 5)]      # normal incidence, 29-88 m/s


@pytest.fixture(scope="module")
def base():
    return target_material("al6061_t6")


def _synthetic(rows, base, values, seed):
    with RigidPlasticForward(rows, workers=1, cells_per_scale=CELLS) as fwd:
        rng = None if seed is None else np.random.default_rng(seed)
        return synthetic_cases(fwd, with_values(base, values), rows, ["depth_um"], DEFAULT_SIGMA_PERCENT, rng)


@pytest.mark.parametrize("seed, tolerance", [(None, 1.0), (7, 5.0)])
def test_synthetic_depths_recover_the_yield_stress(rows, base, seed, tolerance):
    """Depths made by the model with A = 250 MPa (B, n, D, P at their literature values), noise-free
    and with 3 % noise (the stated depth uncertainty): the fit from the literature A = 335 MPa finds
    A within 1 % and 5 %, and its reported standard error covers the error."""
    true_a = 250e6
    data = _synthetic(rows, base, {"A": true_a}, seed)
    with RigidPlasticForward(data, workers=1, cells_per_scale=CELLS) as fwd:
        st = fit_stage(fwd, base, data, ["A"], parse_bounds(None, ["A"]), {"A": base.johnson_cook.A},
                       ["depth_um"], DEFAULT_SIGMA_PERCENT, max_evaluations=40, derived=hardness_of(data[0]))
    err = st["values"]["A"] / true_a - 1.0
    assert abs(err) < tolerance / 100
    assert st["identifiability"]["constrained"] == ["A"]
    rse = st["relative_standard_error"]["A"]
    assert 0.0 < rse < 0.1 and abs(err) < 3.0 * rse + 0.002
    assert st["derived"]["dynamic_hardness_pa"]["constrained"]
    if seed is None:
        assert st["chi2"] < 0.05          # the model reproduces its own data (3 points)


def test_bootstrap_refits_agree_on_noise_free_data(rows, base):
    """Every row of noise-free synthetic data agrees with the true A, so every resampling of the
    rows refits to it, within the forward model's fine-scale noise (the depth of one row at 50
    columns wobbles by ~0.5 %, i.e. ~1 % in A); each draw is a full refit from the literature value."""
    true_a = 250e6
    data = _synthetic(rows, base, {"A": true_a}, None)
    with RigidPlasticForward(data, workers=1, cells_per_scale=CELLS) as fwd:
        b = _bootstrap(fwd, base, data, ["A"], parse_bounds(None, ["A"]), {"A": base.johnson_cook.A}, ["depth_um"],
                       DEFAULT_SIGMA_PERCENT, 30, None, 2, np.random.default_rng(3))
    assert b["draws"] == 2
    assert b["parameters"]["A"]["mean"] == pytest.approx(true_a, rel=0.02)
    assert b["parameters"]["A"]["relative_std"] < 0.02


def test_rigid_plastic_rung_constrains_only_the_dynamic_hardness(rows, base):
    """All of A, B, n, D, P reach the rigid-plastic crater only through H = 3 sigma(0.1, rate):
    the Fisher information has one constrained direction, it is the gradient of ln H, no single
    parameter is constrained, and H is."""
    values = {n: float(v) for n, v in zip(STRENGTH, (335e6, 85e6, 0.11, 6500.0, 4.0))}
    data = _synthetic(rows, base, values, None)
    with RigidPlasticForward(data, workers=1, cells_per_scale=CELLS) as fwd:
        derived = hardness_of(data[0])
        out = analyse_at(fwd, base, data, STRENGTH, parse_bounds(None, STRENGTH), values, ["depth_um"],
                         DEFAULT_SIGMA_PERCENT, derived=derived)
    assert out["constrained_directions"] == 1
    assert out["unconstrained"] == STRENGTH and out["constrained"] == []
    assert out["condition_number"] > 1e4
    assert out["derived"]["dynamic_hardness_pa"]["constrained"]
    # the constrained direction against the analytic gradient of ln H (in ln-parameter coordinates)
    h0 = derived(with_values(base, values))["dynamic_hardness_pa"]
    grad = np.array([(math.log(derived(with_values(base, {**values, n: values[n] * 1.001}))["dynamic_hardness_pa"])
                      - math.log(h0)) / math.log(1.001) for n in STRENGTH])
    v = np.array([out["eigen_directions"][0]["combination"][n] for n in STRENGTH])
    assert abs(v @ grad) / np.linalg.norm(grad) > 0.99


def test_bad_parameters_bounds_and_rungs_are_named(tmp_path, capsys):
    with pytest.raises(ValueError, match="unknown parameter 'Q'.*allowed: A, B, n, D, P, D1"):
        parse_fit("A,Q")
    with pytest.raises(ValueError, match="named twice"):
        parse_fit("A,A")
    with pytest.raises(ValueError, match="need finite LOW < HIGH"):
        parse_bounds("A=500e6:100e6", ["A"])
    with pytest.raises(ValueError, match=r"n \(-\) must lie in \(0, 1\]"):
        parse_bounds("n=0.1:2", ["n"])
    with pytest.raises(ValueError, match="'B' is not fitted"):
        parse_bounds("B=1e6:2e6", ["A"])
    with pytest.raises(ValueError, match="NAME=LOW:HIGH"):
        parse_bounds("A=100e6", ["A"])
    with pytest.raises(ValueError, match="no damage model.*needs --fidelity sph"):
        choose_fidelity("rigid-plastic", ["depth_um"], ["D1"])
    with pytest.raises(ValueError, match="no adequate lip_um"):
        choose_fidelity("rigid-plastic", ["depth_um", "lip_um"], [])
    assert choose_fidelity("auto", ["depth_um"], []) == "rigid-plastic"
    assert choose_fidelity("auto", ["depth_um", "lip_um"], []) == "sph"
    out = tmp_path / "fit.toml"
    assert cli(["calibrate", str(RHOMBOID_CASES), "--fit", "A,X", "-o", str(out)]) == 2
    assert "unknown parameter 'X'" in capsys.readouterr().err
    assert cli(["calibrate", str(RHOMBOID_CASES), "--fit", "D1", "--fidelity", "rigid-plastic", "-o", str(out)]) == 2
    assert "no damage model" in capsys.readouterr().err
    assert cli(["calibrate", str(RHOMBOID_CASES), "--fit", "A", "--rows", "1-5", "--predict", "9", "-o", str(out)]) == 2
    assert "--predict '9': 9 not among the points of the CSV (1-8)" in capsys.readouterr().err
    assert cli(["calibrate", str(RHOMBOID_CASES), "--fit", "D1", "--rows", "1-5", "--fidelity", "sph",
                "-o", str(out)]) == 2
    assert "chip-separation rows and the selected rows have none" in capsys.readouterr().err
    assert not out.exists()


def test_fit_toml_is_a_material_that_validate_uses(tmp_path, base):
    """Fit A on rows 1 and 5, then erosim validate --materials fit.toml: it uses the fitted
    material, and its rigid-plastic depth at normal incidence scales as H^-1/2 (the wedge's
    d = sqrt(m v^2 / (2 H t (tan b + mu)))) against the literature set."""
    csv = tmp_path / "cases.csv"
    csv.write_text("point,angularity_deg,v_mps,theta_deg,alpha_deg,depth_um,lip_um,mechanism\n"
                   "1,45,29,0,90,114,47,pile-up\n5,45,88,0,90,448,163,pile-up\n")
    fit = tmp_path / "fit.toml"
    assert cli(["calibrate", str(csv), "--fit", "A", "--fidelity", "rigid-plastic", "--cells-per-scale", str(CELLS),
                "--max-evaluations", "25", "--workers", "1", "-o", str(fit)]) == 0
    doc = tomllib.loads(fit.read_text())
    cal = doc["calibration"]
    assert cal["material"] == "al6061_t6_fit" and cal["stage1"]["rows"] == [1, 5]
    material = target_material("al6061_t6_fit", fit)
    assert material.johnson_cook.A == pytest.approx(cal["stage1"]["values"]["A"], rel=1e-12)
    assert material.johnson_cook.B == base.johnson_cook.B and material.gruneisen == base.gruneisen
    assert doc["al6061_t6_fit"]["brinell_hardness"] == 90.0          # copied from the base entry
    report = json.loads(fit.with_suffix(".json").read_text())
    assert report["cost"]["evaluations"] == len(report["stages"][0]["history"])
    # the SPH rung and scene files read the same entry
    spec = RhomboidImpact(speed_mps=29.0, target_material="al6061_t6_fit", materials_file=str(fit))
    assert spec.template_values()["JC_A"] == material.johnson_cook.A
    scene = parse_scene(f'[scene]\nname = "fitted"\n[target]\nmaterial = "al6061_t6_fit"\n'
                        f'materials_file = "{fit}"\n[erodent]\nspeed_mps = 40\n')
    assert scene.impact().template_values()["JC_A"] == material.johnson_cook.A
    for name, args in (("lit", []), ("fit", ["--materials", str(fit)])):
        assert cli(["validate", "rhomboid", str(csv), "--fidelity", "rigid-plastic", "--out", str(tmp_path / "runs"),
                    "-o", str(tmp_path / f"{name}.json"), *args]) == 0
    lit, fitted = (json.loads((tmp_path / f"{n}.json").read_text()) for n in ("lit", "fit"))
    assert fitted["settings"]["target_materials"] == ["al6061_t6_fit"]
    assert lit["settings"]["target_materials"] == ["al6061_t6"]
    for r_lit, r_fit in zip(lit["rows"], fitted["rows"]):
        expected = math.sqrt(r_lit["hardness_gpa"] / r_fit["hardness_gpa"])
        assert r_fit["depth_um"] / r_lit["depth_um"] == pytest.approx(expected, rel=0.01)


def test_toml_writer_round_trips():
    data = {"m": {"x": 1.0, "y": -2.5e-7, "k": 3, "s": 'a "q"\n', "t": True, "arr": [[1.0, 0.5], [0.5, 1.0]],
                  "inline": {"a": 1.0, "b": "x"}, "sub": {"big": 1e300, "inf": math.inf}}}
    back = tomllib.loads(dumps(data))
    assert back == data
    assert set(tomllib.loads(MATERIALS.read_text())) >= {"al6061_t6"}     # data file untouched
    assert set(PARAMETERS) == {"A", "B", "n", "D", "P", "D1", "D2", "D3", "D4", "D5"}


class _ScalingForward:
    """A stand-in for the SPH rung with a known answer (the two-stage logic, not the physics, is
    under test): depth = k v / sqrt(sigma(0.1)) on pile-up rows, times the failure strain at zero
    triaxiality D1 + D2 on chip rows; lip = depth B / (A + B)."""

    fidelity = "sph"

    def __init__(self, cases):
        self.cases, self.evaluations, self.seen = cases, 0, []

    def predict(self, material, cases=None):
        self.evaluations += 1
        jc, f = material.johnson_cook, material.johnson_cook_failure
        self.seen.append((jc.A, f.D1))
        sigma = jc.A + jc.B * 0.1 ** jc.n
        out = []
        for c in cases or self.cases:
            depth = 1e6 * c["v_mps"] / math.sqrt(sigma)
            if c["measured_mechanism"] == "chip separation":
                depth *= f.D1 + f.D2
            out.append({"depth_um": depth, "lip_um": depth * jc.B / (jc.A + jc.B), "cpu_s": 0.0})
        return out

    def cost(self):
        return {"evaluations": self.evaluations, "runs": 0, "cpu_s": 0.0, "wall_s": 0.0}

    def settings(self):
        return {}

    def close(self):
        pass


def test_two_stages_fit_strength_on_pile_up_rows_then_damage_with_strength_fixed(monkeypatch, base):
    from erosim.calibration import stages

    made = {}

    def fake(fidelity, cases, opts, label):
        made[label] = _ScalingForward(cases)
        return made[label]

    monkeypatch.setattr(stages, "make_forward", fake)
    cases = read_cases(RHOMBOID_CASES)
    truth = {"A": 250e6, "D1": -0.5}
    res = stages.calibrate(cases, base, ["A", "D1"], parse_bounds(None, ["A", "D1"]), fidelity="sph",
                           quantities=["depth_um"], sigma_percent=DEFAULT_SIGMA_PERCENT, synthetic=truth, noise=False)
    s1, s2 = res["stages"]
    assert s1["rows"] == [1, 2, 3, 4, 5, 6, 7] and s1["fitted"] == ["A"]
    assert s2["rows"] == [8] and s2["fitted"] == ["D1"]
    assert s1["values"]["A"] == pytest.approx(truth["A"], rel=0.01)
    assert s2["values"]["D1"] == pytest.approx(truth["D1"], abs=0.01)
    # stage 2 never moved the strength: every set it tried had stage 1's A
    assert len(made["stage2"].seen) > 5
    assert all(a == pytest.approx(s1["values"]["A"], rel=1e-12) for a, _ in made["stage2"].seen)
    assert res["material"].johnson_cook.A == pytest.approx(s1["values"]["A"], rel=1e-12)
    assert res["material"].johnson_cook_failure.D1 == pytest.approx(s2["values"]["D1"], rel=1e-12)
    assert res["material"].johnson_cook.B == base.johnson_cook.B
