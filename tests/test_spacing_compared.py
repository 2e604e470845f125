"""`erosim report spacing`: the members two hand-built records of one sample share, at 10 and 5 um,
side by side, with counts and medians that can be worked out by hand."""

import json
import re

import pytest

from erosim.analysis.spacing_compared import compare, coarse_and_fine
from erosim.cli import main as cli


def _record(spacing_um, members, seed=3):
    """members: {id: (depth, crater volume, tumbling)}; particle k + 1 of mass (k + 1) ng."""
    return {"scene": f"s{spacing_um:g}", "seed": seed, "alpha_deg": 30.0, "members_planned": 5,
            "spacing_um": spacing_um,
            "member_figures": {str(k): {"particle_id": k + 1, "erodent_mass_kg": 1e-12 * (k + 1), "depth_um": d,
                                        "crater_volume_um3": v, "lip_um": 1.0, "rebound_speed_mps": 80.0,
                                        "tumbling": t, "rotation_during_impact_deg": -5.0 if t == "forward" else 2.0,
                                        "contact_episodes": 1}
                               for k, (d, v, t) in members.items()}}


COARSE = _record(10.0, {0: (9.0, 90.0, "forward"), 1: (1.0, 0.0, "backward"), 2: (2.0, 20.0, "backward"),
                        3: (4.0, 40.0, "forward")})
FINE = _record(5.0, {1: (2.0, 10.0, "forward"), 2: (2.0, 30.0, "backward"), 3: (2.0, 20.0, "forward"),
                     4: (3.0, 30.0, "forward")})


def _write(tmp_path, name, rec):
    path = tmp_path / name
    path.write_text(json.dumps(rec))
    return path


def test_the_shared_members_senses_and_medians_count_by_hand():
    """Members 1-3 are in both: of the two backward at 10 um one turns forward at 5 um, the forward
    one stays; depth ratios 2, 1, 0.5 (median 1); the crater volume of member 1 is zero at 10 um,
    so its ratio is left out: 1.5 and 0.5 (median 1.0, of 2)."""
    cmp = compare(COARSE, FINE)
    assert [r["member"] for r in cmp["members"]] == [1, 2, 3]
    assert cmp["tumbling_moved"]["backward"] == {"forward": 1, "backward": 1, "none": 0}
    assert cmp["tumbling_moved"]["forward"] == {"forward": 1, "backward": 0, "none": 0}
    assert cmp["median_ratio_fine_over_coarse"]["depth_um"] == {"median": pytest.approx(1.0), "n": 3}
    assert cmp["median_ratio_fine_over_coarse"]["crater_volume_um3"] == {"median": pytest.approx(1.0), "n": 2}


def test_the_order_of_the_records_does_not_matter(tmp_path):
    """Given fine first, the coarse record is still the 10 um one, and the page says so."""
    out = tmp_path / "cmp.md"
    assert cli(["report", "spacing", str(_write(tmp_path, "fine.json", FINE)),
                str(_write(tmp_path, "coarse.json", COARSE)), "-o", str(out)]) == 0
    text = out.read_text()
    assert "of the 2 backward at 10 um, 1 stay backward at 5 um (1 forward)" in text
    assert "| 1 | 2 | 1.0 / 2.0 |" in text
    saved = json.loads(out.with_suffix(".json").read_text())
    assert saved["records"] == {"coarse": "coarse.json", "fine": "fine.json"}
    assert saved["spacing_um"] == {"coarse": 10.0, "fine": 5.0}


@pytest.mark.parametrize("change, message", [
    (lambda r: r.update(seed=4), "seed = 4"),
    (lambda r: r.update(spacing_um=10.0), "both records are at spacing 10.0 um on 10 um targets"),
    (lambda r: r["member_figures"]["2"].update(particle_id=9), "member 2: particle 3 at 10 um, 9 at 5 um"),
    (lambda r: r["member_figures"]["3"].update(erodent_mass_kg=5e-12), "member 3: erodent mass"),
    (lambda r: r.update(member_figures={"4": r["member_figures"]["4"]}), "no member is done in both records"),
])
def test_records_of_other_samples_are_refused_by_name(change, message):
    fine = json.loads(json.dumps(FINE))
    change(fine)
    with pytest.raises(ValueError, match=message):
        compare(*coarse_and_fine(COARSE, fine))


def test_a_file_that_is_not_a_sample_record_is_named_and_nothing_is_written(tmp_path, capsys):
    path = _write(tmp_path, "validate.json", {"rows": []})
    out = tmp_path / "o.md"
    assert cli(["report", "spacing", str(path), str(_write(tmp_path, "c.json", COARSE)), "-o", str(out)]) != 0
    assert "validate.json: not a sample record" in capsys.readouterr().err
    assert not out.exists()


def _seed(rec, seed):
    return {**json.loads(json.dumps(rec)), "seed": seed}


def test_several_samples_are_taken_together_with_an_exact_interval(tmp_path):
    """Seeds 3 and 4, each the pair above: of the 4 backward at 10 um, 2 turn forward (50 %; exact
    binomial 95 % interval for 2 of 4: 6.8-93.2 %), the 2 forward stay; each seed keeps its own
    table; depth ratios 2, 1, 0.5 twice (median 1.0, of 6)."""
    from scipy.stats import binomtest

    paths = [_write(tmp_path, f"{name}{seed}.json", _seed(rec, seed))
             for seed in (3, 4) for name, rec in (("coarse", COARSE), ("fine", FINE))]
    out = tmp_path / "pooled.md"
    assert cli(["report", "spacing", *map(str, paths), "-o", str(out)]) == 0
    text = out.read_text()
    ci = binomtest(2, 4).proportion_ci(method="exact")
    assert f"{100 * ci.low:.0f}-{100 * ci.high:.0f} %" == "7-93 %"
    assert ("- Tumbling (intervals: exact binomial): of the 2 forward at 10 um, 2 stay forward at 5 um; of the 4 "
            "backward at 10 um, 2 stay backward at 5 um (2 forward; 50 % changed, 95 % interval 7-93 %).") in text
    assert "- Members: 6 (seed 3: 3, seed 4: 3)." in text
    assert "## Seed 3" in text and "## Seed 4" in text
    assert text.count("of the 2 backward at 10 um, 1 stay backward at 5 um (1 forward)") == 2
    saved = json.loads(out.with_suffix(".json").read_text())
    assert saved["pooled"]["sense_changed"]["backward"] == {"members": 4, "changed": 2,
                                                            "interval_95": [pytest.approx(ci.low), pytest.approx(ci.high)]}
    assert saved["pooled"]["median_ratio_fine_over_coarse"]["depth_um"] == {"median": pytest.approx(1.0), "n": 6}
    assert [c["seed"] for c in saved["samples"]] == [3, 4]


@pytest.mark.parametrize("second, message", [
    (lambda: (_seed(COARSE, 3), _seed(FINE, 3)), r"seeds \[3, 3\]: each pair of records must be another sample"),
    (lambda: (_seed(COARSE, 4), {**_seed(FINE, 4), "spacing_um": 2.5}),
     "seed 4: 10 / 2.5 um at 30 deg, seed 3: 10 / 5 um at 30 deg; pooled samples share both targets"),
])
def test_pooled_pairs_of_one_seed_or_other_spacings_are_refused(tmp_path, capsys, second, message):
    c2, f2 = second()
    paths = [_write(tmp_path, "c3.json", COARSE), _write(tmp_path, "f3.json", FINE),
             _write(tmp_path, "c4.json", c2), _write(tmp_path, "f4.json", f2)]
    out = tmp_path / "pooled.md"
    assert cli(["report", "spacing", *map(str, paths), "-o", str(out)]) != 0
    assert re.search(message, capsys.readouterr().err)
    assert not out.exists()


def test_an_odd_number_of_records_is_refused(tmp_path, capsys):
    paths = [_write(tmp_path, n, r) for n, r in (("c.json", COARSE), ("f.json", FINE), ("c4.json", _seed(COARSE, 4)))]
    assert cli(["report", "spacing", *map(str, paths), "-o", str(tmp_path / "o.md")]) != 0
    assert "pairs of them (COARSE FINE COARSE FINE ...) for several samples (got 3)" in capsys.readouterr().err


def test_a_graded_and_a_uniform_record_at_one_spacing_compare_graded_first(tmp_path):
    """The same members at 5 um on a graded target (coarse_factor 2) and on the uniform one: the
    graded record is the "coarse" side whichever comes first, and the page names both targets;
    two records on equal targets are refused."""
    graded = {**FINE, "coarse_factor": 2, "scene": "s5g"}
    older = {k: v for k, v in FINE.items() if k != "coarse_factor"}       # a record from before grading
    assert coarse_and_fine(older, graded) == (graded, older)
    cmp = compare(graded, older)
    assert cmp["targets"] == {"coarse": "5 um graded", "fine": "5 um"}
    assert cmp["coarse_factor"] == {"coarse": 2, "fine": 1}
    assert cmp["median_ratio_fine_over_coarse"]["depth_um"] == {"median": pytest.approx(1.0), "n": 4}
    out = tmp_path / "graded.md"
    assert cli(["report", "spacing", str(_write(tmp_path, "u.json", older)), str(_write(tmp_path, "g.json", graded)),
                "-o", str(out)]) == 0
    text = out.read_text()
    assert "# The same impacts at 5 um graded / 5 um" in text
    assert "`g.json` at 5 um graded and `u.json` at 5 um" in text
    assert "- Median of 5 um over 5 um graded, member by member: crater depth 1.00 (of 4)" in text
    with pytest.raises(ValueError, match="both records are at spacing 5.0 um on 5 um graded targets"):
        coarse_and_fine(graded, {**graded, "scene": "other"})
