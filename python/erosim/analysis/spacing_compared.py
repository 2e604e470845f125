"""The members that two records of one sample share, run at two spacings, side by side: what a
finer spacing changes impact by impact (crater depth and volume, lip, rebound, tumbling sense),
where a whole sample at the finer spacing costs too much.  The records are those of
``erosim report sample`` (their JSON keeps every member's figures).
``erosim report spacing COARSE.json FINE.json -o docs/NAME.md`` (the command reads and checks
the two records)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..atomic import write_text_atomic
from ..workflow.rundir import write_json_atomic
from .sample_report import SENSES, format_figure

COMPARED = [("crater depth (um)", "depth_um"), ("crater volume (um^3)", "crater_volume_um3"),
            ("lip height (um)", "lip_um"), ("rebound speed (m/s)", "rebound_speed_mps")]
# What makes two records draws of one sample: the same powder seed, angle and size of sample ...
SAME_SAMPLE_KEYS = ("seed", "alpha_deg", "members_planned")
# ... and, member by member, the same particle: its id and its mass (which does not depend on the
# target's spacing), to the rounding of a JSON float.
MASS_RTOL = 1e-9


def coarse_and_fine(a: dict, b: dict, names: tuple[str, str] = ("first", "second")) -> tuple[dict, dict]:
    """The two records ordered coarse then fine, after checking they are one sample at two spacings."""
    for key in SAME_SAMPLE_KEYS:
        if a.get(key) != b.get(key):
            raise ValueError(f"{names[0]}: {key} = {a.get(key)!r}, {names[1]}: {key} = {b.get(key)!r}; "
                             "only records of one sample compare")
    if a["spacing_um"] == b["spacing_um"]:
        raise ValueError(f"both records are at spacing {a['spacing_um']} um: give one sample at two spacings "
                         "(erosim report sample --join joins shares at one spacing)")
    return (a, b) if a["spacing_um"] > b["spacing_um"] else (b, a)


def shared_members(coarse: dict, fine: dict) -> list[int]:
    """The members done in both records, each checked to be the same particle in both."""
    shared = sorted(set(map(int, coarse["member_figures"])) & set(map(int, fine["member_figures"])))
    for k in shared:
        c, f = coarse["member_figures"][str(k)], fine["member_figures"][str(k)]
        if c.get("particle_id") != f.get("particle_id"):
            raise ValueError(f"member {k}: particle {c.get('particle_id')} at {coarse['spacing_um']:g} um, "
                             f"{f.get('particle_id')} at {fine['spacing_um']:g} um: not one sample")
        mc, mf = c.get("erodent_mass_kg"), f.get("erodent_mass_kg")
        if mc is not None and mf is not None and not np.isclose(mc, mf, rtol=MASS_RTOL, atol=0.0):
            raise ValueError(f"member {k}: erodent mass {mc} kg at {coarse['spacing_um']:g} um, {mf} kg at "
                             f"{fine['spacing_um']:g} um: not the same particle")
    return shared


def compare(coarse: dict, fine: dict) -> dict:
    """Per shared member the compared figures at each spacing; how the tumbling senses moved
    (coarse sense -> fine sense -> count); and per figure the median of fine over coarse, over
    the members where the coarse figure is not zero."""
    shared = shared_members(coarse, fine)
    if not shared:
        raise ValueError(f"no member is done in both records ({coarse['spacing_um']:g} and {fine['spacing_um']:g} um): "
                         "run the same members at the second spacing (erosim run SCENE --members LIST)")
    keep = [key for _, key in COMPARED] + ["tumbling", "rotation_during_impact_deg", "contact_episodes"]
    rows = [{"member": k, "particle_id": coarse["member_figures"][str(k)].get("particle_id"),
             "coarse": {key: coarse["member_figures"][str(k)].get(key) for key in keep},
             "fine": {key: fine["member_figures"][str(k)].get(key) for key in keep}} for k in shared]
    senses = {s: {t: sum(r["coarse"]["tumbling"] == s and r["fine"]["tumbling"] == t for r in rows)
                  for t in SENSES} for s in SENSES}
    ratios = {}
    for _, key in COMPARED:
        pairs = [(r["coarse"][key], r["fine"][key]) for r in rows
                 if r["coarse"][key] not in (None, 0) and r["fine"][key] is not None]
        ratios[key] = {"median": float(np.median([f / c for c, f in pairs])) if pairs else None, "n": len(pairs)}
    return {"spacing_um": {"coarse": coarse["spacing_um"], "fine": fine["spacing_um"]},
            "scenes": {"coarse": coarse.get("scene"), "fine": fine.get("scene")},
            "seed": coarse.get("seed"), "alpha_deg": coarse.get("alpha_deg"),
            "members": rows, "tumbling_moved": senses, "median_ratio_fine_over_coarse": ratios}


def describe_senses(cmp: dict) -> str:
    """How many members kept their sense of tumbling at the finer spacing, in words."""
    h, moved = cmp["spacing_um"], cmp["tumbling_moved"]
    parts = []
    for s in SENSES:
        n = sum(moved[s].values())
        if n:
            others = [f"{moved[s][t]} {t}" for t in SENSES if t != s and moved[s][t]]
            parts.append(f"of the {n} {s} at {h['coarse']:g} um, {moved[s][s]} stay {s} at {h['fine']:g} um"
                         + (f" ({', '.join(others)})" if others else ""))
    return "; ".join(parts) + "."


def _cell(c, f) -> str:
    def one(v):
        return "-" if v is None else (str(v) if isinstance(v, (int, str)) else format_figure(v))
    return f"{one(c)} / {one(f)}"


def markdown(first: tuple[str, dict], second: tuple[str, dict], output: Path, title: str | None = None) -> Path:
    """Write OUTPUT (Markdown) and OUTPUT.json (the comparison) from two records of one sample,
    each given as (file name, record)."""
    output = Path(output)
    (first_name, a), (second_name, b) = first, second
    coarse, fine = coarse_and_fine(a, b, (first_name, second_name))
    cmp = compare(coarse, fine)
    cmp["records"] = ({"coarse": first_name, "fine": second_name} if coarse is a
                      else {"coarse": second_name, "fine": first_name})
    h = cmp["spacing_um"]
    write_json_atomic(output.with_suffix(".json"), cmp)
    head = f"{h['coarse']:g} / {h['fine']:g} um"
    lines = [f"# {title or f'The same impacts at {head}'}", "",
             f"Generated by `erosim report spacing {first_name} {second_name} -o {output.name}`: the "
             f"{len(cmp['members'])} members of the sample (seed {cmp['seed']}, {cmp['alpha_deg']:g} deg) done in both "
             f"records, `{cmp['records']['coarse']}` at {h['coarse']:g} um and `{cmp['records']['fine']}` at "
             f"{h['fine']:g} um; each cell reads {head}.", "",
             "| member | particle | " + " | ".join(label for label, _ in COMPARED)
             + " | tumbling | turn during impact (deg) | contact episodes |",
             "| --- " * (len(COMPARED) + 5) + "|"]
    for r in cmp["members"]:
        c, f = r["coarse"], r["fine"]
        lines.append(f"| {r['member']} | {r['particle_id']} | "
                     + " | ".join(_cell(c[key], f[key]) for _, key in COMPARED)
                     + f" | {_cell(c['tumbling'], f['tumbling'])} | "
                     f"{_cell(c['rotation_during_impact_deg'], f['rotation_during_impact_deg'])} | "
                     f"{_cell(c['contact_episodes'], f['contact_episodes'])} |")
    ratio = cmp["median_ratio_fine_over_coarse"]
    lines += ["", f"- Tumbling: {describe_senses(cmp)}",
              f"- Median of {h['fine']:g} um over {h['coarse']:g} um, member by member: " + "; ".join(
                  f"{label.split(' (')[0]} {ratio[key]['median']:.2f} (of {ratio[key]['n']})"
                  for label, key in COMPARED if ratio[key]["median"] is not None) + ".",
              "- The turn is negative where the particle turned forward (erosim.analysis.tumbling)."]
    write_text_atomic(output, "\n".join(lines) + "\n")
    return output
