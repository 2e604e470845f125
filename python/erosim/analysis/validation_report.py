"""A validation report in Markdown from an `erosim validate` JSON report: predicted against
measured per row, the reference study's own model beside ours, mean absolute percentage errors
and the plots (PNG beside the Markdown)."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

QUANTITIES = (("depth_um", "crater depth (um)"), ("lip_um", "lip height (um)"))
# the settings of a report that define the model its rows ran (a resumed report must share them;
# reports that differ only in spacing_um form a spacing ladder)
MODEL_SETTINGS = ("fidelity", "spacing_um", "dimension", "slice_layers", "out_of_plane", "rate_model",
                  "artificial_stress", "thermal_softening", "damage", "friction", "target_materials", "materials_file",
                  "contact_surface", "coarse_factor", "fine_depth_scales")


AT_REST_LEGEND = ("  (at rest): the erodent stayed in its crater with under rest_fraction of its launch energy, "
                  "and the run ended there (fix erodent at_rest).")


def model_setting(settings: dict, key: str):
    """A model setting of a report; reports written before a setting existed get its value then
    (a 3D report without out_of_plane ran a periodic slice; an SPH report without contact_surface
    ran the face-plane contact, the only one fix erodent had until the setting was recorded, and
    one without artificial_stress ran none)."""
    value = settings.get(key)
    if key == "out_of_plane" and value is None and settings.get("dimension") == 3:
        return "periodic"
    if key == "contact_surface" and value is None and settings.get("fidelity", "sph") == "sph":
        return "planes"
    if key == "artificial_stress" and value is None and settings.get("fidelity", "sph") == "sph":
        return 0.0      # reports from before --artificial-stress (666c8c9) ran without it
    if key == "coarse_factor" and value is None and settings.get("fidelity", "sph") == "sph":
        return 1        # reports from before --coarse-factor ran uniform targets
    return value


def reference_predictions(cases_csv: str | Path) -> dict[int, dict]:
    """The sim_depth_um / sim_lip_um columns (the reference study's LS-DYNA SPH), by point."""
    out = {}
    with open(cases_csv, newline="") as fh:
        for row in csv.DictReader(line for line in fh if not line.lstrip().startswith("#")):
            def num(key):
                value = row.get(key)
                return float(value) if value not in (None, "") else None

            out[int(float(row["point"]))] = {"depth_um": num("sim_depth_um"), "lip_um": num("sim_lip_um"),
                                             "v_mps": num("v_mps"), "alpha_deg": num("alpha_deg"),
                                             "theta_deg": num("theta_deg")}
    return out


def percent_error(pred, meas):
    return None if pred is None or meas in (None, 0.0) else 100.0 * (pred - meas) / meas


def is_mirror_symmetric(case: dict) -> bool:
    """A row whose impact is mirror-symmetric about the target normal: normal incidence
    (alpha 90 deg) with the long diagonal along the normal (theta 0)."""
    alpha, theta = case.get("alpha_deg"), case.get("theta_deg")
    return alpha is not None and theta is not None and float(alpha) == 90.0 and float(theta) == 0.0


def rim_asymmetry_percent(row: dict, case: dict) -> float | None:
    """How far a symmetric impact's two rims differ, |front - rear| over their mean (%): by
    symmetry they would be equal, so this is the scatter of one lip reading at the run's
    resolution.  None where the impact is not mirror-symmetric (the rims differ by the physics)
    and where a rim is missing."""
    front, rear = row.get("lip_front_um"), row.get("lip_rear_um")
    if front is None or rear is None or not is_mirror_symmetric(case) or front + rear <= 0.0:
        return None
    return 100.0 * abs(front - rear) / (0.5 * (front + rear))


def mape(errors):
    vals = [abs(e) for e in errors if e is not None]
    return float(np.mean(vals)) if vals else None


def fmt(x, digits=0):
    return "-" if x is None else f"{x:.{digits}f}"


def plot_predicted_measured(rows, reference, path: Path) -> Path:
    """Depth and lip, predicted against measured per row, erosim's and the reference model's."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(9, 4))
    for ax, (q, label) in zip(axes, QUANTITIES):
        meas = [r.get(f"measured_{q}") for r in rows]
        ours = [r.get(q) for r in rows]
        ref = [reference.get(r["point"], {}).get(q) for r in rows]
        pts = [(m, o, f, r["point"]) for m, o, f, r in zip(meas, ours, ref, rows) if m is not None]
        if not pts:
            ax.set_visible(False)
            continue
        top = 1.15 * max(max(m, o or 0, f or 0) for m, o, f, _ in pts)
        ax.plot([0, top], [0, top], color="0.6", lw=0.8, ls="--")
        ax.scatter([m for m, o, _, _ in pts if o is not None], [o for _, o, _, _ in pts if o is not None],
                   label="erosim", color="C0", zorder=3)
        ax.scatter([m for m, _, f, _ in pts if f is not None], [f for _, _, f, _ in pts if f is not None],
                   label="reference model (LS-DYNA SPH)", color="C1", marker="s", zorder=2)
        for m, o, _, p in pts:
            if o is not None:
                ax.annotate(str(p), (m, o), textcoords="offset points", xytext=(4, 3), fontsize=7)
        ax.set_xlim(0, top)
        ax.set_ylim(0, top)
        ax.set_xlabel(f"measured {label}")
        ax.set_ylabel(f"predicted {label}")
        ax.legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    fig.savefig(path, dpi=140)
    plt.close(fig)
    return path


def shown_path(path: str | Path) -> str:
    """A path as a reader of the report can follow it: relative to the working directory (the
    checkout, where the reports are made) when it lies inside it, else as given."""
    p = Path(path)
    try:
        return str(p.resolve().relative_to(Path.cwd().resolve()))
    except ValueError:
        return str(path)


def rim_lines(rows: list[dict], reference: dict) -> list[str]:
    """The two rims of each crater (front: the side the erodent flies towards, +x at normal
    incidence), with a symmetric impact's rim asymmetry, the scatter of one lip reading; none for
    reports whose rows predate the rims."""
    rimmed = [r for r in rows if r.get("lip_front_um") is not None and r.get("lip_rear_um") is not None]
    if not rimmed:
        return []
    lines = ["## The two rims", "",
             "The lip height is the higher of a crater's two rims.  At normal incidence with the "
             "diagonal along the normal (theta 0) the two would stand equally high by symmetry, so their "
             "difference is the scatter of one lip reading at this resolution: a lip error within it cannot "
             "be told from that scatter.", "",
             "| point | alpha | lip meas. | front rim | rear rim | rim asymmetry % |",
             "| --- | --- | --- | --- | --- | --- |"]
    for r in rimmed:
        alpha = r.get("alpha_deg", reference.get(r["point"], {}).get("alpha_deg"))
        lines.append(f"| {r['point']} | {fmt(alpha)} | {fmt(r.get('measured_lip_um'))} | {fmt(r['lip_front_um'], 1)} "
                     f"| {fmt(r['lip_rear_um'], 1)} | {fmt(r.get('rim_asymmetry_percent'), 1)} |")
    asym = [r["rim_asymmetry_percent"] for r in rimmed if r.get("rim_asymmetry_percent") is not None]
    if asym:
        lines += ["", f"Rim asymmetry of the symmetric impacts: {np.mean(asym):.1f} % on average over "
                  f"{len(asym)} rows (largest {max(asym):.1f} %)."]
    return lines + [""]


def reported_lip(lip_um: float | None) -> float | None:
    """The lip height a report row carries: None where nothing piled up (a lip of 0)."""
    return lip_um if lip_um is not None and lip_um > 0 else None


def stopped_part_way(row: dict) -> bool:
    """A failed row of a validate report whose run was started and stopped (a guard, a fault, a
    kill), not one still running or never run (their errors begin "not run")."""
    return bool(row.get("error") and row.get("run_dir") and not str(row["error"]).startswith("not run"))


def stopped_figures(row: dict) -> bool:
    """A failed row that carries its last dump's figures (erosim validate's ``last_frame``)."""
    return bool(row.get("error") and row.get("last_frame")) and "error" not in row["last_frame"]


def stop_cause(reason: str | None) -> str:
    """The stop reason shortened for a table cell: the guard's name and what it saw."""
    if not reason:
        return "killed or timed out (no ERROR line)"
    text = reason.removeprefix("ERROR:").strip()
    return text.split(", although")[0].split(" (src/")[0].replace("|", "/")


def stopped_lines(rows: list[dict]) -> list[str]:
    """The rows a guard, a fault or a kill stopped part way, as they stood at their last dump
    (erosim validate's ``last_frame``); none where every row finished."""
    stopped = [r for r in rows if stopped_figures(r)]
    if not stopped:
        return []
    lines = ["## Rows stopped before their end", "",
             "These runs stopped part way.  Each is measured as it stood at its last complete dump "
             "(`erosim analyze RUN --last-frame`).  A crater measured while the erodent is still in "
             "contact may have been still growing.  These figures are not in the means above.", "",
             "| point | stopped at (us) | why | erodent | depth meas. | depth then | err % | lip meas. | lip then "
             "| err % | mechanism then |", "| " + " | ".join(["---"] * 11) + " |"]
    for r in stopped:
        lf = r["last_frame"]
        erodent = ("in contact" if lf.get("erodent_in_contact") else "free") + f", {fmt(lf.get('erodent_speed_mps'), 1)} m/s"
        lines.append(f"| {r['point']} | {fmt(lf.get('frame_time_us'), 1)} | {stop_cause(lf.get('stop_reason'))} "
                     f"| {erodent} | {fmt(r.get('measured_depth_um'))} | {fmt(lf.get('depth_um'), 1)} "
                     f"| {fmt(lf.get('error_percent_depth_um'), 1)} | {fmt(r.get('measured_lip_um'))} "
                     f"| {fmt(lf.get('lip_um'), 1)} | {fmt(lf.get('error_percent_lip_um'), 1)} "
                     f"| {lf.get('mechanism') or '-'} |")
    return lines + [""]


def markdown(report: dict, cases_csv: str | Path, out: str | Path, title: str | None = None) -> Path:
    """Write the Markdown report (and its plot) to ``out``; returns its path."""
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    rows = sorted(report["rows"], key=lambda r: r["point"])
    reference = reference_predictions(cases_csv)
    settings = report.get("settings", {})
    plot = plot_predicted_measured(rows, reference, out.with_suffix(".png"))
    lines = [f"# {title or 'Validation: single rhomboid impacts on Al6061-T6'}", "",
             f"Generated by `erosim report validation` from the `erosim validate` report; cases "
             f"`{shown_path(settings.get('cases', cases_csv))}`.", "",
             "Settings: " + ", ".join(f"{k} = {model_setting(settings, k)}" for k in
                                      ("dimension", "out_of_plane", "slice_layers", "spacing_um", "rate_model",
                                       "artificial_stress", "thermal_softening", "damage", "friction",
                                       "contact_surface", "fidelity")
                                      if model_setting(settings, k) is not None) + ".", "",
             "| point | v (m/s) | alpha | theta | depth meas. | depth erosim | err % | depth ref. | err % "
             "| lip meas. | lip erosim | err % | lip ref. | err % | mechanism meas. | mechanism erosim | f_ab | tumbling | CPU s |",
             "| " + " | ".join(["---"] * 19) + " |"]
    errs = {q: {"ours": [], "ref": []} for q, _ in QUANTITIES}
    right = 0
    for r in rows:
        ref = reference.get(r["point"], {})
        cells = [str(r["point"])] + [fmt(r.get(k, ref.get(k))) for k in ("v_mps", "alpha_deg", "theta_deg")]
        for q, _ in QUANTITIES:
            meas = r.get(f"measured_{q}")
            e_ours, e_ref = percent_error(r.get(q), meas), percent_error(ref.get(q), meas)
            errs[q]["ours"].append(e_ours)
            # the reference model over the rows this report ran, so the two means share their rows
            errs[q]["ref"].append(None if r.get("error") else e_ref)
            cells += [fmt(meas), fmt(r.get(q)), fmt(e_ours, 1), fmt(ref.get(q)), fmt(e_ref, 1)]
        right += int(not r.get("error") and r.get("measured_mechanism") == r.get("mechanism"))
        cells += [r.get("measured_mechanism") or "-", r.get("mechanism") or "-", fmt(r.get("cutting_fraction"), 2),
                  (r.get("tumbling") or "-") + (" (at rest)" if r.get("erodent_at_rest") else ""), fmt(r.get("cpu_s"))]
        lines.append("| " + " | ".join(cells) + " |")
    lines += ["", "| mean absolute error (%) | erosim | reference model |", "| --- | --- | --- |"]
    for q, label in QUANTITIES:
        lines.append(f"| {label} | {fmt(mape(errs[q]['ours']), 1)} | {fmt(mape(errs[q]['ref']), 1)} |")
    ran = [r for r in rows if not r.get("error")]
    missing = f" ({len(rows) - len(ran)} not run or failed: the means are over the rows run)" if len(ran) < len(rows) else ""
    lines += ["", f"Mechanism right in {right} of {len(ran)} rows{missing}.  Total CPU time "
              f"{fmt(sum(r.get('cpu_s') or 0.0 for r in rows))} s.", "",
              "f_ab: the crater's degree of micro-cutting, chip mass over crater mass; a crater that lost "
              "chips is a chip-separation one from 0.5 (docs/analysis.md)." + AT_REST_LEGEND * any(
                  r.get("erodent_at_rest") for r in rows), "",
              f"![predicted against measured]({plot.name})", ""]
    lines += rim_lines(rows, reference)
    lines += stopped_lines(rows)
    if report.get("notes"):
        # a record's notes: paragraphs, or one paragraph as a bare string (hand-written records)
        notes = report["notes"]
        lines += ["## Notes", "", *([notes] if isinstance(notes, str) else notes), ""]
    out.write_text("\n".join(lines))
    return out
