"""The validation report: one page over the validation records kept in ``docs/``, each goal of
the validation against what erosim gives, the reference study's model beside it where the data
hold its values.

Its inputs are records other commands wrote, so it runs nothing:
- ``erosim validate`` reports (single rhomboid impacts). The first one given is the stated rung,
  the one the goals are judged on; all of them make the tables over spacing and dimension.
- ``erosim report sample`` records (isolated impacts of the alumina sample), one per sample: an
  angle and a seed; the samples of one angle (its independent samples) are set side by side.
The goals and the measured figures come from the data (``rhomboid_impacts_al6061.csv``,
``blasting_conditions.toml``); a goal without a record says so rather than going missing."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from scipy.stats import binomtest

from ..atomic import write_text_atomic
from .fidelity_table import rung_label, rung_summary
from .sample_report import (DEPTH_BANDS, REPORTED_FORWARD_AT_30, SAMPLE_AGREEMENT, depth_against_spacing,
                            describe_tumbling_by_depth, format_figure, is_complete, is_normal_incidence, member_rows,
                            reference as sample_reference, tumbling_against_depth, tumbling_in_range,
                            tumbling_senses_compared)
from ..samples.powder import mean_particle_mass_kg
from ..spec.materials import rigid_material
from .sampling import means_differ_p, pooled_mean, ratio_estimate, spread_of_sample_means
from .validation_report import (MODEL_SETTINGS, QUANTITIES, fmt, mape, model_setting, percent_error,
                                plot_predicted_measured, reference_predictions, shown_path)

# the validation issue's goal for the rhomboid rows: mean absolute error in depth and lip height
GOAL_MAPE_PERCENT = 15.0
SAMPLE_ROWS = (("crater depth (um)", "depth_um"), ("crater volume (um^3)", "crater_volume_um3"),
               ("pile-up volume (um^3)", "pileup_volume_um3"), ("pile-up height (um)", "lip_um"),
               ("rebound speed (m/s)", "rebound_speed_mps"))
# The reference model's reported errors against the measured sample means, in percent, of crater
# volume, pile-up volume, crater depth and pile-up height (a comment of the data's
# [non_overlapping] table); the measured means themselves are not in the data.
REPORTED_SAMPLE_ERRORS = {90.0: (6, 15, 17, 17), 30.0: (2, 16, 4, 12)}
# the settings that make a 3D rung's 2D counterpart: all model settings but the third dimension's
_NOT_DIMENSION = tuple(k for k in MODEL_SETTINGS if k not in ("dimension", "slice_layers", "out_of_plane"))


def mass_and_volume(record: dict) -> tuple[list[float], list[float]]:
    """Each member's crater volume (um^3) and erodent mass (kg), over the members that have both."""
    rows = [r for r in member_rows(record)
            if r.get("crater_volume_um3") is not None and r.get("erodent_mass_kg") is not None]
    return [r["crater_volume_um3"] for r in rows], [r["erodent_mass_kg"] for r in rows]


def powder_mean_mass_kg() -> float:
    """The measured alumina powder's mean particle mass, at the density the sample scenes give it."""
    return mean_particle_mass_kg(density=rigid_material("alumina").density)


def is_sample_record(record: dict) -> bool:
    """A record of ``erosim report sample`` (as opposed to an ``erosim validate`` report)."""
    return isinstance(record.get("member_figures"), dict) and "alpha_deg" in record


def forward_count(record: dict, depths_um: tuple[float, float] | None = None) -> tuple[int, int]:
    """Members tumbling forward and members counted, from the member figures; with ``depths_um``
    only the members whose crater depth lies in that range."""
    counts = tumbling_in_range(member_rows(record), *(depths_um or (-math.inf, math.inf)))
    return counts["forward"], counts["members"]


def _num(v) -> str:
    return "-" if v is None else format_figure(v)


def _relative(path: Path, out: Path) -> str:
    """A link from the report at ``out`` to ``path``: relative where both lie under one folder."""
    try:
        return str(Path(path).resolve().relative_to(out.parent.resolve()))
    except ValueError:
        return str(path)


def _verdict(ok: bool | None) -> str:
    return "-" if ok is None else ("met" if ok else "not met")


def rhomboid_errors(report: dict, reference: dict) -> dict:
    """erosim's MAPE and mechanisms over the rows the report ran (the rung's summary), with the
    reference model's MAPE over the same rows."""
    summary = rung_summary(report, reference)
    rows = [r for r in report["rows"] if not r.get("error")]
    out = {"label": summary["label"], "rows": summary["rows"], "cpu_s_total": summary["cpu_s_total"],
           "rim_asymmetry_percent": summary["rim_asymmetry_percent"],
           "mechanisms_right": summary["mechanisms_right"], "mechanisms_judged": summary["mechanisms_measured"]}
    for q, _ in QUANTITIES:
        out[f"{q}_mape"] = summary[f"{q.removesuffix('_um')}_mape_percent"]
        out[f"{q}_mape_reference"] = mape([percent_error(reference.get(r["point"], {}).get(q),
                                                         r.get(f"measured_{q}")) for r in rows])
    return out


def counterpart_2d(reports: list[dict], report: dict) -> dict | None:
    """The 2D report of the same model settings (spacing included) as a 3D one, if given."""
    want = [repr(model_setting(report["settings"], k)) for k in _NOT_DIMENSION]
    for other in reports:
        s = other.get("settings", {})
        if s.get("dimension", 2) == 2 and [repr(model_setting(s, k)) for k in _NOT_DIMENSION] == want:
            return other
    return None


def plot_errors_over_spacing(rungs: list[tuple[str, dict, dict]], path: Path) -> Path | None:
    """Depth and lip MAPE against spacing for the 2D SPH rungs with all their rows run, one line
    per model (the settings but spacing), the goal drawn across; None if no rung qualifies."""
    lines: dict[str, list[tuple[float, dict]]] = {}
    for label, rep, errors in rungs:
        s = rep.get("settings", {})
        if s.get("dimension", 2) != 2 or s.get("fidelity", "sph") != "sph" or s.get("spacing_um") is None \
                or errors["rows"] < len(rep["rows"]):
            continue
        model = label.replace(f", {s['spacing_um']:g} um", "")
        lines.setdefault(model, []).append((float(s["spacing_um"]), errors))
    if not lines:
        return None
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(9, 3.8), sharey=True)
    for ax, (q, name) in zip(axes, QUANTITIES):
        for i, (model, pts) in enumerate(sorted(lines.items())):
            pts = sorted(pts, key=lambda t: t[0])
            ax.plot([h for h, _ in pts], [e[f"{q}_mape"] for _, e in pts], marker="o", color=f"C{i}", label=model)
        ax.axhline(GOAL_MAPE_PERCENT, color="k", lw=0.8, ls="--", label=f"goal {GOAL_MAPE_PERCENT:g} %")
        ref = next((e[f"{q}_mape_reference"] for pts in lines.values() for _, e in pts
                    if e[f"{q}_mape_reference"] is not None), None)
        if ref is not None:
            ax.axhline(ref, color="C1", lw=0.8, ls=":", label="reference model (LS-DYNA SPH)")
        ax.set_xscale("log")
        spacings = sorted({h for pts in lines.values() for h, _ in pts})
        ax.set_xticks(spacings, [f"{h:g}" for h in spacings])
        ax.minorticks_off()
        ax.invert_xaxis()
        ax.set_xlabel("spacing (um)")
        ax.set_title(f"{name}: mean absolute error", fontsize=9)
    axes[0].set_ylabel("MAPE (%)")
    axes[0].legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(path, dpi=140)
    plt.close(fig)
    return path


def _rhomboid_lines(reports: list[tuple[str, dict]], cases_csv, out: Path) -> tuple[list[str], list[tuple]]:
    reference = reference_predictions(cases_csv)
    source, stated = reports[0]
    e = rhomboid_errors(stated, reference)
    label = rung_label(stated.get("settings", {}))
    goals = [("rhomboid rows: crater depth MAPE", f"<= {GOAL_MAPE_PERCENT:g} %", f"{fmt(e['depth_um_mape'], 1)} %",
              f"{fmt(e['depth_um_mape_reference'], 1)} %",
              None if e["depth_um_mape"] is None else e["depth_um_mape"] <= GOAL_MAPE_PERCENT),
             ("rhomboid rows: lip height MAPE", f"<= {GOAL_MAPE_PERCENT:g} %", f"{fmt(e['lip_um_mape'], 1)} %",
              f"{fmt(e['lip_um_mape_reference'], 1)} %",
              None if e["lip_um_mape"] is None else e["lip_um_mape"] <= GOAL_MAPE_PERCENT),
             ("rhomboid rows: mechanism", "every row", f"{e['mechanisms_right']} of {e['mechanisms_judged']}", "-",
              e["mechanisms_judged"] > 0 and e["mechanisms_right"] == e["mechanisms_judged"])]
    rows = sorted(stated["rows"], key=lambda r: r["point"])
    plot = plot_predicted_measured(rows, reference, out.with_name(out.stem + "_rhomboid.png"))
    lines = ["## Single rhomboid impacts on Al6061-T6", "",
             f"The stated rung: {label} (`{source}`), {e['rows']} rows run, nothing tuned per row.", "",
             "| point | v (m/s) | alpha | theta | depth meas. | erosim (err %) | reference model (err %) "
             "| lip meas. | erosim (err %) | reference model (err %) | mechanism meas. | erosim |",
             "| " + " | ".join(["---"] * 12) + " |"]
    for r in rows:
        ref = reference.get(r["point"], {})
        cells = [str(r["point"])] + [fmt(r.get(k, ref.get(k))) for k in ("v_mps", "alpha_deg", "theta_deg")]
        for q, _ in QUANTITIES:
            meas = r.get(f"measured_{q}")
            ours = None if r.get("error") else r.get(q)
            cells += [fmt(meas), f"{fmt(ours)} ({fmt(percent_error(ours, meas), 1)})",
                      f"{fmt(ref.get(q))} ({fmt(percent_error(ref.get(q), meas), 1)})"]
        cells += [r.get("measured_mechanism") or "-", "failed" if r.get("error") else (r.get("mechanism") or "-")]
        lines.append("| " + " | ".join(cells) + " |")
    lines += ["", f"![predicted against measured]({plot.name})", "",
              "### The errors over spacing and dimension", "",
              "Every rung given, the mean absolute errors over the rows it ran (a rung with fewer rows is "
              "not compared on the same set), with the reference model's over the same rows.  Rim asymmetry: "
              "how far the two rims of a normal impact's crater differ (over their mean, averaged over those "
              "rows), the scatter of one lip reading; '-' where the records predate the rims.", "",
              "| rung | spacing (um) | rows | depth MAPE % | reference % | lip MAPE % | reference % "
              "| rim asymmetry % | mechanisms right | CPU s, rows run |",
              "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    summaries = [((rep.get("settings", {}).get("spacing_um") or 0.0), src, rep, rhomboid_errors(rep, reference))
                 for src, rep in reports]

    def order(t):       # the rigid-plastic rung first, then 2D and 3D SPH, each coarse to fine
        s = t[2].get("settings", {})
        return s.get("fidelity", "sph") == "sph", s.get("dimension", 2), -t[0]

    for spacing, src, rep, er in sorted(summaries, key=order):
        lines.append(f"| {er['label']} | {fmt(rep['settings'].get('spacing_um'))} | {er['rows']} | "
                     f"{fmt(er['depth_um_mape'], 1)} | {fmt(er['depth_um_mape_reference'], 1)} | "
                     f"{fmt(er['lip_um_mape'], 1)} | {fmt(er['lip_um_mape_reference'], 1)} | "
                     f"{fmt(er['rim_asymmetry_percent'], 1)} | "
                     f"{er['mechanisms_right']} / {er['mechanisms_judged']} | {fmt(er['cpu_s_total'])} |")
    spacing_plot = plot_errors_over_spacing([(er["label"], rep, er) for _, _, rep, er in summaries],
                                            out.with_name(out.stem + "_spacing.png"))
    if spacing_plot is not None:
        lines += ["", f"![errors over spacing]({spacing_plot.name})"]
    pairs = []
    for _, src, rep, er in summaries:
        if rep.get("settings", {}).get("dimension", 2) == 3:
            twin = counterpart_2d([r for _, _, r, _ in summaries], rep)
            if twin is not None:
                points = {r["point"] for r in rep["rows"] if not r.get("error")}
                same = dict(twin, rows=[r for r in twin["rows"] if r["point"] in points])
                pairs.append((rep, rhomboid_errors(same, reference), er))
    if pairs:
        lines += ["", "3D against 2D at the same settings, on the rows the 3D rung ran:", "",
                  "| 3D rung | rows | depth MAPE %, 3D / 2D | lip MAPE %, 3D / 2D |", "| --- | --- | --- | --- |"]
        for rep, two, three in pairs:
            lines.append(f"| {rung_label(rep['settings'])} | {three['rows']} | {fmt(three['depth_um_mape'], 1)} / "
                         f"{fmt(two['depth_um_mape'], 1)} | {fmt(three['lip_um_mape'], 1)} / "
                         f"{fmt(two['lip_um_mape'], 1)} |")
    lines += ["", "Per row and rung: `docs/fidelity_table.md`; each rung's own report beside its JSON.", ""]
    return lines, goals


def _sample_lines(records: list[tuple[str, dict]], out: Path) -> tuple[list[str], list[tuple]]:
    ref = sample_reference()
    low, high = ref["crater_depths_um"]
    powder = powder_mean_mass_kg()
    records = sorted(records, key=lambda t: (-t[1]["alpha_deg"], t[1].get("seed", 0)))
    names = [sample_name(rec, records) for _, rec in records]
    lines = ["## Isolated impacts of the alumina sample", "",
             f"The generated {ref['particles_per_sample']}-particle sample of the 150 um alumina powder on Al6061-T6 "
             "at 117 +- 6 m/s, one particle a target. Mean (standard error of the mean) over the members done; "
             f"the measured craters were {low:g}-{high:g} um deep. The reference model's means were reported "
             "within " + "; ".join(f"{'/'.join(str(e) for e in errs)} % at {a:g} deg"
                                   for a, errs in REPORTED_SAMPLE_ERRORS.items())
             + " of the measured ones (crater volume, pile-up volume, crater depth, pile-up height); the measured "
             "means are not in the data, so erosim's are read against the measured depth range only.", "",
             "| quantity | " + " | ".join(names) + " |", "| --- | " + " | ".join(["---"] * len(records)) + " |"]
    for label, key in SAMPLE_ROWS:
        cells = []
        for _, rec in records:
            q = rec.get(key) or {}
            se = q.get("se_percent")
            cells.append("-" if q.get("mean") is None else
                         f"{_num(q['mean'])}" + ("" if se is None else f" ({se:.1f} %)"))
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    within = [1.0 - (rec["below_measured_range"] + rec["above_measured_range"]) / rec["members"] if rec["members"]
              else None for _, rec in records]
    lines += ["| craters within the measured depths | " + " | ".join(
                  "-" if w is None else f"{100 * w:.0f} %" for w in within) + " |",
              "| depths under half a spacing / half to one / one or more | " + " | ".join(
                  "{under_half} / {half_to_one} / {one_or_more}".format(**depth_against_spacing(
                      [r["depth_um"] for r in rec["member_figures"].values()], float(rec["spacing_um"])))
                  for _, rec in records) + " |",
              "| tumbling forward | " + " | ".join(f"{100 * rec['fraction_tumbling_forward']:.0f} %"
                                                  + (" (about y: no forward at 90 deg)"
                                                     if is_normal_incidence(rec["alpha_deg"]) else "")
                                                  for _, rec in records) + " |",
              "| tumbling forward by depth: under half a spacing / half to one / one or more | " + " | ".join(
                  _forward_by_depth_cell(rec) for _, rec in records) + " |",
              "| removing material | " + " | ".join(f"{100 * rec['fraction_removing_material']:.0f} %"
                                                   for _, rec in records) + " |",
              "| mean particle mass (ug), against the powder's | " + " | ".join(
                  _mass_cell(rec, powder) for _, rec in records) + " |",
              "| crater volume per unit erodent mass x the powder's mean mass (um^3) | " + " | ".join(
                  _ratio_cell(rec, powder) for _, rec in records) + " |",
              "| members done | " + " | ".join(f"{rec['members']} of {rec['members_planned']}"
                                              for _, rec in records) + " |",
              "| spacing (um) | " + " | ".join(f"{rec['spacing_um']:g}" for _, rec in records) + " |",
              "| wall s a member | " + " | ".join(
                  _num((rec.get("wall_seconds_per_member") or {}).get("mean")) for _, rec in records) + " |",
              ""]
    lines += _mass_lines([rec for _, rec in records], powder)
    lines += _pooled_tumbling_lines([rec for _, rec in records])
    for (src, rec), name in zip(records, names):
        md = Path(src).with_suffix(".md")
        lines += [f"{name}: [{md.name}]({_relative(md, out)}), distributions:", "",
                  f"![{name}]({_relative(md.with_suffix('.png'), out)})", ""]
    goals = []
    for (_, rec), name in zip(records, names):
        if abs(rec["alpha_deg"] - 30.0) < 1e-9:
            # a sample part way is a figure to watch, judged once all its members are in
            done = is_complete(rec)
            partial = "" if done else f"; {rec['members']} of {rec['members_planned']} members done, judged when all are"
            for which, depths in (("", None), (f", craters {low:g}-{high:g} um deep", (low, high))):
                k, n = forward_count(rec, depths)
                p = binomtest(k, n, REPORTED_FORWARD_AT_30).pvalue if n else None
                goals.append((f"sample at {name}: tumbling forward{which}",
                              f"about {100 * REPORTED_FORWARD_AT_30:.0f} % (reported; verdict: binomial test at "
                              "P = 0.05)", f"{k} of {n}, {100 * k / n:.0f} % (P = {p:.2g}{partial})" if n else "-",
                              f"{100 * REPORTED_FORWARD_AT_30:.0f} %", None if p is None or not done else p >= 0.05))
    for (_, rec), w, name in zip(records, within, names):
        goals.append((f"sample at {name}: craters {low:g}-{high:g} um deep", "as measured",
                      "-" if w is None else f"{100 * w:.0f} % within", "-", None))
    for angle in dict.fromkeys(rec["alpha_deg"] for _, rec in records):
        same = [rec for _, rec in records if rec["alpha_deg"] == angle]
        goals.append(agreement_goal(same, int(ref["samples"])))
        if len(same) > 1:
            goals.append(ratio_agreement_goal(same, int(ref["samples"]), powder))
    return lines, goals


def _mass_cell(record: dict, powder: float) -> str:
    """'5.02 (+1.4 %)': the mean erodent mass of the members done, in ug, and how far it lies from the
    powder's mean particle mass ``powder`` (kg)."""
    _, masses = mass_and_volume(record)
    if not masses:
        return "-"
    mean = sum(masses) / len(masses)
    return f"{mean * 1e9:.2f} ({100 * (mean / powder - 1):+.1f} %)"


def _ratio_cell(record: dict, powder: float) -> str:
    """The ratio estimate of the mean crater volume and its standard error, '-' below two members."""
    volumes, masses = mass_and_volume(record)
    if len(volumes) < 2:
        return "-"
    r = ratio_estimate(volumes, masses, powder)
    return _num(r["mean"]) + ("" if r["se_percent"] is None else f" ({r['se_percent']:.1f} %)")


def _mass_lines(records: list[dict], powder: float) -> list[str]:
    """How closely crater volume follows the particle's mass over all the samples' members of each
    angle, which says how much of the spread of sample means is the luck of the particles drawn."""
    parts = []
    for angle in dict.fromkeys(rec["alpha_deg"] for rec in records):
        pairs = [mass_and_volume(rec) for rec in records if rec["alpha_deg"] == angle]
        v = np.concatenate([p[0] for p in pairs])
        m = np.concatenate([p[1] for p in pairs])
        if len(v) < 3 or np.std(v) == 0 or np.std(m) == 0:
            continue
        r = float(np.corrcoef(m, v)[0, 1])
        parts.append(f"{r:.2f} at {angle:g} deg ({len(v)} members; the mass accounts for {100 * r * r:.0f} % of the "
                     "spread of crater volumes)")
    if not parts:
        return []
    return [f"Crater volume against particle mass, correlation over the samples' members: {'; '.join(parts)}. "
            "A sample that drew heavier particles than the powder's mean (the row of particle masses) has larger "
            "craters on average for that reason alone. The ratio estimate, the sample's crater volume per unit "
            f"erodent mass times the powder's mean particle mass ({powder * 1e9:.2f} ug: the mean "
            "area and thickness of the powder data times the density), takes that out; what spread is left comes "
            "from the shapes, orientations and speeds drawn.", ""]


def _forward_by_depth_cell(record: dict) -> str:
    """'k/n / k/n / k/n': members tumbling forward of those in each depth band; '-' at 90 deg."""
    if is_normal_incidence(record["alpha_deg"]):
        return "-"
    bands = tumbling_against_depth(member_rows(record), float(record["spacing_um"]))
    return " / ".join(f"{bands[b]['forward']}/{bands[b]['members']}" for b in DEPTH_BANDS)


def _pooled_tumbling_lines(records: list[dict]) -> list[str]:
    """For each oblique angle and spacing with more than one sample: tumbling forward against
    crater depth over all their members, and the two senses' turns and contact episodes, so
    that where the backward tumblers lie is read off the samples together."""
    groups: dict[tuple[float, float], list[dict]] = {}
    for rec in records:
        if not is_normal_incidence(rec["alpha_deg"]):
            groups.setdefault((rec["alpha_deg"], float(rec["spacing_um"])), []).append(rec)
    lines = []
    for (angle, h), recs in groups.items():
        if len(recs) < 2:
            continue
        rows = [r for rec in recs for r in member_rows(rec)]
        text = describe_tumbling_by_depth(tumbling_against_depth(rows, h), tumbling_senses_compared(rows))
        lines += [f"Tumbling at {angle:g} deg over the {len(recs)} samples ({len(rows)} members, {h:g} um "
                  f"spacing), forward against crater depth: {text}", ""]
    return lines


def sample_name(record: dict, records: list[tuple[str, dict]]) -> str:
    """'30 deg', or '30 deg, seed 2' where another record has the same angle."""
    same = [r for _, r in records if r["alpha_deg"] == record["alpha_deg"]]
    return f"{record['alpha_deg']:g} deg" + (f", seed {record.get('seed')}" if len(same) > 1 else "")


def _spread(means: list[float]) -> float:
    """Largest over smallest less one; infinite beside a zero mean."""
    return max(means) / min(means) - 1.0 if min(means) > 0 else float("inf")


def _judged(samples: list[dict], wanted: int) -> bool:
    """Whether an agreement goal gets its verdict: ``wanted`` samples given and all of them complete."""
    return all(is_complete(r) for r in samples) and len(samples) >= wanted


def agreement_goal(samples: list[dict], wanted: int) -> tuple:
    """The goal that ``wanted`` independent samples of one angle agree in mean crater volume within
    SAMPLE_AGREEMENT: the spread of their means (largest over smallest less one) where two or more
    are given, judged once ``wanted`` complete ones are, with whether the means differ by more than
    the members' spread explains (means_differ_p) and their pooled mean; with one, the bootstrap's
    figures."""
    angle = samples[0]["alpha_deg"]
    goal = (f"{wanted} samples at {angle:g} deg: mean crater volumes agree",
            f"within {100 * SAMPLE_AGREEMENT:g} % (largest over smallest)")
    if len(samples) == 1:
        b = samples[0].get("sampling_crater_volume")
        text = "-" if not b else (
            f"one sample run; {wanted} samples of {b['size']} would agree within {b['median_spread_percent']:.0f} % half the "
            f"time, within {b['tolerance_percent']:g} % in {100 * b['fraction_within_tolerance']:.0f} % of draws "
            "(bootstrap)")
        return (*goal, text, "-", None)
    stats = [r["crater_volume_um3"] for r in samples]
    means = [v["mean"] for v in stats]
    spread = _spread(means)
    sds = [v.get("sd") or 0.0 for v in stats]
    sizes = [v.get("n") or r["members"] for v, r in zip(stats, samples)]
    p = means_differ_p(means, sds, sizes)
    noise = "" if p is None else (f"; {'beyond' if p < 0.05 else 'within'} sampling noise (Welch ANOVA, P = {p:.2g})")
    pooled = pooled_mean(means, sds, sizes)
    together = ("" if not pooled or pooled["se_percent"] is None else
                f"; together: {format_figure(pooled['mean'])} um^3 over {pooled['n']} members (se {pooled['se_percent']:.1f} %)")
    text = (", ".join(f"seed {r.get('seed')}: {format_figure(m)} um^3 ({r['members']} of {r['members_planned']})"
                      for r, m in zip(samples, means)) + f"; spread {100 * spread:.1f} %" + noise + together)
    return (*goal, text, "-", (spread <= SAMPLE_AGREEMENT) if _judged(samples, wanted) else None)


def ratio_agreement_goal(samples: list[dict], wanted: int, powder: float) -> tuple:
    """The agreement goal on the samples' ratio estimates (crater volume per unit erodent mass
    times the powder's mean particle mass) in place of their plain means: what samples would give
    whose particles' mean mass were the powder's.  With the bootstrap of the members of all the
    samples together: how often ``wanted`` samples of that size would have estimates this close.
    ``powder``: the powder's mean particle mass (kg, :func:`powder_mean_mass_kg`)."""
    angle = samples[0]["alpha_deg"]
    goal = (f"{wanted} samples at {angle:g} deg: mean crater volumes agree, each per unit erodent mass (ratio "
            "estimate)", f"within {100 * SAMPLE_AGREEMENT:g} % (largest over smallest)")
    pairs = [mass_and_volume(r) for r in samples]
    if any(len(v) < 2 for v, _ in pairs):
        return (*goal, "-", "-", None)
    estimates = [ratio_estimate(v, m, powder) for v, m in pairs]
    means = [e["mean"] for e in estimates]
    spread = _spread(means)
    size = max(r["members_planned"] for r in samples)
    boot = spread_of_sample_means([x for v, _ in pairs for x in v], samples=wanted, size=size,
                                  tolerance=SAMPLE_AGREEMENT, auxiliary=[x for _, m in pairs for x in m])
    text = (", ".join(f"seed {r.get('seed')}: {format_figure(e['mean'])} um^3 (se {e['se_percent']:.1f} %; its "
                      f"particles {100 * (e['auxiliary_sample_mean'] / powder - 1):+.1f} % on the powder's mean mass)"
                      for r, e in zip(samples, estimates))
            + f"; spread {100 * spread:.1f} %; {wanted} samples of {size} within {boot['tolerance_percent']:g} % in "
              f"{100 * boot['fraction_within_tolerance']:.0f} % of draws (bootstrap of the "
              f"{sum(len(v) for v, _ in pairs)} members; {boot['median_spread_percent']:.0f} % apart half the time)")
    return (*goal, text, "-", (spread <= SAMPLE_AGREEMENT) if _judged(samples, wanted) else None)


def markdown(reports: list[tuple[str, dict]], records: list[tuple[str, dict]], cases_csv, out,
             title: str | None = None) -> Path:
    """Write the validation report (and its plot) to ``out``; ``reports`` and ``records`` are
    (shown source, JSON) pairs of validate reports and sample records."""
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    sources = [src for src, _ in reports] + [src for src, _ in records]
    sections, goals = [], []
    if reports:
        lines, g = _rhomboid_lines(reports, cases_csv, out)
        sections += lines
        goals += g
    else:
        goals.append(("rhomboid rows: depth, lip, mechanism", "see the goals", "no validate report given", "-", None))
    if records:
        lines, g = _sample_lines(records, out)
        sections += lines
        goals += g
    else:
        goals.append(("isolated impacts of the sample", "see the goals", "no sample record given", "-", None))
    goals.append(("overlapping impacts: erosion rate against angle", "maximum at 30 deg (measured)",
                  "no record: a cluster run (docs/scenes.md)", "within 7 % of measured on average (reported)", None))
    lines = [f"# {title or 'Validation of erosim against the reference study'}", "",
             "Generated by `erosim report overview RECORD ... -o " + shown_path(out) + "` (`make validation-report`) "
             "from the records listed at the end; it runs nothing.", "",
             "## Goals", "",
             "| goal | target | erosim | reference model | verdict |", "| --- | --- | --- | --- | --- |"]
    for goal, target, ours, theirs, ok in goals:
        lines.append(f"| {goal} | {target} | {ours} | {theirs} | {_verdict(ok)} |")
    lines += ["", "A verdict is given where the goal is a number erosim's figure can be held to; the others are "
              "figures to read against the measurement.", ""]
    sections += ["## Records", "", *(f"- `{src}`" for src in sources), ""]
    write_text_atomic(out, "\n".join(lines + sections))
    return out
