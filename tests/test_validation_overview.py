"""erosim report overview: the validation report over hand-built validate reports and sample
records, whose errors, counts and verdicts can be worked out by hand."""

import json
import math

import pytest

from erosim.analysis.sample_report import format_figure
from erosim.analysis.validation_overview import counterpart_2d, forward_count, rhomboid_errors
from erosim.analysis.validation_report import model_setting, reference_predictions
from erosim.cli import main as cli

CSV = ("point,angularity_deg,v_mps,theta_deg,alpha_deg,depth_um,lip_um,sim_depth_um,sim_lip_um,mechanism\n"
       "1,45,29,0,90,100,50,110,40,pile-up\n"
       "8,45,45,39,51,80,,120,,chip separation\n")


def _row(point, depth, lip, mechanism, meas_depth, meas_lip, meas_mech, **extra):
    return {"point": point, "depth_um": depth, "lip_um": lip, "mechanism": mechanism, "tumbling": "none",
            "cpu_s": 10.0, "measured_depth_um": meas_depth, "measured_lip_um": meas_lip,
            "measured_mechanism": meas_mech, **extra}


SETTINGS = {"fidelity": "sph", "dimension": 2, "spacing_um": 40.0, "rate_model": "reference",
            "artificial_stress": 0.0, "contact_surface": "exact"}
# depth -10 % and +10 % -> 10 %, under the 15 % goal; lip -40 % (row 8 has no measured lip) -> 40 %;
# row 8 called a pile-up: 1 of 2 mechanisms.  The reference model: depth +10 %, +50 % -> 30 %; lip -20 %.
# Row 1's rims 30 and 20 um: an asymmetry of 10 / 25 = 40 %.
STATED = {"settings": SETTINGS,
          "rows": [_row(1, 90.0, 30.0, "pile-up", 100.0, 50.0, "pile-up", lip_front_um=30.0, lip_rear_um=20.0),
                   _row(8, 88.0, 5.0, "pile-up", 80.0, None, "chip separation")]}
# the same model in a periodic slice, row 1 only: depth -20 %, lip -20 %
SLICE = {"settings": {**SETTINGS, "dimension": 3, "slice_layers": 4},
         "rows": [_row(1, 80.0, 40.0, "pile-up", 100.0, 50.0, "pile-up"),
                  _row(8, None, None, None, 80.0, None, "chip separation", error="stopped")]}


def _record(alpha, forward, members, below=0, above=0, seed=1, crater_mean=5.0, planned=None, crater_sd=1.0):
    """A sample record of ``members`` members (of ``planned``), ``forward`` of them tumbling forward."""
    # the backward members glance: craters 1 um deep, below the measured 3-37 um
    figures = {str(i): {"tumbling": "forward" if i < forward else "backward", "depth_um": 5.0 if i < forward else 1.0}
               for i in range(members)}
    stat = {"mean": 5.0, "sd": 1.0, "se_percent": 2.0, "median": 5.0, "min": 4.0, "max": 6.0, "n": members}
    return {"alpha_deg": alpha, "seed": seed, "member_figures": figures, "member_ids": list(range(members)),
            "members": members, "members_planned": planned or members, "below_measured_range": below, "above_measured_range": above,
            "fraction_tumbling_forward": forward / members, "fraction_removing_material": 0.0, "spacing_um": 10.0,
            "wall_seconds_per_member": {"mean": 100.0}, "depth_um": stat,
            "crater_volume_um3": {**stat, "mean": crater_mean, "sd": crater_sd},
            "sampling_crater_volume": {"size": members, "median_spread_percent": 20.0, "tolerance_percent": 6.0,
                                       "fraction_within_tolerance": 0.05}}


@pytest.fixture()
def cases(tmp_path):
    path = tmp_path / "cases.csv"
    path.write_text(CSV)
    return path


def test_the_errors_of_a_rung_and_of_the_reference_model_are_over_the_rows_it_ran(cases):
    ref = reference_predictions(cases)
    e = rhomboid_errors(STATED, ref)
    assert e["depth_um_mape"] == pytest.approx(10.0) and e["depth_um_mape_reference"] == pytest.approx(30.0)
    assert e["lip_um_mape"] == pytest.approx(40.0) and e["lip_um_mape_reference"] == pytest.approx(20.0)
    assert (e["mechanisms_right"], e["mechanisms_judged"]) == (1, 2)
    s = rhomboid_errors(SLICE, ref)           # the stopped row is left out, the reference's too
    assert s["rows"] == 1 and s["depth_um_mape"] == pytest.approx(20.0)
    assert s["depth_um_mape_reference"] == pytest.approx(10.0)


def test_a_3d_rung_is_paired_with_the_2d_rung_of_its_settings():
    other = {"settings": {**SETTINGS, "spacing_um": 20.0}, "rows": []}
    assert counterpart_2d([other, STATED, SLICE], SLICE) is STATED
    assert counterpart_2d([other, SLICE], SLICE) is None
    # a report from before --artificial-stress ran none: the same model as one that records 0
    old = {"settings": {k: v for k, v in SETTINGS.items() if k != "artificial_stress"}, "rows": []}
    assert model_setting(old["settings"], "artificial_stress") == 0.0
    assert counterpart_2d([old], SLICE) is old


def test_forward_tumbling_is_counted_from_the_members(tmp_path, cases):
    assert forward_count(_record(30.0, 7, 10)) == (7, 10)
    # all ten forward is the likeliest count at 0.96: P = 1, consistent with the report
    path = tmp_path / "s30.json"
    path.write_text(json.dumps(_record(30.0, 10, 10)))
    out = tmp_path / "v.md"
    assert cli(["report", "overview", str(path), "--cases", str(cases), "-o", str(out)]) == 0
    assert "| 10 of 10, 100 % (P = 1) | 96 % | met |" in out.read_text()


def test_the_report_judges_each_goal_from_the_records(tmp_path, cases, capsys):
    paths = {}
    for name, data in {"stated": STATED, "slice": SLICE, "s30": _record(30.0, 7, 10, below=3),
                       "s90": _record(90.0, 2, 4)}.items():
        paths[name] = tmp_path / f"{name}.json"
        paths[name].write_text(json.dumps(data))
    out = tmp_path / "docs" / "validation.md"
    assert cli(["report", "overview", str(paths["stated"]), str(paths["s30"]), str(paths["slice"]),
                str(paths["s90"]), "--cases", str(cases), "-o", str(out)]) == 0
    text = out.read_text()
    goals = {line.split(" | ")[0].lstrip("| "): line for line in text.splitlines() if line.startswith("| ")}
    assert goals["rhomboid rows: crater depth MAPE"].endswith("| 10.0 % | 30.0 % | met |")
    assert goals["rhomboid rows: lip height MAPE"].endswith("| 40.0 % | 20.0 % | not met |")
    assert "| 1 of 2 | - | not met |" in goals["rhomboid rows: mechanism"]
    # 7 of 10 forward against 0.96: every count up to 7 is as unlikely as 7 or less, every count
    # above it likelier, so the two-sided P is the lower tail, 0.0062: not the reported fraction
    p = sum(math.comb(10, k) * 0.96 ** k * 0.04 ** (10 - k) for k in range(8))
    assert f"7 of 10, 70 % (P = {p:.2g})" in goals["sample at 30 deg: tumbling forward"]
    assert goals["sample at 30 deg: tumbling forward"].endswith("| not met |")
    # the three backward ones glanced: among the craters in the measured range all 7 are forward
    assert "| 7 of 7, 100 % (P = 1) | 96 % | met |" in goals["sample at 30 deg: tumbling forward, craters 3-37 um deep"]
    # 5 um at 10 um spacing: from half to one spacing; 1 um: under half
    assert "| depths under half a spacing / half to one / one or more | 2 / 2 / 0 | 3 / 7 / 0 |" in text
    # at 30 deg the 3 glancing (1 um) members are backward, the 7 at 5 um forward; none at 90 deg
    assert ("| tumbling forward by depth: under half a spacing / half to one / one or more | - "
            "| 0/3 / 7/7 / 0/0 |") in text
    assert "Tumbling at 30 deg over the" not in text                   # one sample at 30 deg: nothing to pool
    assert "70 % within" in goals["sample at 30 deg: craters 3-37 um deep"]   # 3 of 10 below, by the counts
    assert "overlapping impacts: erosion rate against angle" in goals
    # the stated rung's table, the slice against its 2D twin on the slice's one row, both angles
    assert "| 8 | 45 | 51 | 39 | 80 | 88 (10.0) | 120 (50.0) |" in text
    assert "| SPH 3D slice (4 layers), 40 um | 1 | 20.0 / 10.0 | 20.0 / 40.0 |" in text
    # the rungs over spacing: the stated rung with its rim asymmetry, the slice without rims
    assert "| SPH 2D, 40 um | 40 | 2 | 10.0 | 30.0 | 40.0 | 20.0 | 40.0 | 1 / 2 | 20 |" in text
    assert "| SPH 3D slice (4 layers), 40 um | 40 | 1 | 20.0 | 10.0 | 20.0 | 20.0 | - | 1 / 1 | 10 |" in text
    assert "| quantity | 90 deg | 30 deg |" in text and "| tumbling forward | 50 % (about y: no forward at 90 deg) | 70 % |" in text
    assert (tmp_path / "docs" / "validation_rhomboid.png").is_file()
    assert (tmp_path / "docs" / "validation_spacing.png").is_file()


def test_two_records_of_one_sample_are_refused(tmp_path, cases, capsys):
    a, b = tmp_path / "a.json", tmp_path / "b.json"
    a.write_text(json.dumps(_record(30.0, 1, 2)))
    b.write_text(json.dumps(_record(30.0, 2, 2)))
    assert cli(["report", "overview", str(a), str(b), "-o", str(tmp_path / "v.md")]) != 0
    assert "give one record a sample" in capsys.readouterr().err


# sd 1 over 10 members: se 0.32, so 3 apart is beyond sampling noise; sd 10 (se 3.2): within
@pytest.mark.parametrize("means, planned, sd, verdict, noise", [
    ((100.0, 103.0, 105.0), None, 1.0, "met", "beyond"),        # 105 / 100 - 1 = 5.0 %
    ((100.0, 110.0, 104.0), None, 1.0, "not met", "beyond"),    # 10.0 %
    ((100.0, 103.0, 105.0), 20, 10.0, "-", "within"),           # samples part way: the spread, no verdict
    ((100.0, 103.0), None, 10.0, "-", "within"),                # two of the three samples
])
def test_independent_samples_are_judged_on_the_spread_of_their_means(tmp_path, cases, means, planned, sd, verdict,
                                                                     noise):
    paths = []
    for seed, mean in enumerate(means, start=1):
        paths.append(tmp_path / f"s{seed}.json")
        paths[-1].write_text(json.dumps(_record(30.0, 10, 10, seed=seed, crater_mean=mean, crater_sd=sd,
                                                planned=planned if seed == 2 else None)))
    out = tmp_path / "v.md"
    assert cli(["report", "overview", *map(str, paths), "--cases", str(cases), "-o", str(out)]) == 0
    line = next(x for x in out.read_text().splitlines() if x.startswith("| 3 samples at 30 deg"))
    spread = 100 * (max(means) / min(means) - 1)
    assert f"spread {spread:.1f} %" in line and line.endswith(f"| {verdict} |")
    assert f"{noise} sampling noise (Welch ANOVA, P = " in line
    assert "seed 1: 100.0 um^3 (10 of 10)" in line
    # ten members each: the pooled mean is the mean of the means
    assert f"together: {format_figure(sum(means) / len(means))} um^3 over {10 * len(means)} members (se " in line
    text = out.read_text()
    assert "| quantity | " + " | ".join(f"30 deg, seed {k}" for k in range(1, len(means) + 1)) + " |" in text


def test_a_json_that_is_neither_is_refused_by_name(tmp_path, capsys):
    bad = tmp_path / "list.json"
    bad.write_text("[1, 2]")
    assert cli(["report", "overview", str(bad), "-o", str(tmp_path / "v.md")]) != 0
    assert "list.json: not an erosim report" in capsys.readouterr().err
    old = tmp_path / "old_record.json"
    old.write_text(json.dumps({"alpha_deg": 90.0, "members": 3}))      # a record without member figures
    assert cli(["report", "overview", str(old), "-o", str(tmp_path / "v.md")]) != 0
    assert "old_record.json: neither an erosim validate report" in capsys.readouterr().err


def test_the_tumbling_of_a_sample_part_way_is_shown_without_a_verdict(tmp_path, cases):
    """7 of 10 forward, the 10 done of 20 planned: P = 0.0062 as above, but no verdict until the
    other ten are in."""
    path = tmp_path / "s30.json"
    path.write_text(json.dumps(_record(30.0, 7, 10, planned=20)))
    out = tmp_path / "v.md"
    assert cli(["report", "overview", str(path), "--cases", str(cases), "-o", str(out)]) == 0
    line = next(x for x in out.read_text().splitlines() if x.startswith("| sample at 30 deg: tumbling forward |"))
    assert "7 of 10, 70 % (P = 0.0062; 10 of 20 members done, judged when all are)" in line
    assert line.endswith("| 96 % | - |")


def test_the_tumbling_of_the_samples_of_one_angle_is_set_against_depth_together(tmp_path, cases):
    """Seed 1: 7 of 10 forward, seed 2: 9 of 10, the backward ones 1 um deep, the forward 5 um:
    0 of 4 forward under 5 um, 16 of 16 at 5-10 um.  Seed 2's members turned 2 deg (backward)
    and 6 deg forward (-6: negative is forward), seed 1's no figure; seed 2's backward one struck twice."""
    one, two = _record(30.0, 7, 10, seed=1), _record(30.0, 9, 10, seed=2)
    for row in two["member_figures"].values():
        backward = row["tumbling"] == "backward"
        row.update(rotation_during_impact_deg=2.0 if backward else -6.0, contact_episodes=2 if backward else 1)
    paths = [tmp_path / "s1.json", tmp_path / "s2.json"]
    for path, rec in zip(paths, (one, two)):
        path.write_text(json.dumps(rec))
    out = tmp_path / "v.md"
    assert cli(["report", "overview", *map(str, paths), "--cases", str(cases), "-o", str(out)]) == 0
    assert ("Tumbling at 30 deg over the 2 samples (20 members, 10 um spacing), forward against crater depth: "
            "under 5 um: 0 of 4 (0 %); 5-10 um: 16 of 16 (100 %); 10 um or deeper: 0 of 0.  Median turn during "
            "the impact, in the sense tumbled: 2.0 deg backward, 6.0 deg forward; more than one contact episode: "
            "1 of 1 backward, 0 of 9 forward.") in out.read_text()


def test_the_ratio_estimate_takes_out_the_luck_of_the_masses_drawn(tmp_path, cases):
    """Craters of exactly 1000 um^3 per ug of particle: seeds whose particles weigh 4-6, 5-7 and 3-5 ug
    (means 5, 6 and 4) have mean craters of 5000, 6000 and 4000 um^3, 50 % apart (not met), but one
    ratio estimate, 1000 um^3/ug x the powder's 4.948 ug, so 0.0 % apart (met); the mass rows read
    +1.1, +21.3 and -19.2 % against the powder's, and the correlation is 1.00."""
    from erosim.analysis.validation_overview import powder_mean_mass_kg

    powder = powder_mean_mass_kg()
    assert powder == pytest.approx(3800.0 * 29591.0 * 44.0e-18, rel=1e-12)
    paths = []
    for seed, masses_ug in enumerate(([4, 4, 6, 6], [5, 5, 7, 7], [3, 3, 5, 5]), start=1):
        rec = _record(90.0, 4, 4, seed=seed, crater_mean=1000.0 * sum(masses_ug) / 4)
        for row, m in zip(rec["member_figures"].values(), masses_ug):
            row.update(erodent_mass_kg=m * 1e-9, crater_volume_um3=1000.0 * m)
        paths.append(tmp_path / f"s{seed}.json")
        paths[-1].write_text(json.dumps(rec))
    out = tmp_path / "v.md"
    assert cli(["report", "overview", *map(str, paths), "--cases", str(cases), "-o", str(out)]) == 0
    lines = out.read_text().splitlines()
    plain = next(x for x in lines if x.startswith("| 3 samples at 90 deg: mean crater volumes agree |"))
    ratio = next(x for x in lines if x.startswith("| 3 samples at 90 deg: mean crater volumes agree, each per unit"))
    assert "spread 50.0 %" in plain and plain.endswith("| not met |")
    estimate = format_figure(1000.0 * powder * 1e9)
    assert f"seed 1: {estimate} um^3 (se 0.0 %; its particles +1.1 % on the powder's mean mass)" in ratio
    assert "seed 2:" in ratio and "+21.3 % on the powder's" in ratio and "-19.2 % on the powder's" in ratio
    assert "spread 0.0 %; 3 samples of 4 within 6 % in 100 % of draws (bootstrap of the 12 members" in ratio
    assert ratio.endswith("| met |")
    mass_row = next(x for x in lines if x.startswith("| mean particle mass (ug), against the powder's |"))
    assert mass_row.endswith("| 5.00 (+1.1 %) | 6.00 (+21.3 %) | 4.00 (-19.2 %) |")
    assert "correlation over the samples' members: 1.00 at 90 deg (12 members; the mass accounts for 100 %" in out.read_text()


def test_records_without_masses_get_no_ratio_figures(tmp_path, cases):
    """Hand-built records with no member masses (as _record builds them): the cells read '-' and the
    ratio goal has no verdict."""
    paths = []
    for seed in (1, 2, 3):
        paths.append(tmp_path / f"s{seed}.json")
        paths[-1].write_text(json.dumps(_record(90.0, 4, 4, seed=seed)))
    out = tmp_path / "v.md"
    assert cli(["report", "overview", *map(str, paths), "--cases", str(cases), "-o", str(out)]) == 0
    lines = out.read_text().splitlines()
    ratio = next(x for x in lines if x.startswith("| 3 samples at 90 deg: mean crater volumes agree, each per unit"))
    assert ratio.endswith("| - | - | - |")
    assert next(x for x in lines if x.startswith("| mean particle mass")).endswith("| - | - | - |")
