"""`erosim report sample`: the record of a sample of isolated impacts from a hand-built sample_3d
ensemble directory whose figures can be counted by hand."""

import json

import pytest

from erosim.cli import main as cli

SCENE = {"scene": {"name": "tiny_sample"}, "target": {"spacing_um": 10.0},
         "sample": {"alpha_deg": 30.0, "seed": 7}}


def _ensemble(tmp_path, depths, alpha_deg=30.0):
    """One planned member per depth; those given a depth are done (None: not run)."""
    d = tmp_path / "ens"
    d.mkdir(parents=True)
    members = [{"member": k, "kind": "isolated_3d", "variations": {}} for k in range(len(depths))]
    scene = {**SCENE, "sample": {**SCENE["sample"], "alpha_deg": alpha_deg}}
    (d / "plan.json").write_text(json.dumps({"kind": "sample_3d", "scene": scene, "members": members}))
    for k, depth in enumerate(depths):
        m = d / f"member-{k:04d}"
        m.mkdir()
        if depth is not None:
            (m / "summary.json").write_text(json.dumps({
                "depth_um": depth, "crater_volume_um3": 100.0 * depth, "pileup_volume_um3": 10.0,
                "lip_um": 1.0, "rebound_speed_mps": 50.0, "tumbling": "forward" if k else "backward",
                "removed_particles": 0, "particles": 1000 * (k + 1), "wall_seconds": 10.0 * (k + 1),
                "particle_id": k + 1}))
    return d


def test_the_record_keeps_each_members_figures_and_its_particles_pieces(tmp_path, capsys):
    """Particles 1-4, the second and fourth of two pieces: members 0, 1 and 3 done (depths 2, 4
    and 40): the figures of each, with its pieces, and the depth means by pieces, 2 and 22 um."""
    d = _ensemble(tmp_path, [2.0, 4.0, None, 40.0])
    (d / "sample.json").write_text(json.dumps({"particles": [
        {"id": k + 1, "pieces": [{}] * (2 if k % 2 else 1)} for k in range(4)]}))
    out = tmp_path / "s.md"
    assert cli(["report", "sample", str(d), "-o", str(out)]) == 0
    rows = json.loads(out.with_suffix(".json").read_text())["member_figures"]
    assert sorted(rows) == ["0", "1", "3"]
    assert rows["3"]["depth_um"] == 40.0 and rows["3"]["pieces"] == 2 and rows["0"]["pieces"] == 1
    assert rows["1"]["crater_volume_um3"] == 400.0 and rows["1"]["tumbling"] == "forward"
    assert ("1 piece: 1 members, depth mean 2.0 um; 2 pieces: 2 members, depth mean 22.0 um"
            in out.read_text())


def test_a_sample_part_way_is_recorded_with_its_counts_and_keeps_its_notes(tmp_path, capsys):
    d = _ensemble(tmp_path, [2.0, 4.0, None, 40.0, 10.0, None])
    (d / "results.json").write_text(json.dumps({"2": {"variations": {}, "error": "LAMMPS failed in member-0002: "
                                                      "ERROR: energy growth (src/fix.cpp:1)"}}))
    out = tmp_path / "docs" / "s.md"
    out.parent.mkdir()
    notes = tmp_path / "notes.md"
    notes.write_text("- a note\n")
    assert cli(["report", "sample", str(d), "-o", str(out), "--notes", str(notes)]) == 0
    text = out.read_text()
    figures = json.loads(out.with_suffix(".json").read_text())
    # four of six done, one stopped, one not run; depths 2, 4, 40, 10: mean 14, median 7; one
    # below 3 um, one above 37 um
    assert "4 of 6 members done" in text
    assert figures["failed_members"] == {"2": "LAMMPS failed in member-0002: ERROR: energy growth"}
    assert figures["members_not_run"] == 1 and "Stopped with a diagnostic: 1 member (2;" in text
    # member 5 is the one left to run (member 2 stopped: running it again would stop again)
    assert figures["members_not_run_ids"] == [5]
    assert "1 member not run yet (5)" in text and "`erosim run SCENE --members 5` runs them" in text
    assert "`erosim report sample NEWDIR -o s.md --join s.json` adds them" in text
    assert figures["depth_um"]["mean"] == 14.0 and figures["depth_um"]["median"] == 7.0
    assert figures["below_measured_range"] == 1 and figures["above_measured_range"] == 1
    assert figures["member_ids"] == [0, 1, 3, 4]
    assert "75 % forward, 25 % backward" in text and "about 96 % forward" in text
    assert figures["wall_seconds_per_member"]["total"] == 10.0 + 20.0 + 40.0 + 50.0
    assert out.with_suffix(".png").is_file() and "- a note" in text
    # regenerated without --notes: the notes stay
    assert cli(["report", "sample", str(d), "-o", str(out)]) == 0
    assert "- a note" in out.read_text()


def test_not_a_sample_ensemble_is_refused(tmp_path, capsys):
    d = tmp_path / "ens"
    d.mkdir()
    (d / "plan.json").write_text(json.dumps({"members": []}))
    assert cli(["report", "sample", str(d), "-o", str(tmp_path / "s.md")]) == 2
    assert "not a sample_3d ensemble" in capsys.readouterr().err
    assert cli(["report", "sample", str(tmp_path), "-o", str(tmp_path / "s.md")]) == 2
    assert "no plan.json" in capsys.readouterr().err


def test_records_of_two_shares_of_one_sample_join_and_another_sample_is_refused(tmp_path, capsys):
    """Share A ran members 0 and 1 (depths 2, 4), share B members 2 and 3 (6, 40) in another
    directory that is gone once its record is written: B's record joined to A gives the four
    members, depth mean 13; a record of another seed is refused."""
    a = _ensemble(tmp_path / "a", [2.0, 4.0, None, None])
    b = _ensemble(tmp_path / "b", [None, None, 6.0, 40.0])
    rec_b = tmp_path / "b.md"
    assert cli(["report", "sample", str(b), "-o", str(rec_b)]) == 0
    assert "2 members not run yet (0-1)" in rec_b.read_text() and "--members 0-1`" in rec_b.read_text()
    import shutil
    shutil.rmtree(b)
    out = tmp_path / "all.md"
    assert cli(["report", "sample", str(a), "-o", str(out), "--join", str(rec_b.with_suffix(".json"))]) == 0
    f = json.loads(out.with_suffix(".json").read_text())
    assert f["member_ids"] == [0, 1, 2, 3] and f["members"] == 4 and f["members_joined"] == 2
    assert f["depth_um"]["mean"] == 13.0 and f["members_not_run"] == 0 and f["members_not_run_ids"] == []
    assert "Unfinished" not in out.read_text()
    assert f["wall_seconds_per_member"]["total"] == 10.0 + 20.0 + 30.0 + 40.0
    assert "all 4 members done (2 of them from the joined records)" in out.read_text()
    # written again over itself: the record joined is named as its own earlier version
    assert cli(["report", "sample", str(a), "-o", str(out), "--join", str(out.with_suffix(".json"))]) == 0
    assert json.loads(out.with_suffix(".json").read_text())["member_ids"] == [0, 1, 2, 3]
    assert "`all.json` was this record's earlier version, its members joined." in out.read_text()
    other = json.loads(rec_b.with_suffix(".json").read_text())
    other["seed"] = 8
    (tmp_path / "other.json").write_text(json.dumps(other))
    assert cli(["report", "sample", str(a), "-o", str(out), "--join", str(tmp_path / "other.json")]) == 2
    assert "seed = 8, this sample's is 7" in capsys.readouterr().err
    # a share on a graded target is another model of the sample; a record from before the
    # grading was kept (no coarse_factor) is a uniform one and joins
    graded = {**json.loads(rec_b.with_suffix(".json").read_text()), "coarse_factor": 2, "fine_depth_scales": 3.0}
    (tmp_path / "graded.json").write_text(json.dumps(graded))
    assert cli(["report", "sample", str(a), "-o", str(out), "--join", str(tmp_path / "graded.json")]) == 2
    assert "coarse_factor = 2, this sample's is 1" in capsys.readouterr().err
    older = {k: v for k, v in graded.items() if k not in ("coarse_factor", "fine_depth_scales")}
    (tmp_path / "older.json").write_text(json.dumps(older))
    assert cli(["report", "sample", str(a), "-o", str(out), "--join", str(tmp_path / "older.json")]) == 0


def test_the_record_says_how_well_its_means_are_known(tmp_path, capsys):
    """Three members with equal craters (500 um^3): no standard error, three samples of three
    agree exactly, and one member a sample would do.  Depths 2 and 4 (volumes 200 and 400):
    standard error 1 / 3 of the mean, 33.3 %."""
    d = _ensemble(tmp_path, [5.0, 5.0, 5.0])
    out = tmp_path / "s.md"
    assert cli(["report", "sample", str(d), "-o", str(out)]) == 0
    figures = json.loads(out.with_suffix(".json").read_text())
    assert figures["crater_volume_um3"]["se_percent"] == 0.0
    spread = figures["sampling_crater_volume"]
    assert spread["samples"] == 3 and spread["size"] == 3 and spread["tolerance_percent"] == 6.0
    assert spread["median_spread_percent"] == 0.0 and spread["fraction_within_tolerance"] == 1.0
    assert "within 0.0 % of one another half the time, and within 6 % in 100.0 % of draws" in out.read_text()
    d2 = _ensemble(tmp_path / "two", [2.0, 4.0])
    assert cli(["report", "sample", str(d2), "-o", str(out)]) == 0
    figures = json.loads(out.with_suffix(".json").read_text())
    # sd sqrt(2) * 100 over root 2, of a mean of 300
    assert figures["crater_volume_um3"]["se_percent"] == pytest.approx(100 / 3)
    assert "| crater volume (um^3) | 300.0 | 141.4 | 33.3 % |" in out.read_text()


def test_depths_are_counted_against_the_spacing_and_tumbling_within_the_measured_range(tmp_path, capsys):
    """Depths 2 (member 0, backward), 5, 9.9, 10 and 40 um at 10 um spacing: one under half a
    spacing, two from half to one, two of one or more; in the measured 3-37 um: 5, 9.9 and 10,
    all forward (40 is deeper, 2 shallower)."""
    d = _ensemble(tmp_path, [2.0, 5.0, 9.9, 10.0, 40.0])
    out = tmp_path / "s.md"
    assert cli(["report", "sample", str(d), "-o", str(out)]) == 0
    figures = json.loads(out.with_suffix(".json").read_text())
    assert figures["depth_against_spacing"] == {"spacing_um": 10.0, "under_half": 1, "half_to_one": 2,
                                                "one_or_more": 2}
    assert figures["tumbling_in_measured_range"] == {"members": 3, "forward": 3, "backward": 0, "none": 0}
    text = out.read_text()
    assert "Depth against the spacing (10 um): 1 under half a spacing, 2 from half to one, 2 of one or more." in text
    assert "of the 3 craters in the measured range, 3 forward (100 %), 0 backward, 0 none." in text


@pytest.mark.parametrize("alpha_deg, normal", [(90.0, True), (30.0, False)])
def test_at_normal_incidence_forward_and_backward_are_said_to_be_senses_about_y(tmp_path, alpha_deg, normal):
    """Members 1-3 forward, member 0 backward: 75 % forward either way; at 90 deg the record says
    that with no travel along the surface the two words only name the sense of the turn."""
    out = tmp_path / "s.md"
    assert cli(["report", "sample", str(_ensemble(tmp_path, [5.0, 6.0, 7.0, 8.0], alpha_deg)), "-o", str(out)]) == 0
    line = next(x for x in out.read_text().splitlines() if x.startswith("- Tumbling"))
    assert "75 % forward, 25 % backward, 0 % none" in line
    assert ("only name the sense of the turn about y" in line) is normal


def _tilted_cube_scene(degrees_about_y):
    """A 40 um cube turned about y: at +30 deg its lowest edge lies at x = 20 (cos 30 - sin 30)
    = +7.32 um from the centroid (the rotation is active, lab = R v)."""
    import math

    import numpy as np
    from erosim.samples.geometry import prism
    from erosim.spec.isolated import IsolatedImpact, Piece

    verts, faces = prism(np.array([[0.0, 0.0], [40.0, 0.0], [40.0, 40.0], [0.0, 40.0]]), 40.0)
    half = math.radians(degrees_about_y) / 2
    spec = IsolatedImpact(pieces=[Piece(vertices_um=np.asarray(verts).tolist(), faces=faces)],
                          orientation_quaternion=(math.cos(half), 0.0, math.sin(half), 0.0), speed_mps=100.0,
                          alpha_deg=90.0, spacing_m=5e-6)
    return {"kind": "isolated_3d", **spec.model_dump()}


def test_the_first_contact_is_the_lowest_vertex_and_the_turns_are_counted_against_it(tmp_path):
    from erosim.analysis.sample_report import first_contact_x_um, turn_against_first_contact

    d = tmp_path / "m"
    d.mkdir()
    (d / "scene.json").write_text(json.dumps(_tilted_cube_scene(30.0)))
    assert first_contact_x_um(d) == pytest.approx(20.0 * (3 ** 0.5 / 2 - 0.5), rel=1e-9)
    assert first_contact_x_um(tmp_path) is None                       # no scene.json
    rows = [{"first_contact_x_um": -5.0, "tumbling": "forward"},      # follows
            {"first_contact_x_um": 5.0, "tumbling": "backward"},      # follows
            {"first_contact_x_um": 5.0, "tumbling": "forward"},       # against
            {"first_contact_x_um": -5.0, "tumbling": "none"},         # did not turn
            {"tumbling": "forward"}]                                  # no figure
    assert turn_against_first_contact(rows) == {"members": 3, "following": 2, "lowest_vertex_at_plus_x": 2}


def test_at_normal_incidence_the_record_counts_turns_that_follow_the_first_contact(tmp_path):
    """Member 0 turns backward with its lowest vertex at +x, member 1 forward with it at -x:
    both follow; members 2 and 3 have no scene and are not counted."""
    d = _ensemble(tmp_path, [5.0, 6.0, 7.0, 8.0], 90.0)
    (d / "member-0000" / "scene.json").write_text(json.dumps(_tilted_cube_scene(30.0)))
    (d / "member-0001" / "scene.json").write_text(json.dumps(_tilted_cube_scene(-30.0)))
    out = tmp_path / "s.md"
    assert cli(["report", "sample", str(d), "-o", str(out)]) == 0
    figures = json.loads(out.with_suffix(".json").read_text())
    assert figures["turn_against_first_contact"] == {"members": 2, "following": 2, "lowest_vertex_at_plus_x": 1}
    assert figures["member_figures"]["1"]["first_contact_x_um"] == pytest.approx(-7.3205, rel=1e-4)
    assert "in 2 of the 2 members that turned; 1 lowest vertices lie at +x." in out.read_text()


def _with(d, k, **extra):
    """Member k's summary in ensemble d, with the given figures changed."""
    path = d / f"member-{k:04d}" / "summary.json"
    path.write_text(json.dumps({**json.loads(path.read_text()), **extra}))


def test_tumbling_is_set_against_crater_depth_and_the_two_senses_turns_compared(tmp_path):
    """Six members at 10 um spacing, 30 deg.  Under 5 um: 2 backward, 4 forward; 5-10 um: 6
    backward, 8 forward; 10 um or deeper: 15 forward, 40 none, so 1 forward in each band of 2.
    Backward turns 3 and 5 deg (median 4); forward -6, 8, -10, negative being forward, so 6, -8
    (against its sense) and 10 in their own sense, median 6; more than one contact
    episode: backward 2 and 1 (1 of 2), forward 1 and 3 and one without the count (1 of 2)."""
    d = _ensemble(tmp_path, [2.0, 4.0, 6.0, 8.0, 15.0, 40.0])
    for k, (sense, turn, episodes) in enumerate([("backward", 3.0, 2), ("forward", -6.0, 1), ("backward", 5.0, 1),
                                                 ("forward", 8.0, 3), ("forward", -10.0, None),
                                                 ("none", 0.5, 1)]):
        _with(d, k, tumbling=sense, rotation_during_impact_deg=turn, contact_episodes=episodes)
    out = tmp_path / "s.md"
    assert cli(["report", "sample", str(d), "-o", str(out)]) == 0
    f = json.loads(out.with_suffix(".json").read_text())
    one = {"members": 2, "forward": 1, "backward": 1, "none": 0}
    assert f["tumbling_against_depth"] == {"spacing_um": 10.0, "under_half": one, "half_to_one": one,
                                           "one_or_more": {"members": 2, "forward": 1, "backward": 0, "none": 1}}
    assert f["tumbling_senses_compared"] == {
        "forward": {"members": 3, "median_rotation_during_impact_deg": 6.0, "with_episode_count": 2,
                    "several_contact_episodes": 1},
        "backward": {"members": 2, "median_rotation_during_impact_deg": 4.0, "with_episode_count": 2,
                     "several_contact_episodes": 1}}
    assert ("- Tumbling forward against crater depth: under 5 um: 1 of 2 (50 %); 5-10 um: 1 of 2 (50 %); "
            "10 um or deeper: 1 of 2 (50 %).  Median turn during the impact, in the sense tumbled: 4.0 deg "
            "backward, 6.0 deg forward; more than one contact episode: 1 of 2 backward, 1 of 2 forward.") in out.read_text()


def test_at_normal_incidence_tumbling_is_not_set_against_depth(tmp_path):
    """At 90 deg forward and backward are mirror images: neither figure, nor the line."""
    out = tmp_path / "s.md"
    assert cli(["report", "sample", str(_ensemble(tmp_path, [2.0, 6.0, 15.0], alpha_deg=90.0)), "-o", str(out)]) == 0
    f = json.loads(out.with_suffix(".json").read_text())
    assert f["tumbling_against_depth"] is None and f["tumbling_senses_compared"] is None
    assert "against crater depth" not in out.read_text()
