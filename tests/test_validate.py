"""erosim validate rhomboid: any CSV rows in the measured format, report with errors and MAPE."""

import json
from pathlib import Path

import pytest

from erosim.cli import main as cli
from erosim.cli.validate import read_cases

CSV = ("# a comment line\n"
       "point,angularity_deg,v_mps,theta_deg,alpha_deg,depth_um,lip_um,mechanism,extra\n"
       "1,45,29,0,90,114,47,pile-up,ignored\n")


def test_report_has_the_documented_fields_and_errors(tmp_path):
    cases = tmp_path / "cases.csv"
    cases.write_text(CSV)
    out = tmp_path / "report.json"
    assert cli(["validate", "rhomboid", str(cases), "--spacing-um", "80", "-o", str(out),
                "--out", str(tmp_path / "runs"), "--workers", "1"]) == 0
    rep = json.loads(out.read_text())
    row = rep["rows"][0]
    for key in ("point", "depth_um", "lip_um", "crater_area_um2", "crater_volume_mm3", "rebound_speed_mps",
                "rebound_angle_deg", "tumbling", "mechanism", "cpu_s"):
        assert key in row
    assert row["point"] == 1 and row["mechanism"] in ("pile-up", "chip separation", "tunnelling")
    assert row["error_percent_depth_um"] == pytest.approx(100 * (row["depth_um"] / 114 - 1))
    assert rep["mape_percent"]["depth_um"] == pytest.approx(abs(row["error_percent_depth_um"]))
    # the lip is the higher of the two rims; a normal impact's rims give the report its asymmetry
    assert row["lip_um"] == max(row["lip_front_um"], row["lip_rear_um"])
    mean_rim = 0.5 * (row["lip_front_um"] + row["lip_rear_um"])
    assert row["rim_asymmetry_percent"] == pytest.approx(100 * abs(row["lip_front_um"] - row["lip_rear_um"]) / mean_rim)
    assert rep["rim_asymmetry_percent_mean"] == pytest.approx(row["rim_asymmetry_percent"])
    assert rep["settings"]["spacing_um"] == 80
    # the cost: CPU and LAMMPS's memory estimate of the one-rank run, as its log gives it
    from erosim.analysis.lammps_output import memory_mb

    assert row["cpu_s"] > 0 and row["memory_mb"] == memory_mb(Path(row["run_dir"]) / "log.lammps") > 0
    assert row["ranks"] == 1            # --np's default: CPU seconds of 2 spinning ranks are another figure
    # the same material under a name only an extra file holds (as erosim calibrate writes them):
    # every part of the run and its analysis must read it from there, and give the same crater
    import tomllib

    from erosim.calibration.toml_out import dumps
    from erosim.spec.materials import MATERIALS

    renamed = tmp_path / "renamed.toml"
    renamed.write_text(dumps({"al_renamed": tomllib.loads(MATERIALS.read_text())["al6061_t6"]}))
    out2 = tmp_path / "renamed.json"
    assert cli(["validate", "rhomboid", str(cases), "--spacing-um", "80", "-o", str(out2), "--materials",
                str(renamed), "--target-material", "al_renamed", "--out", str(tmp_path / "runs2"),
                "--workers", "1"]) == 0
    rep2 = json.loads(out2.read_text())
    assert rep2["settings"]["target_materials"] == ["al_renamed"]
    assert rep2["rows"][0]["depth_um"] == row["depth_um"] and rep2["rows"][0]["lip_um"] == row["lip_um"]


@pytest.mark.parametrize(("front", "rear", "alpha", "theta", "expected"), [
    (40.0, 30.0, 90, 0, 100 * 10 / 35),  # symmetric: the rims differ by 10 um about a mean of 35
    (30.0, 30.0, 90, 0, 0.0),
    (40.0, 30.0, 76, 14, None),          # oblique: the rims differ by the physics
    (40.0, 30.0, 90, 10, None),          # normal, but the tilted diagonal breaks the symmetry
    (None, 30.0, 90, 0, None),           # a row that predates the rims
    (0.0, 0.0, 90, 0, None),             # no pile-up at all
])
def test_rim_asymmetry_is_read_only_where_symmetry_says_the_rims_are_equal(front, rear, alpha, theta, expected):
    from erosim.analysis.validation_report import rim_asymmetry_percent

    got = rim_asymmetry_percent({"lip_front_um": front, "lip_rear_um": rear}, {"alpha_deg": alpha, "theta_deg": theta})
    assert got == (None if expected is None else pytest.approx(expected))


def test_rows_are_checked_before_anything_runs(tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text("point,angularity_deg,v_mps,theta_deg,alpha_deg\n1,30,29,0,90\n")
    with pytest.raises(ValueError, match="add an h_mm column"):
        read_cases(bad)
    bad.write_text("point,angularity_deg,v_mps,theta_deg\n1,45,29,0\n")
    with pytest.raises(ValueError, match="alpha_deg"):
        read_cases(bad)
    ok = tmp_path / "ok.csv"
    ok.write_text("point,angularity_deg,v_mps,theta_deg,alpha_deg,h_mm,target\n3,30,29,0,90,6.0,ofhc_copper\n")
    case = read_cases(ok)[0]
    assert case["h_mm"] == 6.0 and case["target"] == "ofhc_copper" and case["measured_depth_um"] is None


def _run_or_fail(run_dir, case, *args):
    """Stands in for a LAMMPS run: point 2 fails as a crashed run would, point 1 gives a row."""
    if int(case["point"]) == 2:
        raise RuntimeError("lmp exited with status 1")
    return {"point": 1, "depth_um": 120.0, "lip_um": 40.0, "crater_area_um2": 1.0, "crater_volume_mm3": 1.0,
            "rebound_speed_mps": 1.0, "rebound_angle_deg": 90.0, "tumbling": "none", "mechanism": "pile-up",
            "removed_particles": 0, "cpu_s": 1.0, "wall_s": 1.0, "particles": 10, "run_dir": run_dir}


def test_a_failed_row_is_recorded_and_the_others_are_kept(tmp_path, monkeypatch, capsys):
    """Standards: a failure never loses results already made. Row 2's run fails; the report is
    still written, with row 1's numbers and MAPE from row 1 alone, row 2 carrying its error, and
    the command exits non-zero naming it."""
    import erosim.cli.validate as validate

    monkeypatch.setattr(validate, "_run_case", _run_or_fail)
    cases = tmp_path / "cases.csv"
    cases.write_text(CSV + "2,45,46,0,90,212,83,pile-up,x\n")
    out = tmp_path / "report.json"
    assert cli(["validate", "rhomboid", str(cases), "-o", str(out), "--out", str(tmp_path / "runs"),
                "--workers", "1"]) == 1
    rep = json.loads(out.read_text())
    ok, failed = rep["rows"]
    assert ok["depth_um"] == 120.0 and failed["point"] == 2 and "status 1" in failed["error"]
    assert failed["depth_um"] is None and failed["mechanism"] is None
    assert rep["mape_percent"]["depth_um"] == pytest.approx(100 * (120 / 114 - 1))
    assert (rep["mechanisms_right"], rep["mechanisms_total"]) == (1, 1)
    assert "point 2 failed (lmp exited with status 1)" in capsys.readouterr().err


def _record_template_values(run_dir, case, rung, *args):
    """Stands in for a run (in the worker process): writes the values the row's input is rendered with."""
    from erosim.cli.validate import _spec

    (Path(run_dir) / "template_values.json").write_text(json.dumps(_spec(case, rung).template_values()))
    return _run_or_fail(run_dir, case)


def _rendered_value(row: dict, name: str):
    return json.loads((Path(row["run_dir"]) / "template_values.json").read_text())[name]


def test_the_artificial_stress_reaches_every_row_and_is_recorded(tmp_path, monkeypatch, capsys):
    """--artificial-stress is the target's Gray-Monaghan-Swift epsilon for every row (fine 2D
    spacings need it): the rendered input carries it, the report records it, and a value outside
    [0, 1] is refused naming the option before anything runs."""
    import erosim.cli.validate as validate

    monkeypatch.setattr(validate, "_run_case", _record_template_values)
    cases = tmp_path / "cases.csv"
    cases.write_text(CSV)
    out = tmp_path / "report.json"
    assert cli(["validate", "rhomboid", str(cases), "--artificial-stress", "0.3", "-o", str(out),
                "--out", str(tmp_path / "runs"), "--workers", "1"]) == 0
    rep = json.loads(out.read_text())
    assert _rendered_value(rep["rows"][0], "AS_EPS") == 0.3
    assert json.loads(out.read_text())["settings"]["artificial_stress"] == 0.3
    assert cli(["validate", "rhomboid", str(cases), "--artificial-stress", "1.5", "-o", str(tmp_path / "bad.json"),
                "--out", str(tmp_path / "runs"), "--workers", "1"]) != 0
    assert "--artificial-stress 1.5: must lie in [0, 1]" in capsys.readouterr().err
    assert not (tmp_path / "bad.json").exists()
    assert cli(["validate", "rhomboid", str(cases), "--out-of-plane", "free", "-o", str(tmp_path / "bad.json"),
                "--out", str(tmp_path / "runs"), "--workers", "1"]) != 0
    assert "--out-of-plane free: needs --dimension 3 (got 2)" in capsys.readouterr().err
    assert not (tmp_path / "bad.json").exists()


def test_the_contact_surface_reaches_every_row_is_recorded_and_keeps_reports_apart(tmp_path, monkeypatch, capsys):
    """--contact-surface planes reruns the rule of the earlier reports: the rendered input
    carries it and the report records it. A report that does not record it (every report made
    before the setting existed) reads as planes, so resuming it with the default exact is refused
    naming the setting, and with planes it is kept."""
    import erosim.cli.validate as validate

    monkeypatch.setattr(validate, "_run_case", _record_template_values)
    cases = tmp_path / "cases.csv"
    cases.write_text(CSV)
    out = tmp_path / "report.json"
    assert cli(["validate", "rhomboid", str(cases), "--contact-surface", "planes", "-o", str(out),
                "--out", str(tmp_path / "runs"), "--workers", "1"]) == 0
    rep = json.loads(out.read_text())
    assert _rendered_value(rep["rows"][0], "SURFACE") == "planes"
    assert rep["settings"]["contact_surface"] == "planes"
    del rep["settings"]["contact_surface"]
    old = tmp_path / "old.json"
    old.write_text(json.dumps(rep))
    assert cli(["validate", "rhomboid", str(cases), "--resume", str(old), "-o", str(tmp_path / "exact.json"),
                "--out", str(tmp_path / "runs")]) != 0
    assert "setting 'contact_surface' is 'planes' there but 'exact' here" in capsys.readouterr().err
    assert not (tmp_path / "exact.json").exists()
    kept = tmp_path / "kept.json"
    assert cli(["validate", "rhomboid", str(cases), "--resume", str(old), "--contact-surface", "planes",
                "-o", str(kept), "--out", str(tmp_path / "runs")]) == 0
    assert json.loads(kept.read_text())["rows"][0]["depth_um"] == rep["rows"][0]["depth_um"]


def test_a_graded_target_reaches_every_row_is_recorded_and_keeps_reports_apart(tmp_path, monkeypatch, capsys):
    """--coarse-factor 2 gives every row a graded target (the rendered input has the coarse
    spacing and the band's depth), the report records both settings and names the rung so; a
    report without them (every report made before) reads as uniform, so resuming it with
    --coarse-factor 2 is refused naming the setting."""
    import erosim.cli.validate as validate
    from erosim.analysis.fidelity_table import rung_label

    monkeypatch.setattr(validate, "_run_case", _record_template_values)
    cases = tmp_path / "cases.csv"
    cases.write_text(CSV)
    out = tmp_path / "report.json"
    assert cli(["validate", "rhomboid", str(cases), "--coarse-factor", "2", "--fine-depth-scales", "6", "-o", str(out),
                "--out", str(tmp_path / "runs"), "--workers", "1"]) == 0
    rep = json.loads(out.read_text())
    assert _rendered_value(rep["rows"][0], "DXC") == pytest.approx(80e-6)
    assert rep["settings"]["coarse_factor"] == 2 and rep["settings"]["fine_depth_scales"] == 6.0
    assert "graded x2 below 6 crater scales" in rung_label(rep["settings"])
    uniform = tmp_path / "uniform.json"
    assert cli(["validate", "rhomboid", str(cases), "-o", str(uniform), "--out", str(tmp_path / "runs"),
                "--workers", "1"]) == 0
    old = json.loads(uniform.read_text())
    assert old["settings"]["coarse_factor"] == 1 and old["settings"]["fine_depth_scales"] is None
    for key in ("coarse_factor", "fine_depth_scales"):
        del old["settings"][key]
    (tmp_path / "old.json").write_text(json.dumps(old))
    assert cli(["validate", "rhomboid", str(cases), "--resume", str(tmp_path / "old.json"), "--coarse-factor", "2",
                "-o", str(tmp_path / "graded.json"), "--out", str(tmp_path / "runs")]) != 0
    assert "setting 'coarse_factor' is 1 there but 2 here" in capsys.readouterr().err


def _record_prepared_rows(run_dir, case, *args):
    """Stands in for a run: writes which rows' inputs exist as this row starts."""
    prepared = sorted(p.parent.name for p in Path(run_dir).parent.glob("point-*/in.lammps"))
    (Path(run_dir) / "prepared.txt").write_text(" ".join(prepared))
    return _run_point(run_dir, case)


def test_every_row_is_prepared_before_the_first_runs(tmp_path, monkeypatch):
    """The rows' inputs are rendered when the validation starts, so a template edited while a
    long validation runs changes none of its rows (a row rendered later would mix versions)."""
    import erosim.cli.validate as validate

    monkeypatch.setattr(validate, "_run_case", _record_prepared_rows)
    cases = tmp_path / "cases.csv"
    cases.write_text(CSV + "2,45,46,0,90,212,83,pile-up,x\n")
    out = tmp_path / "r.json"
    assert cli(["validate", "rhomboid", str(cases), "-o", str(out), "--out", str(tmp_path / "runs"),
                "--workers", "1"]) == 0
    for row in json.loads(out.read_text())["rows"]:
        assert (Path(row["run_dir"]) / "prepared.txt").read_text() == "point-001 point-002"


def _run_point(run_dir, case, *args):
    """Stands in for a run: a row for the case's own point, and a mark that this point ran."""
    (Path(run_dir) / "ran.txt").write_text("yes")
    return {**_run_or_fail(run_dir, {"point": 1}), "point": int(case["point"]), "depth_um": 200.0}


def _run_point_noting_the_order(run_dir, case, *args):
    """Stands in for a run: appends its point to started.txt beside the row directories."""
    with open(Path(run_dir).parent / "started.txt", "a") as log:
        log.write(f"{int(case['point'])} ")
    return _run_point(run_dir, case)


def test_points_start_in_the_order_given(tmp_path, monkeypatch):
    """--points 3,1,2 with one worker starts row 3, then 1, then 2 (a user puts the longest row
    first); the report keeps the file's order 1, 2, 3."""
    import erosim.cli.validate as validate

    monkeypatch.setattr(validate, "_run_case", _run_point_noting_the_order)
    cases = tmp_path / "cases.csv"
    cases.write_text(CSV + "2,45,46,0,90,212,83,pile-up,x\n3,45,29,0,90,205,65,pile-up,x\n")
    out = tmp_path / "r.json"
    assert cli(["validate", "rhomboid", str(cases), "--points", "3,1,3,2", "-o", str(out),
                "--out", str(tmp_path / "runs"), "--workers", "1"]) == 0
    rows = json.loads(out.read_text())["rows"]
    assert [r["point"] for r in rows] == [1, 2, 3]
    assert (Path(rows[0]["run_dir"]).parent / "started.txt").read_text().split() == ["3", "1", "2"]


def _report_with_row_2_failed(tmp_path, monkeypatch):
    """A two-row case file and the report of a validation whose row 1 ran (120 um) and row 2
    failed; returns both paths."""
    import erosim.cli.validate as validate

    cases = tmp_path / "cases.csv"
    cases.write_text(CSV + "2,45,46,0,90,212,83,pile-up,x\n")
    first = tmp_path / "first.json"
    monkeypatch.setattr(validate, "_run_case", _run_or_fail)
    assert cli(["validate", "rhomboid", str(cases), "-o", str(first), "--out", str(tmp_path / "runs"),
                "--workers", "1"]) == 1
    return cases, first


def test_resume_keeps_completed_rows_and_runs_only_the_rest(tmp_path, monkeypatch, capsys):
    """--resume REPORT: a report whose row 2 failed is finished by running row 2 alone. Row 1 is
    taken over unchanged with the versions it ran with, the MAPE is over both rows (hand-counted:
    |120/114 - 1| and |200/212 - 1|), and a report of other settings is refused naming the setting."""
    import erosim.cli.validate as validate

    cases, first = _report_with_row_2_failed(tmp_path, monkeypatch)
    monkeypatch.setattr(validate, "_run_case", _run_point)
    done = tmp_path / "done.json"
    assert cli(["validate", "rhomboid", str(cases), "--resume", str(first), "-o", str(done),
                "--out", str(tmp_path / "runs"), "--workers", "1"]) == 0
    rep = json.loads(done.read_text())
    row1, row2 = rep["rows"]
    assert row1["depth_um"] == 120.0 and row1["versions"] == json.loads(first.read_text())["settings"]["versions"]
    assert not (Path(row1["run_dir"]) / "ran.txt").exists()
    assert row2["point"] == 2 and row2["depth_um"] == 200.0 and (Path(row2["run_dir"]) / "ran.txt").exists()
    expected = 100 * (abs(120 / 114 - 1) + abs(200 / 212 - 1)) / 2
    assert rep["mape_percent"]["depth_um"] == pytest.approx(expected)
    assert rep["settings"]["resumed_from"] == str(first)
    assert "(kept from the resumed report)" in capsys.readouterr().out
    assert cli(["validate", "rhomboid", str(cases), "--resume", str(done), "--spacing-um", "20",
                "-o", str(tmp_path / "other.json"), "--out", str(tmp_path / "runs")]) != 0
    assert "setting 'spacing_um' is 40.0 there but 20.0 here" in capsys.readouterr().err
    assert not (tmp_path / "other.json").exists()


@pytest.mark.parametrize("text, why", [("{not json", "Expecting property name"),
                                       ('{"settings": {}}', "'rows'"),
                                       ('{"settings": {}, "rows": {}}', "wrong type")])
def test_resume_of_what_is_not_a_report_is_refused_naming_it(tmp_path, capsys, text, why):
    cases = tmp_path / "cases.csv"
    cases.write_text(CSV)
    bad = tmp_path / "bad.json"
    bad.write_text(text)
    assert cli(["validate", "rhomboid", str(cases), "--resume", str(bad), "-o", str(tmp_path / "r.json"),
                "--out", str(tmp_path / "runs")]) != 0
    err = capsys.readouterr().err
    assert f"--resume {bad}: not a readable validate report" in err and why in err
    assert not (tmp_path / "r.json").exists() and not (tmp_path / "runs").exists()


def test_resume_keeps_the_rows_of_a_report_made_with_another_target_material(tmp_path, monkeypatch):
    """--materials F --target-material T with --resume: the earlier report's rows ran on T too, so
    they are kept (before, its CSV's own target column was compared with T and every row was
    dropped without a word, and all of them ran again)."""
    import tomllib

    import erosim.cli.validate as validate
    from erosim.calibration.toml_out import dumps
    from erosim.spec.materials import MATERIALS

    renamed = tmp_path / "renamed.toml"
    renamed.write_text(dumps({"al_renamed": tomllib.loads(MATERIALS.read_text())["al6061_t6"]}))
    options = ["--materials", str(renamed), "--target-material", "al_renamed", "--out", str(tmp_path / "runs"),
               "--workers", "1"]
    cases = tmp_path / "cases.csv"
    cases.write_text(CSV + "2,45,46,0,90,212,83,pile-up,x\n")
    monkeypatch.setattr(validate, "_run_case", _run_point)
    first = tmp_path / "first.json"
    assert cli(["validate", "rhomboid", str(cases), "--points", "1", "-o", str(first), *options]) == 0
    done = tmp_path / "done.json"
    assert cli(["validate", "rhomboid", str(cases), "--resume", str(first), "--points", "2", "-o", str(done),
                *options]) == 0
    row1, row2 = json.loads(done.read_text())["rows"]
    assert row1["run_dir"] == json.loads(first.read_text())["rows"][0]["run_dir"] and row1["depth_um"] == 200.0
    assert row2["depth_um"] == 200.0 and row2["run_dir"] != row1["run_dir"]


def test_reanalyze_takes_kept_rows_through_this_analysis(tmp_path, monkeypatch):
    """--resume R --reanalyze: a kept row whose run directory still holds its final dump is
    analysed again (its CPU time stays the run's); one whose directory is gone is taken as it is,
    marked reanalysed false; --reanalyze without --resume is refused."""
    import erosim.cli.validate as validate

    cases = tmp_path / "cases.csv"
    cases.write_text(CSV + "2,45,46,0,90,212,83,pile-up,x\n")
    monkeypatch.setattr(validate, "_run_case", _run_point)
    first = tmp_path / "first.json"
    assert cli(["validate", "rhomboid", str(cases), "-o", str(first), "--out", str(tmp_path / "runs"),
                "--workers", "1"]) == 0
    rows = json.loads(first.read_text())["rows"]
    (Path(rows[0]["run_dir"]) / "target_final.dump").write_text("stands in for a finished run")
    seen = []

    def analysed(run_dir, case, wall, nprocs, t0):
        seen.append(int(case["point"]))
        return {**_run_point(str(run_dir), case), "depth_um": 150.0, "cpu_s": 0.01}

    monkeypatch.setattr(validate, "_analysed_row", analysed)
    again = tmp_path / "again.json"
    assert cli(["validate", "rhomboid", str(cases), "--resume", str(first), "--reanalyze", "-o", str(again),
                "--out", str(tmp_path / "runs")]) == 0
    row1, row2 = json.loads(again.read_text())["rows"]
    assert seen == [1]
    assert row1["depth_um"] == 150.0 and row1["reanalysed"] is True and row1["cpu_s"] == rows[0]["cpu_s"]
    assert row2["depth_um"] == 200.0 and row2["reanalysed"] is False
    assert cli(["validate", "rhomboid", str(cases), "--reanalyze", "-o", str(tmp_path / "x.json"),
                "--out", str(tmp_path / "runs")]) != 0


def test_points_run_only_the_rows_named(tmp_path, monkeypatch, capsys):
    """--points 2: only row 2 runs; row 1 (not kept from a report) is reported as not run, with
    no numbers, and the MAPE is row 2's alone (|200/212 - 1|); an unknown point is refused
    naming the points of the file."""
    import erosim.cli.validate as validate

    cases = tmp_path / "cases.csv"
    cases.write_text(CSV + "2,45,46,0,90,212,83,pile-up,x\n")
    monkeypatch.setattr(validate, "_run_case", _run_point)
    out = tmp_path / "two.json"
    assert cli(["validate", "rhomboid", str(cases), "--points", "2", "-o", str(out), "--out", str(tmp_path / "runs"),
                "--workers", "1"]) == 0
    row1, row2 = json.loads(out.read_text())["rows"]
    assert row1["depth_um"] is None and row1["error"] == "not run: not among --points" and row1["run_dir"] is None
    assert row2["depth_um"] == 200.0
    assert json.loads(out.read_text())["mape_percent"]["depth_um"] == pytest.approx(100 * (1 - 200 / 212))
    assert "point 1: not run: not among --points" in capsys.readouterr().out
    assert cli(["validate", "rhomboid", str(cases), "--points", "2,9", "-o", str(tmp_path / "x.json"),
                "--out", str(tmp_path / "runs")]) != 0
    assert "--points '2,9': 9 not among the points of the case file (1-2)" in capsys.readouterr().err
    # with --resume, a point named runs again and the other rows are kept
    again = tmp_path / "again.json"
    monkeypatch.setattr(validate, "_run_case", _run_or_fail)       # row 1 now gives 120 um
    assert cli(["validate", "rhomboid", str(cases), "--resume", str(out), "--points", "1", "-o", str(again),
                "--out", str(tmp_path / "runs"), "--workers", "1"]) == 0
    row1, row2 = json.loads(again.read_text())["rows"]
    assert row1["depth_um"] == 120.0 and "versions" not in row1
    assert row2["depth_um"] == 200.0 and row2["versions"] is not None


def test_points_none_with_reanalyze_runs_nothing(tmp_path, monkeypatch):
    """--resume R --reanalyze --points none: the kept row 1 is analysed again and the failed row 2
    is not run (it stays not run, with no numbers): a report brought to this version's analysis
    without spending a run."""
    import erosim.cli.validate as validate

    cases, first = _report_with_row_2_failed(tmp_path, monkeypatch)
    row1 = json.loads(first.read_text())["rows"][0]
    (Path(row1["run_dir"]) / "target_final.dump").write_text("stands in for a finished run")
    # the report's notes (written by hand) go on into the resumed report
    first.write_text(json.dumps({**json.loads(first.read_text()), "notes": ["- a note on row 1"]}))

    def must_not_run(*args):
        raise AssertionError("a row ran")

    monkeypatch.setattr(validate, "_run_case", must_not_run)
    monkeypatch.setattr(validate, "_analysed_row",
                        lambda run_dir, case, wall, nprocs, t0: {**row1, "depth_um": 150.0})
    again = tmp_path / "again.json"
    cli(["validate", "rhomboid", str(cases), "--resume", str(first), "--reanalyze", "--points", "none",
         "-o", str(again), "--out", str(tmp_path / "runs")])
    kept, missing = json.loads(again.read_text())["rows"]
    assert kept["depth_um"] == 150.0 and kept["reanalysed"] is True
    assert json.loads(again.read_text())["notes"] == ["- a note on row 1"]
    # the failed row stays as the earlier report had it, its run directory named (a row killed
    # mid-run would otherwise lose the directory a later --resume continues it from)
    before = json.loads(first.read_text())["rows"][1]
    assert missing["depth_um"] is None and missing["error"] == before["error"]
    assert missing["run_dir"] == before["run_dir"] is not None


def _run_copying_the_report(run_dir, case, *args):
    """Stands in for a run; row 2's copies the report on disk (tmp/report.json, run_dir being
    tmp/runs/<validation>/point-002) to tmp/mid_run.json once row 1's is in it (the report is
    written before any row has finished too)."""
    import time

    tmp = Path(run_dir).parents[2]
    if int(case["point"]) == 2:
        for _ in range(200):
            report = tmp / "report.json"
            if report.is_file() and json.loads(report.read_text())["rows"][0]["depth_um"] is not None:
                break
            time.sleep(0.05)
        (tmp / "mid_run.json").write_text((tmp / "report.json").read_text())
    return _run_point(run_dir, case)


def test_the_report_is_written_after_every_row_so_a_kill_keeps_the_finished_ones(tmp_path, monkeypatch):
    """While row 2 runs, the report on disk already holds row 1's numbers and row 2 as not run
    (the stand-in for row 2's run copies it, as a kill at that moment would leave it); --resume
    of that copy runs row 2 alone and keeps row 1."""
    import erosim.cli.validate as validate

    cases = tmp_path / "cases.csv"
    cases.write_text(CSV + "2,45,46,0,90,212,83,pile-up,x\n")
    out = tmp_path / "report.json"
    mid_run = tmp_path / "mid_run.json"

    monkeypatch.setattr(validate, "_run_case", _run_copying_the_report)
    assert cli(["validate", "rhomboid", str(cases), "-o", str(out), "--out", str(tmp_path / "runs"),
                "--workers", "1"]) == 0
    row1, row2 = json.loads(mid_run.read_text())["rows"]
    assert row1["depth_um"] == 200.0 and row2["depth_um"] is None and row2["error"].startswith("not run")
    monkeypatch.setattr(validate, "_run_case", _run_point)
    done = tmp_path / "done.json"
    assert cli(["validate", "rhomboid", str(cases), "--resume", str(mid_run), "-o", str(done),
                "--out", str(tmp_path / "runs"), "--workers", "1"]) == 0
    rows = json.loads(done.read_text())["rows"]
    assert rows[0]["versions"] is not None and "versions" not in rows[1] and rows[1]["depth_um"] == 200.0
