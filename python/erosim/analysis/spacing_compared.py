"""The members that two records of one sample share, run at two spacings or at one spacing on a
graded and a uniform target, side by side: what a finer spacing (or the grading) changes impact
by impact (crater depth and volume, lip, rebound, tumbling sense), where a whole sample at the
finer spacing costs too much.  "Coarse" is the coarser spacing, or the graded target; "fine" the
finer spacing, or the uniform target, the reference.  The records are those of
``erosim report sample`` (their JSON keeps every member's figures).
``erosim report spacing COARSE.json FINE.json -o docs/NAME.md`` (the command reads and checks
the two records); with several pairs, ``C1 F1 C2 F2 ...``, the samples' members are also taken
together (:func:`pool`), so that a count too small in one sample (2 of 6 backward tumblers turning)
is read over all of them."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..atomic import write_text_atomic
from ..workflow.rundir import write_json_atomic
from .sample_report import SENSES, format_figure, record_setting

COMPARED = [("crater depth (um)", "depth_um"), ("crater volume (um^3)", "crater_volume_um3"),
            ("pile-up volume (um^3)", "pileup_volume_um3"), ("lip height (um)", "lip_um"),
            ("rebound speed (m/s)", "rebound_speed_mps"),
            # what each side costs: the step is the fine spacing's on both sides of a grading, so
            # the particle count prices it (wall seconds depend on what else the machine ran)
            ("target particles", "particles")]
# What makes two records draws of one sample: the same powder seed, angle and size of sample ...
SAME_SAMPLE_KEYS = ("seed", "alpha_deg", "members_planned")
# ... and, member by member, the same particle: its id and its mass (which does not depend on the
# target's spacing), to the rounding of a JSON float.
MASS_RTOL = 1e-9


def coarse_factor(record: dict) -> int:
    """The record's target grading: 2 for a graded target, 1 (records before grading) uniform."""
    return int(record_setting(record, "coarse_factor"))


def target_label(record: dict) -> str:
    """The record's target in words: its spacing, and "graded" for a graded one."""
    return f"{record['spacing_um']:g} um" + (" graded" if coarse_factor(record) != 1 else "")


def coarse_and_fine(a: dict, b: dict, names: tuple[str, str] = ("first", "second")) -> tuple[dict, dict]:
    """The two records ordered coarse then fine, after checking they are one sample on two
    targets: at two spacings, the coarser first; at one spacing, the graded target (the cheaper)
    first and the uniform one (the reference) second."""
    for key in SAME_SAMPLE_KEYS:
        if a.get(key) != b.get(key):
            raise ValueError(f"{names[0]}: {key} = {a.get(key)!r}, {names[1]}: {key} = {b.get(key)!r}; "
                             "only records of one sample compare")
    if a["spacing_um"] == b["spacing_um"]:
        if coarse_factor(a) == coarse_factor(b):
            raise ValueError(f"both records are at spacing {a['spacing_um']} um on {target_label(a)} targets: give "
                             "one sample at two spacings, or on a graded and a uniform target (erosim report sample "
                             "--join joins shares of one record)")
        return (a, b) if coarse_factor(a) > coarse_factor(b) else (b, a)
    return (a, b) if a["spacing_um"] > b["spacing_um"] else (b, a)


def shared_members(coarse: dict, fine: dict) -> list[int]:
    """The members done in both records, each checked to be the same particle in both."""
    shared = sorted(set(map(int, coarse["member_figures"])) & set(map(int, fine["member_figures"])))
    for k in shared:
        c, f = coarse["member_figures"][str(k)], fine["member_figures"][str(k)]
        if c.get("particle_id") != f.get("particle_id"):
            raise ValueError(f"member {k}: particle {c.get('particle_id')} at {target_label(coarse)}, "
                             f"{f.get('particle_id')} at {target_label(fine)}: not one sample")
        mc, mf = c.get("erodent_mass_kg"), f.get("erodent_mass_kg")
        if mc is not None and mf is not None and not np.isclose(mc, mf, rtol=MASS_RTOL, atol=0.0):
            raise ValueError(f"member {k}: erodent mass {mc} kg at {target_label(coarse)}, {mf} kg at "
                             f"{target_label(fine)}: not the same particle")
    return shared


def compare(coarse: dict, fine: dict) -> dict:
    """Per shared member the compared figures at each spacing; how the tumbling senses moved
    (coarse sense -> fine sense -> count); and per figure the median of fine over coarse, over
    the members where the coarse figure is not zero."""
    shared = shared_members(coarse, fine)
    if not shared:
        raise ValueError(f"no member is done in both records ({target_label(coarse)} and {target_label(fine)}): "
                         "run the same members on the second target (erosim run SCENE --members LIST)")
    keep = [key for _, key in COMPARED] + ["tumbling", "rotation_during_impact_deg", "contact_episodes"]
    rows = [{"member": k, "particle_id": coarse["member_figures"][str(k)].get("particle_id"),
             "coarse": {key: coarse["member_figures"][str(k)].get(key) for key in keep},
             "fine": {key: fine["member_figures"][str(k)].get(key) for key in keep}} for k in shared]
    senses, ratios = _senses_moved(rows), _median_ratios(rows)
    return {"spacing_um": {"coarse": coarse["spacing_um"], "fine": fine["spacing_um"]},
            "targets": {"coarse": target_label(coarse), "fine": target_label(fine)},
            "coarse_factor": {"coarse": coarse_factor(coarse), "fine": coarse_factor(fine)},
            "scenes": {"coarse": coarse.get("scene"), "fine": fine.get("scene")},
            "seed": coarse.get("seed"), "alpha_deg": coarse.get("alpha_deg"),
            "members": rows, "tumbling_moved": senses, "median_ratio_fine_over_coarse": ratios}


def _median_ratios(rows: list[dict]) -> dict:
    """Per compared figure the median of fine over coarse, over the members where the coarse
    figure is not zero, and how many those are."""
    ratios = {}
    for _, key in COMPARED:
        pairs = [(r["coarse"][key], r["fine"][key]) for r in rows
                 if r["coarse"][key] not in (None, 0) and r["fine"][key] is not None]
        ratios[key] = {"median": float(np.median([f / c for c, f in pairs])) if pairs else None, "n": len(pairs)}
    return ratios


def _senses_moved(rows: list[dict]) -> dict:
    return {s: {t: sum(r["coarse"]["tumbling"] == s and r["fine"]["tumbling"] == t for r in rows)
                for t in SENSES} for s in SENSES}


def pool(comparisons: list[dict]) -> dict:
    """Several samples' comparisons (:func:`compare`) taken together: their members, how the
    tumbling senses moved, and for each coarse sense the share that changed sense at the finer
    spacing with its exact (Clopper-Pearson) 95 % interval; the median ratios over all members.
    The samples must be at the same two spacings and at one angle, each a different seed."""
    from scipy.stats import binomtest

    if not comparisons:
        raise ValueError("pool: no comparison given")
    first = comparisons[0]
    seeds = [c["seed"] for c in comparisons]
    for c in comparisons[1:]:
        if c["targets"] != first["targets"] or c["alpha_deg"] != first["alpha_deg"]:
            raise ValueError(f"seed {c['seed']}: {_head(c)} at {c['alpha_deg']:g} deg, seed {first['seed']}: "
                             f"{_head(first)} at {first['alpha_deg']:g} deg; pooled samples share both targets "
                             "and the angle")
    if len(set(seeds)) != len(seeds):
        raise ValueError(f"seeds {seeds}: each pair of records must be another sample (seed); join shares of one "
                         "sample with erosim report sample --join")
    rows = [r for c in comparisons for r in c["members"]]
    moved = _senses_moved(rows)
    changed = {}
    for s in SENSES:
        n = sum(moved[s].values())
        k = n - moved[s][s]
        ci = binomtest(k, n).proportion_ci(confidence_level=0.95, method="exact") if n else None
        changed[s] = {"members": n, "changed": k,
                      "interval_95": None if ci is None else [float(ci.low), float(ci.high)]}
    return {"spacing_um": first["spacing_um"], "targets": first["targets"],
            "coarse_factor": first["coarse_factor"], "alpha_deg": first["alpha_deg"],
            "seeds": seeds,
            "members": len(rows), "members_per_seed": {str(c["seed"]): len(c["members"]) for c in comparisons},
            "tumbling_moved": moved, "sense_changed": changed, "median_ratio_fine_over_coarse": _median_ratios(rows)}


def describe_senses(cmp: dict) -> str:
    """How many members kept their sense of tumbling at the finer spacing, in words; with a
    pooled comparison's counts, the share that changed and its 95 % interval."""
    h, moved = cmp["targets"], cmp["tumbling_moved"]
    changed = cmp.get("sense_changed") or {}
    parts = []
    for s in SENSES:
        n = sum(moved[s].values())
        if n:
            others = [f"{moved[s][t]} {t}" for t in SENSES if t != s and moved[s][t]]
            c = changed.get(s)
            share = ("" if not c or not c["changed"] else
                     f"; {100 * c['changed'] / n:.0f} % changed, 95 % interval {100 * c['interval_95'][0]:.0f}-"
                     f"{100 * c['interval_95'][1]:.0f} %")
            parts.append(f"of the {n} {s} at {h['coarse']}, {moved[s][s]} stay {s} at {h['fine']}"
                         + (f" ({', '.join(others)}{share})" if others else ""))
    return "; ".join(parts) + "."


def _cell(c, f) -> str:
    def one(v):
        return "-" if v is None else (str(v) if isinstance(v, (int, str)) else format_figure(v))
    return f"{one(c)} / {one(f)}"


def _ordered(first: tuple[str, dict], second: tuple[str, dict]) -> dict:
    """The comparison of two records given as (file name, record), with the names of the coarse
    and the fine one."""
    (first_name, a), (second_name, b) = first, second
    coarse, fine = coarse_and_fine(a, b, (first_name, second_name))
    cmp = compare(coarse, fine)
    cmp["records"] = ({"coarse": first_name, "fine": second_name} if coarse is a
                      else {"coarse": second_name, "fine": first_name})
    return cmp


def _table_lines(cmp: dict) -> list[str]:
    """One comparison's member table and its tumbling and ratio lines."""
    lines = ["| member | particle | " + " | ".join(label for label, _ in COMPARED)
             + " | tumbling | turn during impact (deg) | contact episodes |",
             "| --- " * (len(COMPARED) + 5) + "|"]
    for r in cmp["members"]:
        c, f = r["coarse"], r["fine"]
        lines.append(f"| {r['member']} | {r['particle_id']} | "
                     + " | ".join(_cell(c[key], f[key]) for _, key in COMPARED)
                     + f" | {_cell(c['tumbling'], f['tumbling'])} | "
                     f"{_cell(c['rotation_during_impact_deg'], f['rotation_during_impact_deg'])} | "
                     f"{_cell(c['contact_episodes'], f['contact_episodes'])} |")
    return lines + ["", f"- Tumbling: {describe_senses(cmp)}", _ratio_line(cmp)]


def _head(cmp: dict) -> str:
    """The two targets, "10 / 5 um" at two spacings or "10 um graded / 10 um"."""
    h, spacing = cmp["targets"], cmp["spacing_um"]
    if set(cmp["coarse_factor"].values()) == {1}:
        return f"{spacing['coarse']:g} / {spacing['fine']:g} um"
    return f"{h['coarse']} / {h['fine']}"


def _ratio_line(cmp: dict) -> str:
    h, ratio = cmp["targets"], cmp["median_ratio_fine_over_coarse"]
    return (f"- Median of {h['fine']} over {h['coarse']}, member by member: " + "; ".join(
        f"{label.split(' (')[0]} {ratio[key]['median']:.2f} (of {ratio[key]['n']})"
        for label, key in COMPARED if ratio[key]["median"] is not None) + ".")


TURN_SIGN = "- The turn is negative where the particle turned forward (erosim.analysis.tumbling)."


def markdown(first: tuple[str, dict], second: tuple[str, dict], output: Path, title: str | None = None) -> Path:
    """Write OUTPUT (Markdown) and OUTPUT.json (the comparison) from two records of one sample,
    each given as (file name, record)."""
    output = Path(output)
    cmp = _ordered(first, second)
    h = cmp["targets"]
    write_json_atomic(output.with_suffix(".json"), cmp)
    head = _head(cmp)
    lines = [f"# {title or f'The same impacts at {head}'}", "",
             f"Generated by `erosim report spacing {first[0]} {second[0]} -o {output.name}`: the "
             f"{len(cmp['members'])} members of the sample (seed {cmp['seed']}, {cmp['alpha_deg']:g} deg) done in both "
             f"records, `{cmp['records']['coarse']}` at {h['coarse']} and `{cmp['records']['fine']}` at "
             f"{h['fine']}; each cell reads {head}.", "", *_table_lines(cmp), TURN_SIGN]
    write_text_atomic(output, "\n".join(lines) + "\n")
    return output


def markdown_pooled(pairs: list[tuple[tuple[str, dict], tuple[str, dict]]], output: Path,
                    title: str | None = None) -> Path:
    """Write OUTPUT and OUTPUT.json from several samples, each a pair of its records at two
    spacings ((file name, record) each): the samples taken together (:func:`pool`), then each
    sample's table."""
    output = Path(output)
    comparisons = [_ordered(a, b) for a, b in pairs]
    pooled = pool(comparisons)
    write_json_atomic(output.with_suffix(".json"), {"pooled": pooled, "samples": comparisons})
    h = pooled["targets"]
    head = _head(pooled)
    names = " ".join(f"{a[0]} {b[0]}" for a, b in pairs)
    lines = [f"# {title or f'The same impacts at {head}, {len(pairs)} samples'}", "",
             f"Generated by `erosim report spacing {names} -o {output.name}`: {len(pairs)} samples at "
             f"{pooled['alpha_deg']:g} deg, each the members done in both of its records; each cell reads {head}.", "",
             f"## The {len(pairs)} samples together", "",
             f"- Members: {pooled['members']} (" + ", ".join(
                 f"seed {k}: {n}" for k, n in pooled["members_per_seed"].items()) + ").",
             f"- Tumbling (intervals: exact binomial): {describe_senses(pooled)}", _ratio_line(pooled), ""]
    for cmp in comparisons:
        lines += [f"## Seed {cmp['seed']}", "",
                  f"`{cmp['records']['coarse']}` at {h['coarse']} and `{cmp['records']['fine']}` at "
                  f"{h['fine']}, {len(cmp['members'])} members.", "", *_table_lines(cmp), ""]
    lines.append(TURN_SIGN)
    write_text_atomic(output, "\n".join(lines) + "\n")
    return output
