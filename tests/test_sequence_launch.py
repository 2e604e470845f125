"""Where the members of a 2D launch group start (spec.sequence): one by one as before, together
each clear of those before it, and a group time too short for the last to arrive refused."""

import math

import numpy as np
import pytest
from pydantic import ValidationError

from erosim.spec.rhomboid import RhomboidImpact
from erosim.spec.sequence import SequenceImpacts


def _single(alpha=30.0):
    return RhomboidImpact(speed_mps=45.0, alpha_deg=alpha, theta_deg=10.0, spacing_m=60e-6)


def _starts(spec):
    out = []
    for line in spec.erodent_file().splitlines():
        if line.strip().startswith("position"):
            out.append([float(v) for v in line.split()[1:3]])
    return np.array(out)


def test_single_erodent_groups_start_at_their_places():
    spec = SequenceImpacts(single=_single(), n_erodents=5, group_size=1, impact_width_m=3e-3, seed=7)
    assert not spec.setbacks_m().any()
    # the lowest vertex gap() above the surface: the square's half diagonal projected, at theta 10
    low = 0.5 * spec.single.long_diagonal_m * abs(math.sin(math.radians(10.0 - 90.0)))
    assert _starts(spec)[:, 1] == pytest.approx(low + spec.gap(), rel=1e-12)


@pytest.mark.parametrize("alpha", [90.0, 30.0])
def test_members_launched_together_start_clear_of_each_other(alpha):
    """Three 4.75 mm squares at once over a 3 mm impact width would start inside each other: each
    later member goes back along the flight path until its bounding circle (radius h / 2)
    clears the earlier members' by one spacing, and no further (0.1 um nearer and one would
    not); they still fly onto their impact points, and the automatic group time covers the
    longest setback."""
    spec = SequenceImpacts(single=_single(alpha), n_erodents=6, group_size=3, impact_width_m=3e-3, seed=7)
    starts, back = _starts(spec), spec.setbacks_m()
    h, dx = spec.single.long_diagonal_m, spec.single.spacing_m
    u = np.array([math.cos(math.radians(alpha)), -math.sin(math.radians(alpha))])
    for group in ([0, 1, 2], [3, 4, 5]):
        assert back[group[0]] == 0.0
        for j in group[1:]:
            assert back[j] > 0.0
            gaps = [np.linalg.norm(starts[j] - starts[i]) - h for i in group if i < j]
            assert min(gaps) >= dx * (1 - 1e-9)
            nearer = starts[j] + 0.1e-6 * u
            assert min(np.linalg.norm(nearer - starts[i]) - h for i in group if i < j) < dx
    # each start is its place (the one-by-one start) moved back along u
    alone = _starts(SequenceImpacts(single=_single(alpha), n_erodents=6, group_size=1, impact_width_m=3e-3, seed=7))
    assert starts == pytest.approx(alone - back[:, None] * u, abs=1e-12)
    vn = spec.single.speed_mps * math.sin(math.radians(alpha))
    assert spec.group_time() == pytest.approx(2 * (spec.gap() + h) / vn + back.max() / spec.single.speed_mps)


def test_a_group_time_too_short_for_the_last_member_is_refused():
    with pytest.raises(ValidationError, match=r"sequence.group_time_us = 30 us\): erodent \d+ only reaches the target after 1\d\d\.?\d* us"):
        SequenceImpacts(single=_single(90.0), n_erodents=6, group_size=2, impact_width_m=3e-3, seed=7,
                        group_time_s=30e-6)
    SequenceImpacts(single=_single(90.0), n_erodents=6, group_size=2, impact_width_m=3e-3, seed=7,
                    group_time_s=150e-6)


def test_a_group_is_activated_when_the_one_before_has_left(tmp_path):
    """activation after_previous: group 1 ends the moment erodent 1 has struck and left (out of
    contact, rising, lowest vertex above the start height), before its time limit; erodent 2
    starts then, or as soon after as erodent 1, rising through its start place, is clear of it;
    not on a clock.  group_times.txt records the counts."""
    from erosim.analysis.erodents import COL, outline_at, read_trajectories, run_erodent_shapes, trajectory_files
    from erosim.workflow import sequence

    single = RhomboidImpact(long_diagonal_m=1.0e-3, speed_mps=60.0, alpha_deg=60.0, theta_deg=0.0, spacing_m=80e-6,
                            viscosity_alpha=0.0, viscosity_beta=0.0)
    spec = SequenceImpacts(single=single, n_erodents=2, group_size=1, impact_width_m=1.0e-3, seed=5)
    sequence.prepare(spec, tmp_path)
    sequence.run(tmp_path)
    assert sequence.completed_groups(tmp_path) == 2
    traj = read_trajectories(trajectory_files(tmp_path))
    shapes = run_erodent_shapes(tmp_path)
    first, second = traj[1], traj[2]
    ends = sequence.group_ends(tmp_path)
    t_left = ends[1].time_s
    assert t_left < spec.group_time()                     # the clock would have waited for group_time
    assert (ends[1].activated, ends[1].left) == (1, 1) and (ends[2].activated, ends[2].left) == (2, 2)
    assert not sequence.cut_at_time_limit(tmp_path, spec)
    # erodent 1 when group 1 ended: it struck the target before, is out of contact and rising,
    # and its lowest vertex is above the height it started at
    assert (first[first[:, COL["time"]] < t_left][:, COL["contacts"]] > 0).any()
    at = first[np.isclose(first[:, COL["time"]], t_left, rtol=1e-9)][0]
    assert at[COL["contacts"]] == 0 and at[COL["vy"]] > 0.0
    assert outline_at(shapes[1], first, t_left)[:, 1].min() > spec.gap()
    # erodent 2 waited until then at least, and starts clear of erodent 1
    active = second[second[:, COL["active"]] > 0.5]
    t2 = active[0, COL["time"]]
    assert t2 >= t_left * (1 - 1e-9)
    assert second[second[:, COL["time"]] < t_left][:, COL["active"]].max() < 0.5
    a, b = outline_at(shapes[1], first, t2), outline_at(shapes[2], second, t2)
    assert _separated(a, b)


def _separated(a, b):
    """Two convex outlines (k, 2) are apart: some edge normal of either separates them."""
    for poly in (a, b):
        for i in range(len(poly)):
            edge = poly[(i + 1) % len(poly)] - poly[i]
            n = np.array([-edge[1], edge[0]])
            pa, pb = a @ n, b @ n
            if pa.max() < pb.min() or pb.max() < pa.min():
                return True
    return False


def test_group_records_say_what_was_cut(tmp_path):
    """group_times.txt as the 2D input writes it, by hand: group 1 ended when its erodent left
    (20 us), groups 2 and 3 at their limits with an erodent still in contact: groups 2 and 3
    cut.  A 3D-style two-word line records no cut; a run on the clock has no time-limit cuts."""
    from erosim.workflow import sequence

    spec = SequenceImpacts(single=_single(90.0), n_erodents=3, group_size=1, impact_width_m=3e-3, seed=7)
    t = spec.group_time()
    sequence.prepare(spec, tmp_path)
    (tmp_path / "group_times.txt").write_text(f"1 2e-05 1 1\n2 {2 * t!r} 2 1\n3 {3 * t!r} 2 1\n")
    assert sequence.cut_at_time_limit(tmp_path, spec) == [2, 3]
    # group 2's erodent activated in the step group 1's left: group 1 is not cut
    (tmp_path / "group_times.txt").write_text(f"1 2e-05 2 1\n2 {2 * t!r} 2 1\n3 {3 * t!r} 2 1\n")
    assert sequence.cut_at_time_limit(tmp_path, spec) == [2, 3]
    assert sequence.group_windows(tmp_path, spec, 3) == [(0.0, 2e-05), (2e-05, 2 * t), (2 * t, 3 * t)]
    (tmp_path / "group_times.txt").write_text("1 2e-05\n")
    assert sequence.cut_at_time_limit(tmp_path, spec) == []
    clock = spec.model_copy(update={"activation": "clock"})
    (tmp_path / "group_times.txt").write_text(f"1 {t!r} 1 0\n")
    assert sequence.cut_at_time_limit(tmp_path, clock) == []


def test_a_run_written_before_the_activation_setting_resumes_on_the_clock(tmp_path):
    import json

    from erosim.workflow import sequence

    spec = SequenceImpacts(single=_single(), n_erodents=2, group_size=1, impact_width_m=3e-3, seed=7)
    sequence.prepare(spec, tmp_path)
    assert sequence.load_spec(tmp_path).activation == "after_previous"
    data = json.loads((tmp_path / "scene.json").read_text())
    del data["activation"]
    (tmp_path / "scene.json").write_text(json.dumps(data))
    old = sequence.load_spec(tmp_path)
    assert old.activation == "clock" and old.template_values(1)["EARLY_END"] == 0


def test_a_group_whose_predecessor_does_not_leave_in_time_stops_the_sequence(tmp_path, capsys):
    """Group time 8 us: erodent 1 (which leaves after about 13-21 us) is cut at 8 us, and group 2
    waits the limit, 8 us more, without erodent 1 leaving: the sequence stops there, cleanly,
    with group 1 kept, the stop in held_back.txt, and the analysis naming erodent 2 as never
    launched."""
    from erosim.workflow import sequence
    from erosim.workflow.sequence_analysis import analyze

    single = RhomboidImpact(long_diagonal_m=1.0e-3, speed_mps=60.0, alpha_deg=60.0, theta_deg=0.0, spacing_m=80e-6,
                            viscosity_alpha=0.0, viscosity_beta=0.0)
    spec = SequenceImpacts(single=single, n_erodents=2, group_size=1, impact_width_m=1.0e-3, seed=5, group_time_s=8e-6)
    sequence.prepare(spec, tmp_path)
    sequence.run(tmp_path)
    assert sequence.completed_groups(tmp_path) == 1
    assert sequence.cut_at_time_limit(tmp_path, spec) == [1]
    stop = sequence.held_back(tmp_path)
    assert (stop.group, stop.activated, stop.left) == (2, 1, 0)
    assert stop.time_s == pytest.approx(sequence.group_ends(tmp_path)[1].time_s + 8e-6, abs=30 * 1e-8)
    summary = analyze(tmp_path, make_plots=False)["summary"]
    assert summary["erodents_not_launched"] == [2] and summary["held_back_group"] == 2
    assert summary["erodents_launched"] == 1
    # the stability matrix counts the same, so such a run is not "ok" there
    from erosim.stability.run import launch_record

    assert launch_record(tmp_path) == {"erodents_launched": 1, "groups_cut_at_time_limit": [1],
                                       "held_back_group": 2}
    from erosim.cli.run import _held_back_warning

    assert _held_back_warning(tmp_path, spec.group_time(), "erodents", "sequence")
    said = capsys.readouterr().err
    assert "stopped before launch group 2" in said and "only 0 of the 1 erodents" in said
    assert "sequence.group_time_us" in said
