"""erosim report fidelity: rungs side by side, on hand-built reports whose errors, counts and
costs can be worked out by hand."""

import json

import pytest

from erosim.analysis.fidelity_table import expected_tumbling, rung_label, rung_summary
from erosim.analysis.validation_report import reference_predictions
from erosim.cli import main as cli

CSV = ("point,angularity_deg,v_mps,theta_deg,alpha_deg,depth_um,lip_um,sim_depth_um,sim_lip_um,mechanism\n"
       "1,45,29,0,90,100,50,110,40,pile-up\n"
       "6,45,45,14,76,200,200,260,100,pile-up\n"
       "8,45,45,39,51,80,,120,,chip separation\n")


def _row(point, depth, lip, mechanism, tumbling, cpu, meas):
    m_depth, m_lip, m_mech = meas
    return {"point": point, "depth_um": depth, "lip_um": lip, "mechanism": mechanism, "tumbling": tumbling,
            "cpu_s": cpu, "measured_depth_um": m_depth, "measured_lip_um": m_lip, "measured_mechanism": m_mech}


MEAS = {1: (100.0, 50.0, "pile-up"), 6: (200.0, 200.0, "pile-up"), 8: (80.0, None, "chip separation")}
# depth errors +10 %, -25 %, +50 % -> MAPE 28.33 %; lip -20 %, -50 % -> 35 %; 3 of 3 mechanisms;
# senses: none (right), backward (wrong: pile-up at oblique incidence is forward), backward (right)
SPH = {"settings": {"fidelity": "sph", "dimension": 2, "spacing_um": 40.0, "rate_model": "cowper_symonds",
                    "contact_surface": "exact"},
       "rows": [_row(1, 110.0, 40.0, "pile-up", "none", 50.0, MEAS[1]),
                _row(6, 150.0, 100.0, "pile-up", "backward", 100.0, MEAS[6]),
                _row(8, 120.0, 30.0, "chip separation", "backward", 300.0, MEAS[8])]}
# no lip in the model; depth -20 % each -> 20 %; row 8 called pile-up; every sense right
RP = {"settings": {"fidelity": "rigid-plastic", "dimension": 2},
      "rows": [_row(1, 80.0, None, "pile-up", "none", 0.5, MEAS[1]),
               _row(6, 160.0, None, "pile-up", "forward", 1.5, MEAS[6]),
               _row(8, 64.0, None, "pile-up", "backward", 2.0, MEAS[8])]}


@pytest.fixture()
def cases(tmp_path):
    path = tmp_path / "cases.csv"
    path.write_text(CSV)
    return path


def test_each_rung_is_summarised_as_counted_by_hand(cases):
    ref = reference_predictions(cases)
    s = rung_summary(SPH, ref)
    assert s["depth_mape_percent"] == pytest.approx((10 + 25 + 50) / 3)
    assert s["lip_mape_percent"] == pytest.approx(35.0)
    assert (s["mechanisms_right"], s["mechanisms_measured"]) == (3, 3)
    assert (s["tumbling_right"], s["tumbling_judged"]) == (2, 3)
    assert s["cpu_s_total"] == 450.0 and s["cpu_s_median_row"] == 100.0
    assert s["rim_asymmetry_percent"] is None          # the rows predate the rims
    r = rung_summary(RP, ref)
    assert r["depth_mape_percent"] == pytest.approx(20.0) and r["lip_mape_percent"] is None
    assert (r["mechanisms_right"], r["tumbling_right"]) == (2, 3)


def test_the_rim_asymmetry_is_averaged_over_the_symmetric_rows_only(cases):
    """Rims 40 / 30 um on row 1 (normal, theta 0: 28.6 %); row 6's 100 / 20 are oblique and
    do not count: the rung's asymmetry is row 1's, over one row."""
    report = json.loads(json.dumps(SPH))
    report["rows"][0].update(lip_front_um=40.0, lip_rear_um=30.0)
    report["rows"][1].update(lip_front_um=100.0, lip_rear_um=20.0)
    s = rung_summary(report, reference_predictions(cases))
    assert s["rim_asymmetry_percent"] == pytest.approx(100 * 10 / 35) and s["rim_asymmetry_rows"] == 1


def test_expected_sense_follows_the_measured_mechanism():
    assert expected_tumbling({"alpha_deg": 90.0, "theta_deg": 0.0}, "pile-up") == "none"
    assert expected_tumbling({"alpha_deg": 76.0, "theta_deg": 14.0}, "pile-up") == "forward"
    assert expected_tumbling({"alpha_deg": 51.0, "theta_deg": 39.0}, "chip separation") == "backward"
    assert expected_tumbling({"alpha_deg": 51.0, "theta_deg": 39.0}, None) is None


def test_labels_name_the_rung():
    assert rung_label(RP["settings"]) == "rigid-plastic 2D"
    assert rung_label(SPH["settings"]) == "SPH 2D, 40 um"
    exact = {"contact_surface": "exact"}
    assert rung_label({"dimension": 3, "slice_layers": 4, "spacing_um": 60.0, "rate_model": "johnson_cook",
                       **exact}) == "SPH 3D slice (4 layers), 60 um, johnson_cook rate"
    assert rung_label({"dimension": 2, "spacing_um": 20.0, "artificial_stress": 0.3, **exact}) == \
        "SPH 2D, 20 um, artificial stress 0.3"
    assert rung_label({"dimension": 3, "out_of_plane": "free", "slice_layers": None, "spacing_um": 120.0,
                       **exact}) == "SPH full 3D, 120 um"
    # the face-plane contact is named: a report that does not record the surface predates the
    # setting, when it was the only contact
    assert rung_label({"dimension": 2, "spacing_um": 40.0, "contact_surface": "planes"}) == \
        "SPH 2D, 40 um, plane contact"
    assert rung_label({"fidelity": "sph", "dimension": 2, "spacing_um": 40.0}) == "SPH 2D, 40 um, plane contact"


def _fidelity_table(tmp_path, cases, reports):
    """The text erosim report fidelity writes for these reports (saved as JSON files first)."""
    paths = []
    for k, rep in enumerate(reports):
        path = tmp_path / f"r{k}.json"
        path.write_text(json.dumps(rep))
        paths.append(str(path))
    out = tmp_path / "fidelity.md"
    assert cli(["report", "fidelity", *paths, "--cases", str(cases), "-o", str(out)]) == 0
    return out.read_text()


def test_the_command_writes_the_table_with_every_rung_and_the_reference_model(tmp_path, cases):
    text = _fidelity_table(tmp_path, cases, [RP, SPH])
    assert "| rigid-plastic 2D | 3 | 20.0 | - | - | 2 / 3 | 3 / 3 | 4.0 | 1.50 |" in text
    assert "| SPH 2D, 40 um | 3 | 28.3 | 35.0 | - | 3 / 3 | 2 / 3 | 450.0 | 100.00 |" in text
    # the reference model's depth errors: +10, +30, +50 % -> 30 %; lip -20, -50 % -> 35 %
    assert "depth MAPE 30.0 %, lip MAPE 35.0 %" in text
    assert "| 6 | 200 | 260 (30) | 160 (-20) | 150 (-25) |" in text


def test_a_failed_row_is_left_out_of_its_rung(cases):
    failed = {"settings": SPH["settings"], "rows": SPH["rows"][:2] + [
        {"point": 8, "error": "lmp exited with status 1", "depth_um": None, "mechanism": None, "tumbling": None,
         "cpu_s": None, "measured_depth_um": 80.0, "measured_lip_um": None, "measured_mechanism": "chip separation"}]}
    s = rung_summary(failed, reference_predictions(cases))
    assert s["rows"] == 2 and s["depth_mape_percent"] == pytest.approx((10 + 25) / 2)
    assert (s["mechanisms_right"], s["mechanisms_measured"]) == (2, 2) and s["cpu_s_total"] == 150.0


def test_reports_that_are_not_validate_reports_are_named(tmp_path, cases, capsys):
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"rows": [{"depth_um": 1.0}]}))
    assert cli(["report", "fidelity", str(bad), "-o", str(tmp_path / "x.md")]) != 0
    assert "bad.json: rows [0] have no 'point'" in capsys.readouterr().err
    good = tmp_path / "good.json"
    good.write_text(json.dumps(SPH))
    assert cli(["report", "validation", str(good), str(good), "--cases", str(cases), "-o", str(tmp_path / "y.md")]) != 0
    assert "give one report (got 2)" in capsys.readouterr().err
    assert not (tmp_path / "x.md").exists() and not (tmp_path / "y.md").exists()


def _validation_markdown(tmp_path, cases, report, name):
    """`erosim report validation` of a report: the Markdown's text and its path."""
    rep = tmp_path / f"{name}.json"
    rep.write_text(json.dumps(report))
    out = tmp_path / f"{name}.md"
    assert cli(["report", "validation", str(rep), "--cases", str(cases), "-o", str(out)]) == 0
    return out.read_text(), out


def test_the_validation_report_of_one_rung_has_its_rows_and_errors(tmp_path, cases):
    """erosim report validation (same helpers): row 6 of the SPH rung, 150 um against 200 (-25 %),
    the reference model's 260 (+30 %)."""
    text, out = _validation_markdown(tmp_path, cases, SPH, "sph")
    assert "| 6 | 45 | 76 | 14 | 200 | 150 | -25.0 | 260 | 30.0 | 200 | 100 | -50.0 | 100 | -50.0 |" in text
    assert "Mechanism right in 3 of 3 rows." in text and out.with_suffix(".png").stat().st_size > 1000


def test_the_validation_report_compares_with_the_reference_on_the_rows_run(tmp_path, cases):
    """Row 6 not run: the reference model's depth MAPE is over rows 1 and 8 alone (+10 % and
    +50 %: 30 %, not the 23.3 % of all three with row 6's +30 %), and the mechanism count says
    2 of 2 rows with one not run."""
    report = json.loads(json.dumps(SPH))
    report["rows"][1] = {"point": 6, "depth_um": None, "lip_um": None, "error": "not run", "measured_depth_um": 200.0,
                         "measured_lip_um": 200.0, "measured_mechanism": "pile-up"}
    text, _ = _validation_markdown(tmp_path, cases, report, "partial")
    assert "| crater depth (um) | 30.0 | 30.0 |" in text
    assert "Mechanism right in 2 of 2 rows (1 not run or failed: the means are over the rows run)." in text


def test_the_at_rest_mark_and_its_legend_appear_only_with_a_row_at_rest(tmp_path, cases):
    text, _ = _validation_markdown(tmp_path, cases, SPH, "moving")
    assert "(at rest)" not in text
    report = json.loads(json.dumps(SPH))
    report["rows"][2]["erodent_at_rest"] = True
    text, _ = _validation_markdown(tmp_path, cases, report, "lodged")
    assert "| backward (at rest) |" in text and "(at rest): the erodent stayed in its crater" in text


def test_the_two_rims_are_listed_with_the_normal_impacts_asymmetry(tmp_path, cases):
    """Row 1 (normal, theta 0) with rims 40 and 30 um: asymmetry 10 / 35 = 28.6 %; row 6 (oblique) has its
    rims listed but no asymmetry; a report whose rows predate the rims has no such section."""
    text, _ = _validation_markdown(tmp_path, cases, SPH, "no_rims")
    assert "The two rims" not in text
    report = json.loads(json.dumps(SPH))
    report["rows"][0].update(lip_front_um=40.0, lip_rear_um=30.0, rim_asymmetry_percent=100 * 10 / 35)
    report["rows"][1].update(lip_front_um=100.0, lip_rear_um=20.0, rim_asymmetry_percent=None)
    text, _ = _validation_markdown(tmp_path, cases, report, "rims")
    assert "| 1 | 90 | 50 | 40.0 | 30.0 | 28.6 |" in text
    assert "| 6 | 76 | 200 | 100.0 | 20.0 | - |" in text
    assert "Rim asymmetry of the symmetric impacts: 28.6 % on average over 1 rows (largest 28.6 %)." in text


def _rung(spacing, depths, eps=0.3):
    """A 2D SPH rung at `spacing` with the given depth per point (None: row not run)."""
    rows = [_row(p, d, 40.0, "pile-up", "none", 10.0, MEAS[p]) for p, d in depths.items() if d is not None]
    return {"settings": {**SPH["settings"], "spacing_um": spacing, "artificial_stress": eps}, "rows": rows}


def test_rungs_that_differ_only_in_spacing_are_extrapolated(tmp_path, cases):
    """Depths on f = 120 - 0.01 h^2 at 10, 20, 40 um (119, 116, 104): Richardson gives 120 at
    order 2, an error of +20 % against the measured 100; a rung of another artificial stress
    is no part of the ladder; a row two spacings ran has no estimate."""
    from erosim.analysis.fidelity_table import row_convergence, spacing_ladders

    rungs = [_rung(40.0, {1: 104.0, 6: 150.0}), _rung(60.0, {1: 90.0}, eps=0.0), _rung(20.0, {1: 116.0, 6: 160.0}),
             _rung(10.0, {1: 119.0, 6: None})]
    (ladder,) = spacing_ladders(rungs)
    assert ladder == [3, 2, 0]                         # finest first; the 60 um rung has no artificial stress
    c = row_convergence(rungs, ladder, 1, "depth_um")
    assert c["values"] == [119.0, 116.0, 104.0]
    assert c["richardson"]["order"] == pytest.approx(2.0, abs=1e-6)
    assert c["richardson"]["extrapolated"] == pytest.approx(120.0, abs=1e-6)
    assert row_convergence(rungs, ladder, 6, "depth_um") == {"values": [None, 160.0, 150.0], "richardson": None}
    text = _fidelity_table(tmp_path, cases, rungs)
    assert "SPH 2D, artificial stress 0.3: 10 um, 20 um, 40 um." in text
    assert "| 1 | crater depth | 119 | 116 | 104 | 120 (2.00) | 100 | 20 |" in text
    assert "| 6 | crater depth | - | 160 | 150 | none | 200 | - |" in text
    assert "| 8 |" not in text.split("## Convergence with spacing")[1].split("## Mechanism")[0]   # no rung ran it
    assert spacing_ladders([SPH, RP]) == []            # no ladder, no section


@pytest.mark.parametrize("notes", ["Row 6 ran on a graded target.", ["Row 6 ran on a graded target."]])
def test_a_records_notes_are_its_paragraphs_or_one_paragraph(tmp_path, cases, notes):
    """Hand-written records carry their notes as a list of paragraphs or as one string; either
    way the paragraph comes out whole (a string was once spread one letter a line)."""
    text, _ = _validation_markdown(tmp_path, cases, {**SPH, "notes": notes}, "noted")
    assert "## Notes\n\nRow 6 ran on a graded target.\n" in text


def test_a_row_stopped_part_way_shows_its_last_dump_in_brackets_and_stays_out_of_the_means(tmp_path, cases):
    """Row 6 of the SPH rung stopped at 101.5 us, where it read 250 um deep (+25 %) and a
    150 um lip (-25 %): the depth and lip tables show that in brackets; the summary counts the
    rung's two finished rows only (depth +10 and +50 %: 30 %)."""
    stopped = json.loads(json.dumps(SPH))
    stopped["rows"][1] = {"point": 6, "depth_um": None, "lip_um": None, "mechanism": None, "tumbling": None,
                          "cpu_s": None, "error": "LAMMPS failed: ERROR: fix sph/solid/energy_guard ...",
                          "measured_depth_um": 200.0, "measured_lip_um": 200.0, "measured_mechanism": "pile-up",
                          "last_frame": {"frame_time_us": 101.5, "depth_um": 250.0, "lip_um": 150.0}}
    text = _fidelity_table(tmp_path, cases, [stopped])
    assert "| 6 | 200 | 260 (30) | [250 (25) at 102 us] |" in text
    assert "| 6 | 200 | 100 (-50) | [150 (-25) at 102 us] |" in text
    assert "| SPH 2D, 40 um | 2 | 30.0 |" in text
