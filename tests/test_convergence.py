"""erosim convergence: the rule that picks the reference (numeric ladder: the smallest value;
categorical: the first listed), changes and agreement on hand-made summaries, the Markdown
report; and one small ladder of kernels through LAMMPS."""

import json
import math
from pathlib import Path
from types import SimpleNamespace

import pytest

import datafiles
from erosim.analysis.convergence import is_ladder, overall, reference_index, relative_change, study
from erosim.analysis.convergence_report import LABELS, markdown
from erosim.cli import main as cli
from erosim.cli.convergence import OUTPUTS, _ladder, build_report
from erosim.spec.scene import SceneError, parse_scene

MINIMAL = '[scene]\nname = "t"\n[erodent]\nspeed_mps = 30\n'


# ------------------------------------------------------------------ the reference rule

@pytest.mark.parametrize("settings, ladder, reference", [
    ([60, 40, 20], True, 2),                      # spacing: the smallest is the finest
    ([0.6, 0.3, 0.15], True, 2),                  # time-step factor: likewise
    ([0.15, 0.6, 0.3], True, 0),                  # wherever it is listed
    (["wendland", "cubic"], False, 0),            # categorical: the first listed
    (["cubic", "wendland"], False, 0),
    ([True, False], False, 0),                    # booleans are not a ladder (True == 1 in Python)
    ([60, "cubic"], False, 0),
])
def test_the_reference_is_the_finest_of_a_ladder_and_the_first_of_a_category(settings, ladder, reference):
    assert is_ladder(settings) is ladder
    assert reference_index(settings) == reference


@pytest.mark.parametrize("vary, key, ladder, reference", [
    ("target.spacing_um=60,40,20", "target.spacing_um", True, 20),
    ("run.cfl=0.6,0.3,0.15", "run.cfl", True, 0.15),            # the time-step factor ladder
    ("physics.kernel=wendland,cubic", "physics.kernel", False, "wendland"),
    ("physics.damage=false,true", "physics.damage", False, False),
])
def test_command_line_ladders_parse_to_their_kind(vary, key, ladder, reference):
    parsed_key, values = _ladder(vary)
    assert parsed_key == key and is_ladder(values) is ladder
    assert values[reference_index(values)] == reference


def test_relative_change_of_zero_references():
    assert relative_change(3.0, 2.0) == pytest.approx(0.5)
    assert relative_change(0.0, 0.0) == 0.0           # stays zero: no change
    assert relative_change(1.0, 0.0) is None          # from zero: undefined (the difference says how far)
    assert relative_change(float("nan"), 2.0) is None


# ------------------------------------------------------------------ a categorical setting on hand-made values

def _kernel_study(tolerance=0.05):
    settings = ["wendland", "cubic", "other"]
    values = {"depth_um": [100.0, 104.0, 90.0],           # +4 %, -10 %
              "lip_um": [20.0, 21.5, 20.2],               # +7.5 %, +1 %
              "removed_mass_mg": [0.0, 0.0, 0.2],         # zero reference
              "rebound_angle_deg": [float("nan")] * 3}    # no run gave it
    costs = [30.0, 25.0, 10.0]
    return settings, study(settings, values, costs, tolerance), costs


def test_categorical_changes_are_against_the_first_value_and_have_no_richardson():
    settings, s, _ = _kernel_study()
    depth = s["depth_um"]
    assert depth["richardson"] is None and depth["best_estimate"] == 100.0
    assert depth["change_vs_reference"] == pytest.approx([0.0, 0.04, -0.10])
    assert depth["difference_vs_reference"] == pytest.approx([0.0, 4.0, -10.0])
    assert depth["within_tolerance"] == ["wendland", "cubic"]
    assert depth["cheapest_within_tolerance"] == "cubic"          # 25 s against 30 s
    assert s["lip_um"]["within_tolerance"] == ["wendland", "other"]
    assert s["lip_um"]["cheapest_within_tolerance"] == "other"
    mass = s["removed_mass_mg"]
    assert mass["change_vs_reference"] == [0.0, 0.0, None] and mass["difference_vs_reference"][2] == pytest.approx(0.2)
    assert mass["within_tolerance"] == ["wendland", "cubic"]
    assert s["rebound_angle_deg"]["values"] == [None, None, None]
    assert s["rebound_angle_deg"]["change_vs_reference"] == [None, None, None]


def test_every_output_at_once_leaves_out_outputs_no_run_gave():
    settings, s, costs = _kernel_study()
    both = overall(settings, s, costs, 0.05)
    assert "rebound_angle_deg" not in both["outputs_considered"]
    # cubic misses the lip (+7.5 %), other the depth (-10 %): only the reference agrees everywhere
    assert both["within_tolerance"] == ["wendland"] and both["cheapest_within_tolerance"] == "wendland"
    wide = overall(settings, _kernel_study(0.2)[1], costs, 0.2)
    assert wide["cheapest_within_tolerance"] == "cubic"           # other still moves the removed mass from 0


def test_a_numeric_ladder_still_extrapolates_against_the_finest():
    h = [0.6, 0.3, 0.15]
    f = [3.0 + 0.5 * x ** 2 for x in h]                           # second order in the time step
    s = study(h, {"x": f}, [1.0, 2.0, 4.0], tolerance=0.02)["x"]
    assert s["richardson"]["order"] == pytest.approx(2.0, rel=1e-6)
    assert s["best_estimate"] == pytest.approx(3.0, rel=1e-9)
    assert s["change_vs_reference"][2] == 0.0                     # the finest, 0.15, is the reference
    assert s["change_vs_reference"][0] == pytest.approx(f[0] / f[2] - 1.0)
    assert s["cheapest_within_tolerance"] == 0.3                  # 0.6 is 6 % off the limit, 0.3 1.5 %


# ------------------------------------------------------------------ the report

def _summary(depth, lip, cpu, removed=0.0):
    return {"depth_um": depth, "lip_um": lip, "crater_area_um2": 10 * depth, "rebound_speed_mps": 5.0,
            "rebound_angle_deg": 90.0, "removed_mass_mg": removed, "failed_particles": 0, "particles": 1234,
            "wall_seconds": cpu + 1.0, "cpu_seconds": cpu, "energy_drift_percent": 0.05}


def test_the_markdown_report_has_a_table_per_output_with_changes_and_costs(tmp_path):
    args = SimpleNamespace(scene="s.toml", vary="physics.kernel=wendland,cubic", set=["target.spacing_um=80"],
                           tolerance="5%", output="docs/convergence_kernel.json")
    scene = parse_scene(MINIMAL, "s.toml")
    summaries = [_summary(100.0, 20.0, 30.0), _summary(103.0, 23.0, 20.0)]
    report = build_report(args, scene, "physics.kernel", ["wendland", "cubic"], summaries,
                          {"target.spacing_um": 80}, 0.05, tmp_path)
    assert report["kind"] == "categorical" and report["reference_index"] == 0
    assert report["overall"]["within_tolerance"] == ["wendland"]          # the lip moves by 15 %
    text = markdown(report, "convergence_kernel.png")
    assert "--vary physics.kernel=wendland,cubic --set target.spacing_um=80" in text
    assert "first value listed (wendland)" in text and "no Richardson estimate" in text
    for output in OUTPUTS:
        assert f"### {LABELS[output]}" in text
    assert "| cubic | 103 | +3.0 % | 3.0 % | yes | 20.0 | 1234 |" in text
    assert "| cubic | 23 | +15.0 % | 15.0 % | no |" in text
    assert "![error against cost](convergence_kernel.png)" in text
    json.dumps(report, allow_nan=False)                                    # strict JSON: no NaN, no inf


def test_unknown_kernels_are_refused_naming_the_allowed_ones():
    with pytest.raises(SceneError, match="physics.kernel: Input should be 'wendland' or 'cubic'"):
        parse_scene(MINIMAL + "[physics]\nkernel = 'gauss'\n", "s.toml")


def test_convergence_refuses_a_repeated_value_and_a_set_of_the_varied_key(tmp_path, capsys):
    scene = datafiles.SQUARE_60UM
    assert cli(["convergence", str(scene), "--vary", "physics.kernel=cubic,cubic", "--out", str(tmp_path)]) == 2
    assert "cubic listed more than once" in capsys.readouterr().err
    assert cli(["convergence", str(scene), "--vary", "physics.kernel=wendland,cubic", "--set",
                "physics.kernel=cubic", "--out", str(tmp_path)]) == 2
    assert "--set physics.kernel: that is the setting --vary varies" in capsys.readouterr().err
    assert cli(["convergence", str(scene), "--vary", "physics.kernel=wendland,gauss", "--out", str(tmp_path)]) == 2
    assert "'wendland' or 'cubic'" in capsys.readouterr().err
    assert not any(tmp_path.iterdir())                                     # nothing created


# ------------------------------------------------------------------ through LAMMPS

def test_a_kernel_ladder_runs_both_kernels_and_reports_every_change(tmp_path):
    """tests/scenes/square_60um.toml (about 8 CPU s a run) with either kernel."""
    out = tmp_path / "report.json"
    assert cli(["convergence", str(datafiles.SQUARE_60UM), "--vary", "physics.kernel=wendland,cubic",
                "--workers", "2", "--out", str(tmp_path / "runs"), "-o", str(out)]) == 0
    report = json.loads(out.read_text())
    edir = Path(report["ensemble"])
    for member, kernel, other in (("member-0000", "wendland", "cubic"), ("member-0001", "cubic", "wendland")):
        assert (edir / member / "summary.json").is_file()
        assert "variable KERNEL index " + kernel in (edir / member / "in.lammps").read_text()
        # the pair style LAMMPS really ran (the log echoes the line with its variables expanded)
        log = (edir / member / "log.lammps").read_text()
        assert f" kernel {kernel} " in log and f" kernel {other} " not in log
    assert report["settings"] == ["wendland", "cubic"] and report["kind"] == "categorical"
    for name in OUTPUTS:
        r = report["outputs"][name]
        assert r["richardson"] is None
        assert r["difference_vs_reference"][1] is not None and math.isfinite(r["difference_vs_reference"][1])
        if r["values"][0]:
            assert r["change_vs_reference"][1] is not None
    assert report["outputs"]["depth_um"]["values"][1] > 0
    # the cost is the CPU of each one-rank run: recorded, positive, not above its wall time
    assert report["cost_seconds"] == report["cpu_seconds"]
    assert all(0.0 < c <= w + 0.5 for c, w in zip(report["cpu_seconds"], report["wall_seconds"]))
    # memory: LAMMPS's own per-rank estimate of each one-rank run, as its log gives it
    from erosim.analysis.lammps_output import memory_mb

    for member, mb in zip(("member-0000", "member-0001"), report["memory_mb"]):
        assert mb == memory_mb(edir / member / "log.lammps") and mb > 0
    text = out.with_suffix(".md").read_text()
    assert "| memory MB |" in text
    assert all(f"### {LABELS[o]}" in text for o in OUTPUTS) and "| cubic |" in text
    assert out.with_suffix(".png").stat().st_size > 1000
    # an interrupted ladder: the cubic member lost its results; --resume reruns only that member
    # (the Wendland run's log stays as it was) and gives the same report
    import shutil

    first_log = (edir / "member-0000" / "log.lammps").stat().st_mtime_ns
    shutil.rmtree(edir / "member-0001")
    (edir / "results.json").unlink()
    again = tmp_path / "again.json"
    assert cli(["convergence", "--resume", str(edir), "--workers", "1", "-o", str(again)]) == 0
    resumed = json.loads(again.read_text())
    assert (edir / "member-0000" / "log.lammps").stat().st_mtime_ns == first_log
    assert resumed["settings"] == report["settings"] and resumed["setting"] == "physics.kernel"
    for name in OUTPUTS:   # serial runs are deterministic
        assert resumed["outputs"][name]["values"] == report["outputs"][name]["values"]
    assert "--resume" in resumed["command"]


def test_resume_refuses_what_is_not_a_ladder(tmp_path, capsys):
    assert cli(["convergence", "--resume", str(tmp_path)]) == 2
    assert "not a ladder directory (no plan.json)" in capsys.readouterr().err
    (tmp_path / "plan.json").write_text(json.dumps({"base": {}, "vary": [["a.b", [1, 2]], ["c.d", [3, 4]]],
                                                    "members": []}))
    assert cli(["convergence", "--resume", str(tmp_path)]) == 2
    assert "varies one setting" in capsys.readouterr().err
    assert cli(["convergence", str(datafiles.SQUARE_60UM)]) == 2
    assert "give a scene file and --vary, or --resume DIR" in capsys.readouterr().err
