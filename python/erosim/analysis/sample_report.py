"""A Markdown record of a sample of isolated impacts (a ``sample_3d`` ensemble, finished or not):
the statistics of the members done, beside what the reference study measured and reported
(``data/blasting_conditions.toml [non_overlapping]``), with the distributions figure and a JSON
of the figures beside the Markdown.  ``erosim report sample ENSEMBLE_DIR -o docs/NAME.md``."""

from __future__ import annotations

import json
import tomllib
from pathlib import Path

import numpy as np

from ..atomic import write_text_atomic
from ..number_lists import describe_numbers
from ..spec.rhomboid import DATA
from ..workflow.rundir import write_json_atomic
from ..workflow.sample_impacts import plot_distributions, statistics
from .sampling import spread_of_sample_means

BLASTING_CONDITIONS = DATA / "blasting_conditions.toml"
ROWS = [("crater depth (um)", "depth_um"), ("crater volume (um^3)", "crater_volume_um3"),
        ("pile-up volume (um^3)", "pileup_volume_um3"), ("lip height (um)", "lip_um"),
        ("rebound speed (m/s)", "rebound_speed_mps")]
# The validation issue asks that the reference's independent samples (``samples`` in the data) agree
# in mean crater volume within this fraction.
SAMPLE_AGREEMENT = 0.06
# The fraction of the sample reported tumbling forward at 30 deg (a comment of the data's
# [non_overlapping] table, not one of its keys).
REPORTED_FORWARD_AT_30 = 0.96


def reference(path: Path = BLASTING_CONDITIONS) -> dict:
    """What the reference study measured and reported for isolated impacts of the sample."""
    return tomllib.loads(Path(path).read_text())["non_overlapping"]


def member_summaries(ensemble_dir: Path) -> tuple[dict, list[int], list[dict]]:
    """The plan, and the ids and summaries of the members done (those with a summary.json)."""
    ensemble_dir = Path(ensemble_dir)
    plan_path = ensemble_dir / "plan.json"
    if not plan_path.is_file():
        raise FileNotFoundError(f"{ensemble_dir}: not an ensemble directory (no plan.json)")
    plan = json.loads(plan_path.read_text())
    if plan.get("kind") != "sample_3d":
        raise ValueError(f"{ensemble_dir}: not a sample_3d ensemble (plan kind {plan.get('kind')!r})")
    ids, summaries = [], []
    for m in plan["members"]:
        path = ensemble_dir / f"member-{m['member']:04d}" / "summary.json"
        if path.is_file():
            ids.append(int(m["member"]))
            summaries.append(json.loads(path.read_text()))
    return plan, ids, summaries


def format_figure(v: float) -> str:
    """A figure for a table: thousands spaced, under 1 to three significant digits, else one decimal."""
    if v == 0:
        return "0"
    if abs(v) >= 1000:
        return f"{v:,.0f}".replace(",", " ")
    return f"{v:.3g}" if abs(v) < 1 else f"{v:.1f}"


def _count(n: int) -> str:
    return f"{n:,}".replace(",", " ")


def figures(ensemble_dir: Path, ref: dict | None = None, join: list[Path] | None = None) -> dict:
    """Statistics of the members done, with the counts against the measured depth range and the cost."""
    return _figures(ensemble_dir, *member_summaries(ensemble_dir), ref, join)


def is_normal_incidence(alpha_deg: float) -> bool:
    """True at 90 deg, where a particle has no direction of travel along the surface, so that
    forward and backward tumbling are only senses about the y axis, not physics."""
    return abs(float(alpha_deg) - 90.0) < 1e-9


def is_complete(figures: dict) -> bool:
    """Whether a sample's figures (or record) cover every member its plan holds."""
    return figures["members"] == figures["members_planned"]


def member_rows(record: dict) -> list[dict]:
    """A record's (or figures') member figures, in member order."""
    return [record["member_figures"][str(k)] for k in record["member_ids"]]


def tumbling_in_range(summaries: list[dict], low: float, high: float) -> dict:
    """How the members whose craters lie in the measured depth range tumbled: the sense the
    measurement could have seen, since a crater shallower than ``low`` was not among those measured."""
    inside = [s for s in summaries if low <= s["depth_um"] <= high]
    return {"members": len(inside), **{sense: sum(s.get("tumbling") == sense for s in inside)
                                       for sense in ("forward", "backward", "none")}}


def depth_against_spacing(depths: np.ndarray, spacing_um: float) -> dict:
    """Crater depths counted under half a particle spacing, from half to one, and one or more: the
    height map sees a top-layer particle displaced within its column, or the layer under it once
    it has left, so depths between half a spacing and one are where the map resolves least."""
    depths = np.asarray(depths, dtype=float)
    half, one = 0.5 * spacing_um, spacing_um
    return {"spacing_um": spacing_um, "under_half": int((depths < half).sum()),
            "half_to_one": int(((depths >= half) & (depths < one)).sum()), "one_or_more": int((depths >= one).sum())}


DEPTH_BANDS = ("under_half", "half_to_one", "one_or_more")
SENSES = ("forward", "backward", "none")


def depth_band(depth_um: float, spacing_um: float) -> str:
    """Which of DEPTH_BANDS a crater depth falls in (the bands of depth_against_spacing)."""
    if depth_um < 0.5 * spacing_um:
        return "under_half"
    return "half_to_one" if depth_um < spacing_um else "one_or_more"


def tumbling_against_depth(rows: list[dict], spacing_um: float) -> dict:
    """How the members of each depth band (depth_against_spacing's) tumbled: whether the senses
    the sample misses lie in the shallow craters the spacing resolves least."""
    out = {"spacing_um": spacing_um}
    for band in DEPTH_BANDS:
        inside = [r for r in rows if depth_band(r["depth_um"], spacing_um) == band]
        out[band] = {"members": len(inside), **{sense: sum(r.get("tumbling") == sense for r in inside)
                                                for sense in SENSES}}
    return out


def tumbling_senses_compared(rows: list[dict]) -> dict:
    """For the members tumbling forward and those tumbling backward: how far they turned during
    the impact, in their own sense (median, deg, over those with the figure) and how many struck in more than one
    contact episode (of those with the count), to tell a grazing strike from a full one."""
    out = {}
    for sense in ("forward", "backward"):
        inside = [r for r in rows if r.get("tumbling") == sense]
        # the angle is negative where it turned forward (analysis.tumbling); taken in the member's
        # own sense, a turn against it (the sense is the impulse's, not the angle's) counts negative
        turns = [(-1.0 if sense == "forward" else 1.0) * r["rotation_during_impact_deg"] for r in inside
                 if r.get("rotation_during_impact_deg") is not None]
        episodes = [r["contact_episodes"] for r in inside if r.get("contact_episodes") is not None]
        out[sense] = {"members": len(inside),
                      "median_rotation_during_impact_deg": float(np.median(turns)) if turns else None,
                      "with_episode_count": len(episodes),
                      "several_contact_episodes": sum(e > 1 for e in episodes)}
    return out


def _figures(ensemble_dir: Path, plan: dict, own_ids: list[int], own_summaries: list[dict], ref: dict | None,
             join: list[Path] | None = None) -> dict:
    scene = plan["scene"]
    own = {"scene": scene["scene"]["name"], "alpha_deg": scene["sample"]["alpha_deg"],
           "spacing_um": scene["target"]["spacing_um"], "seed": scene["sample"]["seed"],
           "members_planned": len(plan["members"]),
           # 2: the members' targets are graded (docs/scenes.md); records before grading: 1
           "coarse_factor": scene["target"].get("coarse_factor", 1)}
    # (plans written before sample scenes could be graded carry the 2D default band, 8)
    own["fine_depth_scales"] = scene["target"].get("fine_depth_scales") if own["coarse_factor"] != 1 else None
    joined, joined_failed, joined_versions = joined_members(join or [], own, set(own_ids))
    rows = {**joined, **_member_figures_by_id(Path(ensemble_dir), own_ids, own_summaries)}
    ids = sorted(rows)
    summaries = [rows[k] for k in ids]
    failed = {**{k: v for k, v in joined_failed.items() if int(k) not in rows},
              **_failed_members(Path(ensemble_dir), set(ids))}
    failed = dict(sorted(failed.items(), key=lambda kv: int(kv[0])))
    # what a later share has to run: planned, neither done nor stopped by a guard
    not_run = sorted({int(m["member"]) for m in plan["members"]} - set(ids) - {int(k) for k in failed})
    if not summaries:
        raise ValueError(f"{ensemble_dir}: no member has finished yet (no member-*/summary.json)")
    ref = ref or reference()
    low, high = ref["crater_depths_um"]
    depths = np.array([s["depth_um"] for s in summaries], dtype=float)
    wall = [s["wall_seconds"] for s in summaries if s.get("wall_seconds") is not None]
    out = statistics(summaries)
    volumes = [s["crater_volume_um3"] for s in summaries if s.get("crater_volume_um3") is not None]
    out.update({
        # samples of the scene's size (all its particles), also while only part of it is done
        "sampling_crater_volume": (spread_of_sample_means(volumes, samples=int(ref.get("samples", 3)),
                                                          size=own["members_planned"], tolerance=SAMPLE_AGREEMENT)
                                   if len(volumes) > 1 else None),
        "failed_members": failed, "members_not_run": len(not_run), "members_not_run_ids": not_run,
        **own, "member_ids": ids,
        "joined_from": [Path(p).name for p in (join or [])],
        "below_measured_range": int((depths < low).sum()), "above_measured_range": int((depths > high).sum()),
        "measured_depth_range_um": [low, high],
        "tumbling_in_measured_range": tumbling_in_range(summaries, low, high),
        "turn_against_first_contact": (turn_against_first_contact(summaries)
                                       if is_normal_incidence(own["alpha_deg"]) else None),
        "depth_against_spacing": depth_against_spacing(depths, float(own["spacing_um"])),
        # at normal incidence the two senses are mirror images, so nothing to set against depth
        "tumbling_against_depth": (None if is_normal_incidence(own["alpha_deg"])
                                   else tumbling_against_depth(summaries, float(own["spacing_um"]))),
        "tumbling_senses_compared": (None if is_normal_incidence(own["alpha_deg"])
                                     else tumbling_senses_compared(summaries)),
        "wall_seconds_per_member": ({"mean": float(np.mean(wall)), "min": float(np.min(wall)),
                                     "max": float(np.max(wall)), "total": float(np.sum(wall))} if wall else None),
        "target_particles": {"min": int(min(s["particles"] for s in summaries)),
                             "max": int(max(s["particles"] for s in summaries))},
        "erosim_git_of_runs": sorted(_run_versions(Path(ensemble_dir), own_ids) | joined_versions),
        "erosim_git_of_analysis": sorted({(s.get("reanalysed_with") or {}).get("erosim_git", "run's own")
                                          for s in summaries}),
        "members_joined": len(joined),
        "member_figures": {str(k): rows[k] for k in ids},
    })
    return out


def _member_figures_by_id(ensemble_dir: Path, ids: list[int], summaries: list[dict]) -> dict[int, dict]:
    """Each member's own figures (the numbers and words of its summary), with its particle's
    number of convex pieces (from sample.json), so that the record keeps them once the run
    directory is gone and records of shares of one sample can be joined (``--join``)."""
    sample = ensemble_dir / "sample.json"
    pieces = ({int(p["id"]): len(p["pieces"]) for p in json.loads(sample.read_text())["particles"]}
              if sample.is_file() else {})
    out = {}
    for k, s in zip(ids, summaries):
        row = {key: v for key, v in s.items() if not isinstance(v, (list, dict))}
        if s.get("particle_id") in pieces:
            row["pieces"] = pieces[s["particle_id"]]
        x = first_contact_x_um(ensemble_dir / f"member-{int(k):04d}")
        if x is not None:
            row["first_contact_x_um"] = x
        out[int(k)] = row
    return out


def first_contact_x_um(member_dir: Path) -> float | None:
    """Where the particle first touches, along x from its centroid (um): its lowest vertex at
    launch, from the member's scene.json; None where the directory holds no isolated impact."""
    from ..workflow.isolated import load_spec

    try:
        spec = load_spec(member_dir)
    except (OSError, ValueError, TypeError):
        return None
    return float(1e6 * spec.lowest_vertex_m()[0])


def turn_against_first_contact(rows: list[dict]) -> dict:
    """At normal incidence the first contact pushes up at the lowest vertex, so it turns the
    particle about y: a vertex at -x of the centroid the way called forward, at +x backward (the
    sense of the spin change, as workflow.isolated measures it).  Counts the members that turned
    and have the figure, and those whose turn went the first contact's way."""
    turning = [r for r in rows if r.get("first_contact_x_um") is not None
               and r.get("tumbling") in ("forward", "backward") and r["first_contact_x_um"] != 0.0]
    following = sum((r["first_contact_x_um"] < 0.0) == (r["tumbling"] == "forward") for r in turning)
    return {"members": len(turning), "following": following,
            "lowest_vertex_at_plus_x": sum(r["first_contact_x_um"] > 0.0 for r in rows
                                           if r.get("first_contact_x_um") is not None)}


JOIN_KEYS = ("scene", "seed", "spacing_um", "alpha_deg", "members_planned", "coarse_factor", "fine_depth_scales")
# what a record written before a key was kept had: a uniform target
RECORD_DEFAULTS = {"coarse_factor": 1, "fine_depth_scales": None}


def record_setting(record: dict, key: str):
    """A record's setting, or what records written before it was kept had (RECORD_DEFAULTS)."""
    return record.get(key, RECORD_DEFAULTS.get(key))


def joined_members(records: list[Path], own: dict, done: set[int]) -> tuple[dict[int, dict], dict[str, str], set]:
    """Members of earlier records (``erosim report sample ... -o X.md``'s JSON) of the same sample
    that this ensemble has not done: their summaries by member, their stops, their run versions.
    A record of another scene, seed, spacing, angle or size is refused by name."""
    members: dict[int, dict] = {}
    failed: dict[str, str] = {}
    versions: set = set()
    for path in records:
        path = Path(path)
        if not path.is_file():
            raise FileNotFoundError(f"--join {path}: record not found")
        rec = json.loads(path.read_text())
        if "member_figures" not in rec:
            raise ValueError(f"--join {path}: the record keeps no member figures (written before they were kept)")
        for key in JOIN_KEYS:
            theirs, ours = record_setting(rec, key), record_setting(own, key)
            if theirs != ours:
                raise ValueError(f"--join {path}: {key} = {theirs!r}, this sample's is {ours!r}; "
                                 "only shares of one sample join")
        for k, row in rec["member_figures"].items():
            if int(k) not in done and int(k) not in members:
                members[int(k)] = row
        failed.update({k: v for k, v in rec.get("failed_members", {}).items() if int(k) not in done})
        versions.update(rec.get("erosim_git_of_runs", []))
    return members, failed, versions


def _failed_members(ensemble_dir: Path, done: set[int]) -> dict[str, str]:
    """Members that stopped with an error (results.json), each with the first line of its diagnostic."""
    path = ensemble_dir / "results.json"
    results = json.loads(path.read_text()) if path.is_file() else {}
    return {k: r["error"].split(" (src/")[0][:400] for k, r in sorted(results.items(), key=lambda kv: int(kv[0]))
            if "error" in r and int(k) not in done}


def _run_versions(ensemble_dir: Path, ids: list[int]) -> set[str]:
    out = set()
    for k in ids:
        path = ensemble_dir / f"member-{k:04d}" / "versions.json"
        if path.is_file():
            out.add(json.loads(path.read_text()).get("erosim_git") or "unknown")
    return out


def describe_tumbling_by_depth(bands: dict, senses: dict) -> str:
    """Tumbling forward in each depth band, then the two senses' turns and contact episodes, in
    words (of tumbling_against_depth's and tumbling_senses_compared's figures)."""
    h = bands["spacing_um"]
    labels = {"under_half": f"under {0.5 * h:g} um", "half_to_one": f"{0.5 * h:g}-{h:g} um",
              "one_or_more": f"{h:g} um or deeper"}

    def share(b):
        k, n = bands[b]["forward"], bands[b]["members"]
        return f"{labels[b]}: {k} of {n}" + (f" ({100 * k / n:.0f} %)" if n else "")

    def turn(sense):
        m = senses[sense]["median_rotation_during_impact_deg"]
        return "no figure" if m is None else f"{m:.1f} deg"

    fwd, bwd = senses["forward"], senses["backward"]
    return ("; ".join(share(b) for b in DEPTH_BANDS) + ".  Median turn during the impact, in the sense "
            f"tumbled: {turn('backward')} backward, {turn('forward')} forward; more than one contact episode: "
            f"{bwd['several_contact_episodes']} of {bwd['with_episode_count']} backward, "
            f"{fwd['several_contact_episodes']} of {fwd['with_episode_count']} forward.")


def _tumbling_by_depth_lines(f: dict) -> list[str]:
    """The Markdown line setting tumbling forward against crater depth; none at normal incidence
    or in a record written before these figures."""
    bands, senses = f.get("tumbling_against_depth"), f.get("tumbling_senses_compared")
    if not bands or not senses:
        return []
    return ["- Tumbling forward against crater depth: " + describe_tumbling_by_depth(bands, senses)]


def markdown(ensemble_dir: Path, output: Path, title: str | None = None, notes: list[str] | None = None,
             ref: dict | None = None, join: list[Path] | None = None) -> Path:
    """Write OUTPUT (Markdown), OUTPUT.json (the figures) and OUTPUT.png (the distributions).
    ``notes`` (Markdown lines) go under Notes and into the JSON; without them the notes of an
    earlier OUTPUT.json are kept, so regenerating the record does not lose them."""
    output = Path(output)
    output.parent.mkdir(parents=True, exist_ok=True)
    if notes is None and output.with_suffix(".json").is_file():
        notes = json.loads(output.with_suffix(".json").read_text()).get("notes")
    ref = ref or reference()
    plan, ids, summaries = member_summaries(ensemble_dir)
    f = _figures(ensemble_dir, plan, ids, summaries, ref, join)
    summaries = member_rows(f)    # with the joined members
    n, planned = f["members"], f["members_planned"]
    done = "all" if is_complete(f) else f"{n} of"
    title = title or f"Isolated impacts of the sample at {f['alpha_deg']:g} deg, {f['spacing_um']:g} um"
    low, high = f["measured_depth_range_um"]
    lines = [f"# {title}", "",
             f"Generated by `erosim report sample {Path(ensemble_dir).name} -o {output.name}"
             + "".join(f" --join {name}" for name in f["joined_from"]) + "` from the ensemble "
             f"of scene `{f['scene']}` (seed {f['seed']}): {done} {planned} members done"
             + (f" ({f['members_joined']} of them from the joined records)" if f["members_joined"] else "") + "."
             + "".join(f"  `{Path(p).name}` was this record's earlier version, its members joined."
                       for p in join or [] if Path(p).resolve() == output.with_suffix(".json").resolve()), "",
             "| quantity | mean | sd | se of mean | median | min | max | n |",
             "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    for label, key in ROWS:
        q = f.get(key)
        if q:
            se = "" if q.get("se_percent") is None else f"{q['se_percent']:.1f} %"
            lines.append(f"| {label} | {format_figure(q['mean'])} | {format_figure(q['sd'])} | {se} | "
                         + " | ".join(format_figure(q[k]) for k in ("median", "min", "max")) + f" | {q['n']} |")
    fwd, bwd, none = (100 * f[f"fraction_tumbling_{s}"] for s in ("forward", "backward", "none"))
    by_depth, inside = f["depth_against_spacing"], f["tumbling_in_measured_range"]
    first = f.get("turn_against_first_contact")
    h = by_depth["spacing_um"]
    lines += ["",
              f"- Measured craters were {low:g}-{high:g} um deep: {f['below_measured_range']} of {n} are "
              f"shallower, {f['above_measured_range']} deeper.",
              f"- Depth against the spacing ({h:g} um): {by_depth['under_half']} under half a spacing, "
              f"{by_depth['half_to_one']} from half to one, {by_depth['one_or_more']} of one or more.",
              "- Tumbling"
              + (" (at normal incidence there is no direction of travel along the surface: forward and "
                 "backward only name the sense of the turn about y, x-z being the flight plane of oblique "
                 "impacts)" if is_normal_incidence(f["alpha_deg"]) else "")
              + f": {fwd:.0f} % forward, {bwd:.0f} % backward, {none:.0f} % none"
              + (f" (reported at 30 deg: about {100 * REPORTED_FORWARD_AT_30:.0f} % forward)"
                 if abs(f["alpha_deg"] - 30.0) < 1e-9 else "")
              + (f"; of the {inside['members']} craters in the measured range, {inside['forward']} forward "
                 f"({100 * inside['forward'] / inside['members']:.0f} %), {inside['backward']} backward, "
                 f"{inside['none']} none" if inside["members"] else "")
              + (f"; the turn went the way the first contact pushes (the lowest vertex: at -x forward, at +x "
                 f"backward) in {first['following']} of the {first['members']} members that turned; "
                 f"{first['lowest_vertex_at_plus_x']} lowest vertices lie at +x."
                 if first and first["members"] else "."),
              *_tumbling_by_depth_lines(f),
              f"- Removing material: {100 * f['fraction_removing_material']:.0f} %; at rest in the crater when "
              f"the run ended: {100 * f['fraction_at_rest']:.0f} %."]
    spread = f["sampling_crater_volume"]
    if spread:
        needed = spread["size_for_median_within_tolerance"]
        lines.append(
            f"- Sampling: {spread['samples']} independent samples of {spread['size']} members with this spread "
            f"of craters would have mean crater volumes within {spread['median_spread_percent']:.1f} % of one "
            f"another half the time, and within {spread['tolerance_percent']:g} % in "
            f"{100 * spread['fraction_within_tolerance']:.1f} % of draws (bootstrap of the members done, "
            f"{_count(spread['trials'])} draws, seed {spread['seed']})"
            + (f"; half the time within {spread['tolerance_percent']:g} % asks for about {_count(needed)} members a "
               "sample." if needed else "."))
    if f["wall_seconds_per_member"]:
        w = f["wall_seconds_per_member"]
        lines.append(f"- Cost: {w['mean']:.0f} s wall a member on average ({w['min']:.1f}-{w['max']:.0f} s, "
                     f"{w['total'] / 3600:.1f} h in all), {f['target_particles']['min']}-"
                     f"{f['target_particles']['max']} target particles.")
    by_pieces = {}
    for row in f["member_figures"].values():
        if row.get("pieces") is not None:
            by_pieces.setdefault(row["pieces"], []).append(row["depth_um"])
    if len(by_pieces) > 1 or any(k > 1 for k in by_pieces):
        lines.append("- By convex pieces of the particle: " + "; ".join(
            f"{k} piece{'s' if k != 1 else ''}: {len(v)} members, depth mean {np.mean(v):.1f} um"
            for k, v in sorted(by_pieces.items())) + ".")
    if f["failed_members"]:
        k = len(f["failed_members"])
        lines.append(f"- Stopped with a diagnostic: {k} member{'s' if k != 1 else ''} "
                     f"({', '.join(f['failed_members'])}; the diagnostics in the JSON), left out of the figures.")
    if f["members_not_run"]:
        todo = describe_numbers(f["members_not_run_ids"])
        lines.append(f"- Unfinished: {f['members_not_run']} member{'s' if f['members_not_run'] != 1 else ''} not "
                     f"run yet ({todo}); the figures above are over the members done (ids in the JSON).  "
                     f"`erosim run SCENE --members {todo.replace(' ', '')}` runs them (SCENE: the scene file, "
                     f"copied into the ensemble directory as scene.toml), and `erosim report sample NEWDIR "
                     f"-o {output.name} --join {output.with_suffix('.json').name}` adds them to this record.")
    if notes:
        lines += ["", "## Notes", "", *notes]
        f["notes"] = list(notes)
    lines += ["", f"![distributions]({output.with_suffix('.png').name})", ""]
    write_json_atomic(output.with_suffix(".json"), f)
    plot_distributions(summaries, output.with_suffix(".png"), (low, high))
    write_text_atomic(output, "\n".join(lines))
    return output
