"""The fidelity-ladder table: several `erosim validate` reports of the same rows (one per rung:
rigid-plastic, 2D SPH, 3D thin slice, ... at their spacings) side by side, per row and in
summary -- depth and lip against the measurement, mechanism, tumbling sense and CPU cost --
so that a user sees what each rung costs and how wrong it is.

The measured tumbling sense is not a column of the data; it follows from the measured
mechanism as ``physics.md`` (section 1) states it: an oblique impact that piles up a lip rolled
forward, one that machined a chip rotated backward; a square at normal incidence, corner first
(alpha = 90, theta = 0), is symmetric and does not tumble."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .convergence import richardson
from .validation_report import (MODEL_SETTINGS, QUANTITIES, fmt, is_mirror_symmetric, mape, model_setting,
                                percent_error, reference_predictions, rim_asymmetry_percent, stopped_figures)

SENSE_OF_MECHANISM = {"pile-up": "forward", "chip separation": "backward"}


def rung_label(settings: dict) -> str:
    """A short name of the rung a report was made with, from its settings."""
    if settings.get("fidelity") == "rigid-plastic":
        return "rigid-plastic 2D"
    dim = settings.get("dimension", 2)
    if dim == 2:
        where = "SPH 2D"
    elif model_setting(settings, "out_of_plane") == "free":
        where = "SPH full 3D"
    else:
        where = f"SPH 3D slice ({settings.get('slice_layers', '?')} layers)"
    spacing = settings.get("spacing_um")
    rate = settings.get("rate_model")
    text = where + (f", {spacing:g} um" if spacing is not None else "")
    eps = settings.get("artificial_stress") or 0.0
    text += f", artificial stress {eps:g}" if eps > 0 else ""
    text += ", plane contact" if model_setting(settings, "contact_surface") == "planes" else ""
    factor = model_setting(settings, "coarse_factor")
    if factor not in (None, 1):
        text += f", graded x{factor} below {settings.get('fine_depth_scales'):g} crater scales"
    return text + (f", {rate} rate" if rate not in (None, "cowper_symonds", "reference") else "")


def expected_tumbling(case: dict, mechanism: str | None) -> str | None:
    """The sense the measured mechanism implies (module docstring), None where it says nothing."""
    if is_mirror_symmetric(case):
        return "none"
    return SENSE_OF_MECHANISM.get(mechanism or "")


def rung_summary(report: dict, reference: dict) -> dict:
    """Depth and lip MAPE, mechanisms and tumbling senses right, CPU seconds of one rung."""
    rows = [r for r in report["rows"] if not r.get("error")]      # failed or not run: no row
    errors = {q: mape([percent_error(r.get(q), r.get(f"measured_{q}")) for r in rows]) for q, _ in QUANTITIES}
    mech = [r for r in rows if r.get("measured_mechanism")]
    senses = [(r.get("tumbling"), expected_tumbling(reference.get(r["point"], {}), r.get("measured_mechanism")))
              for r in rows]
    judged = [(got, want) for got, want in senses if want is not None]
    cpu = [float(r["cpu_s"]) for r in rows if r.get("cpu_s") is not None]
    asymmetry = [rim_asymmetry_percent(r, reference.get(r["point"], {})) for r in rows]
    asymmetry = [a for a in asymmetry if a is not None]
    return {"label": rung_label(report.get("settings", {})), "rows": len(rows),
            "depth_mape_percent": errors["depth_um"], "lip_mape_percent": errors["lip_um"],
            # the scatter of one lip reading: how far a symmetric crater's two rims differ
            "rim_asymmetry_percent": float(np.mean(asymmetry)) if asymmetry else None,
            "rim_asymmetry_rows": len(asymmetry),
            "mechanisms_right": sum(r.get("mechanism") == r.get("measured_mechanism") for r in mech),
            "mechanisms_measured": len(mech),
            "tumbling_right": sum(got == want for got, want in judged), "tumbling_judged": len(judged),
            "cpu_s_total": float(np.sum(cpu)) if cpu else None,
            "cpu_s_median_row": float(np.median(cpu)) if cpu else None}


def spacing_ladders(reports: list[dict]) -> list[list[int]]:
    """The SPH reports that differ only in their spacing (same dimension, rate model, artificial
    stress, ... : MODEL_SETTINGS), three spacings or more: indices into reports, finest first."""
    groups: dict[tuple, dict[float, int]] = {}
    for i, rep in enumerate(reports):
        s = rep.get("settings", {})
        if s.get("fidelity", "sph") != "sph" or s.get("spacing_um") is None:
            continue
        key = tuple(repr(model_setting(s, k)) for k in MODEL_SETTINGS if k != "spacing_um")
        groups.setdefault(key, {}).setdefault(float(s["spacing_um"]), i)     # the first report of a spacing
    return [[by_h[h] for h in sorted(by_h)] for by_h in groups.values() if len(by_h) >= 3]


def row_convergence(reports: list[dict], ladder: list[int], point: int, quantity: str) -> dict | None:
    """One row's quantity over a spacing ladder: its values by spacing (None where a rung did not
    run the row) and the Richardson estimate of the three finest spacings that ran it (None
    where the convergence is not regular: erosim.analysis.convergence.richardson)."""
    values = []
    for i in ladder:
        row = next((r for r in reports[i]["rows"] if r.get("point") == point and not r.get("error")), None)
        values.append(None if row is None else row.get(quantity))
    known = [(float(reports[i]["settings"]["spacing_um"]), v) for i, v in zip(ladder, values) if v is not None]
    if not known:
        return None
    estimate = richardson(np.array([h for h, _ in known]), np.array([v for _, v in known])) if len(known) >= 3 else None
    return {"values": values, "richardson": estimate}


def _convergence_lines(reports: list[dict], points: list[int], by_point) -> list[str]:
    """The section on spacing ladders: per row and quantity, the value at each spacing and the
    Richardson estimate with its observed order and its error against the measurement."""
    ladders = spacing_ladders(reports)
    if not ladders:
        return []
    lines = ["## Convergence with spacing", "",
             "Rungs that differ only in their spacing; the estimate is the Richardson extrapolation of the three "
             "finest spacings that ran the row where their differences keep one sign and the observed order lies in "
             "[0.25, 8] (`erosim.analysis.convergence.richardson`), else none.", ""]
    for ladder in ladders:
        spacings = [f"{reports[i]['settings']['spacing_um']:g} um" for i in ladder]
        model = rung_label({**reports[ladder[0]].get("settings", {}), "spacing_um": None})
        lines += [f"{model}: " + ", ".join(spacings) + ".", "",
                  "| point | quantity | " + " | ".join(spacings) + " | estimate (order) | measured | estimate error % |",
                  "| " + " | ".join(["---"] * (5 + len(ladder))) + " |"]
        for p in points:
            for q, label in QUANTITIES:
                c = row_convergence(reports, ladder, p, q)
                if c is None or sum(v is not None for v in c["values"]) < 2:
                    continue                  # one spacing says nothing about convergence
                meas = _measured(by_point, p, f"measured_{q}")
                est = c["richardson"]
                cells = [str(p), label.split(" (")[0]] + [fmt(v) if v is not None else "-" for v in c["values"]]
                cells += [f"{fmt(est['extrapolated'])} ({fmt(est['order'], 2)})" if est else "none", fmt(meas),
                          fmt(percent_error(est["extrapolated"], meas), 0) if est else "-"]
                lines.append("| " + " | ".join(cells) + " |")
        lines.append("")
    return lines


def _rims(summary: dict) -> str:
    if summary["rim_asymmetry_percent"] is None:
        return "-"
    return f"{fmt(summary['rim_asymmetry_percent'], 1)} ({summary['rim_asymmetry_rows']})"


def _measured(by_point: list[dict], point: int, key: str):
    """A measured column of a row, from the first report that ran it (they all carry the same)."""
    return next((bp[point].get(key) for bp in by_point if point in bp), None)


def markdown(reports: list[dict], sources: list[str], cases_csv: str | Path, out: str | Path) -> Path:
    """Write the table (Markdown) comparing the rungs; returns its path."""
    if not reports:
        raise ValueError("erosim report fidelity: give at least one validate report")
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    reference = reference_predictions(cases_csv)
    summaries = [rung_summary(r, reference) for r in reports]
    labels = [s["label"] for s in summaries]
    by_point = [{r["point"]: r for r in rep["rows"] if not r.get("error")} for rep in reports]
    # rows stopped part way, measured at their last dump (erosim validate's last_frame)
    stopped = [{r["point"]: r["last_frame"] for r in rep["rows"] if stopped_figures(r)}
               for rep in reports]
    points = sorted(set().union(*by_point))
    shown = sorted(set(points).union(*stopped))          # the per-row tables: stopped rows too
    every_row = [{r["point"]: r for r in rep["rows"]} for rep in reports]   # their measured columns
    lines = ["# Fidelity ladder on the validation rows", "",
             "Generated by `erosim report fidelity` from these `erosim validate` reports:", ""]
    lines += [f"- {label}: `{src}`" for label, src in zip(labels, sources)]
    lines += ["", "## Summary", "",
              "| rung | rows run | depth MAPE % | lip MAPE % | rim asymmetry % (rows) | mechanisms right "
              "| tumbling right | CPU s, rows run | CPU s, median row |",
              "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for s in summaries:
        lines.append(f"| {s['label']} | {s['rows']} | {fmt(s['depth_mape_percent'], 1)} | "
                     f"{fmt(s['lip_mape_percent'], 1)} | {_rims(s)} | {s['mechanisms_right']} / "
                     f"{s['mechanisms_measured']} | {s['tumbling_right']} / {s['tumbling_judged']} | {fmt(s['cpu_s_total'], 1)} | {fmt(s['cpu_s_median_row'], 2)} |")
    ref_errs = {q: [percent_error(reference.get(p, {}).get(q), _measured(by_point, p, f"measured_{q}"))
                    for p in points] for q, _ in QUANTITIES}
    lines += ["", f"The reference study's own model (LS-DYNA SPH, the `sim_*` columns): depth MAPE "
              f"{fmt(mape(ref_errs['depth_um']), 1)} %, lip MAPE {fmt(mape(ref_errs['lip_um']), 1)} %.",
              "Errors and counts are over the rows each rung ran (a failed or stopped row is left out), "
              "so rungs with fewer rows are not compared on the same set; in the tables below a row that "
              "stopped part way shows in brackets what it read at its last dump.",
              "Rim asymmetry: at normal incidence with the diagonal along the normal a crater's two rims "
              "would stand equally high, so how far they differ (over their mean, averaged over those rows) is "
              "the scatter of one lip reading; '-' where the records predate the rims.",
              "Tumbling is judged against the sense the measured mechanism implies (pile-up: forward, "
              "chip: backward, normal incidence: none; `erosim.analysis.fidelity_table`).", ""]
    for q, label in QUANTITIES:
        lines += [f"## {label[0].upper() + label[1:]}, error against the measurement in %", "",
                  "| point | measured | reference model | " + " | ".join(labels) + " |",
                  "| " + " | ".join(["---"] * (3 + len(labels))) + " |"]
        for p in shown:
            meas = _measured(every_row, p, f"measured_{q}")
            ref = reference.get(p, {}).get(q)
            cells = [str(p), fmt(meas), f"{fmt(ref)} ({fmt(percent_error(ref, meas), 0)})"]
            for bp, sp in zip(by_point, stopped):
                v = bp[p].get(q) if p in bp else None
                if v is None and p in sp and sp[p].get(q) is not None:
                    v = sp[p][q]
                    cells.append(f"[{fmt(v)} ({fmt(percent_error(v, meas), 0)}) at {fmt(sp[p]['frame_time_us'])} us]")
                    continue
                cells.append("-" if v is None else f"{fmt(v)} ({fmt(percent_error(v, meas), 0)})")
            lines.append("| " + " | ".join(cells) + " |")
        lines.append("")
    lines += _convergence_lines(reports, points, by_point)
    lines += ["## Mechanism, tumbling and cost per row", "",
              "| point | measured mechanism | expected sense | " + " | ".join(labels) + " |",
              "| " + " | ".join(["---"] * (3 + len(labels))) + " |"]
    for p in points:
        meas = _measured(by_point, p, "measured_mechanism")
        cells = [str(p), meas or "-", expected_tumbling(reference.get(p, {}), meas) or "-"]
        for bp in by_point:
            r = bp.get(p)
            cells.append("-" if r is None else f"{r.get('mechanism') or '-'}, {r.get('tumbling') or '-'}, "
                                               f"{fmt(r.get('cpu_s'), 1)} s")
        lines.append("| " + " | ".join(cells) + " |")
    lines.append("")
    out.write_text("\n".join(lines))
    return out
