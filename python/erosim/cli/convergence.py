"""``erosim convergence scene.toml --vary target.spacing_um=60,40,20 [-o report.json]``: the ladder
as an ensemble, then per output its change against the reference run, a Richardson estimate
with the observed order (numeric ladders), the cost, the settings within --tolerance and the
cheapest of them.  Writes the JSON report and, beside it, the Markdown tables (.md) and the
Pareto plot (.png).

A numeric setting (``target.spacing_um``, ``run.cfl``) is a ladder whose smallest value is the
finest and the reference; a categorical one (``physics.kernel=wendland,cubic``) has no finest,
and its reference is the first value listed (erosim.analysis.convergence)."""

from __future__ import annotations

import json
import tomllib
from pathlib import Path

from ..analysis.convergence import is_ladder, overall, reference_index, study
from ..analysis.convergence_report import write_markdown, write_pareto
from ..spec.scene import Scene, load_scene
from ..workflow import ensemble
from ..workflow.rundir import write_json_atomic

OUTPUTS = ["depth_um", "lip_um", "crater_area_um2", "rebound_speed_mps", "rebound_angle_deg", "removed_mass_mg",
           "failed_particles"]


def add_parser(sub):
    p = sub.add_parser("convergence", help="convergence ladder of a setting with cost and Richardson estimates")
    p.add_argument("scene", nargs="?", help="a rhomboid_2d scene file (not needed with --resume)")
    p.add_argument("--resume", help="ladder directory of an interrupted run: runs its unfinished members "
                                     "and writes the report (scene, --vary and --set are those it was made with)")
    p.add_argument("--vary",
                   help="one setting, e.g. target.spacing_um=60,40,20,10, run.cfl=0.6,0.3,0.15 or "
                        "physics.kernel=wendland,cubic (categorical: the first value is the reference)")
    p.add_argument("--set", action="append", default=[], help="override for every run, e.g. target.spacing_um=60")
    p.add_argument("--tolerance", default="5%", help="relative tolerance for the cheapest setting (default 5%%)")
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--out", default="runs", help="where the ensemble directory goes")
    p.add_argument("-o", "--output", default=None,
                   help="JSON report, .md and .png beside it (default: convergence.json in the ensemble directory)")


def parse_tolerance(text: str) -> float:
    tol = float(text.rstrip("%")) / (100.0 if text.endswith("%") else 1.0)
    if not 0.0 < tol < 1.0:
        raise ValueError(f"--tolerance {text}: must be between 0 and 100 %")
    return tol


def _ladder(text: str) -> tuple[str, list]:
    ((key, values),) = ensemble.parse_vary([text])
    if len(values) < 2:
        raise ValueError(f"--vary {text}: needs at least two values")
    repeated = sorted({str(v) for v in values if values.count(v) > 1})
    if repeated:
        raise ValueError(f"--vary {text}: {', '.join(repeated)} listed more than once")
    return key, values


def _overrides(items: list[str], varied: str) -> dict:
    """--set table.key=value, one value each, never the varied setting."""
    out = {}
    for path, values in ensemble.parse_vary(items):
        if len(values) != 1:
            raise ValueError(f"--set {path}: give one value")
        if path == varied:
            raise ValueError(f"--set {path}: that is the setting --vary varies")
        out[path] = values[0]
    return out


def _with_overrides(base: dict, overrides: dict) -> dict:
    for path, value in overrides.items():
        table, key = path.split(".")
        base.setdefault(table, {})[key] = value
    return base


def _cost(summary: dict) -> float:
    """CPU seconds of the run; its wall seconds where the run predates the CPU record."""
    cpu = summary.get("cpu_seconds")
    return float(cpu) if cpu is not None else float(summary["wall_seconds"])


def _value(summary: dict, output: str) -> float:
    v = summary.get(output)
    return float("nan") if v is None else float(v)


def _command(args) -> str:
    return (f"erosim convergence {args.scene} --vary {args.vary}" + "".join(f" --set {s}" for s in args.set)
            + f" --tolerance {args.tolerance}" + (f" -o {args.output}" if args.output else "")
            + (f"  (completed with --resume {args.resume})" if getattr(args, "resume", None) else ""))


def _resumed(args):
    """The scene, ladder and overrides an existing ladder directory was made with (its plan.json,
    written by a plain run); args.scene/vary/set are filled in from it for the report."""
    edir = Path(args.resume)
    plan_path = edir / "plan.json"
    if not plan_path.is_file():
        raise FileNotFoundError(f"--resume {edir}: not a ladder directory (no plan.json)")
    plan = json.loads(plan_path.read_text())
    if len(plan.get("vary", [])) != 1:
        raise ValueError(f"--resume {edir}: a convergence ladder varies one setting (this plan varies "
                         f"{len(plan.get('vary', []))})")
    (key, values), = plan["vary"]
    if args.vary or args.set:
        raise ValueError("--resume: the ladder's --vary and --set are in its plan.json; give neither")
    overrides = plan.get("convergence", {}).get("overrides", {})
    args.scene = plan.get("convergence", {}).get("scene_file", str(edir / "plan.json"))
    args.vary = f"{key}=" + ",".join(str(v) for v in values)
    args.set = [f"{k}={v}" for k, v in overrides.items()]
    return Scene(**plan["base"]), key, overrides, edir


def build_report(args, scene, key: str, settings: list, summaries: list[dict], overrides: dict, tol: float,
                 edir: Path) -> dict:
    costs = [_cost(s) for s in summaries]
    outputs = study(settings, {o: [_value(s, o) for s in summaries] for o in OUTPUTS}, costs, tol)
    return {"command": _command(args), "scene": scene.scene.name, "description": scene.scene.description,
            "file": args.scene, "setting": key, "settings": settings,
            "kind": "ladder" if is_ladder(settings) else "categorical",
            "reference_index": reference_index(settings), "overrides": overrides, "tolerance": tol,
            "ensemble": str(edir), "cost_seconds": costs,
            "cpu_seconds": [s.get("cpu_seconds") for s in summaries],
            "wall_seconds": [float(s["wall_seconds"]) for s in summaries],
            "particles": [s["particles"] for s in summaries],
            "memory_mb": [s.get("memory_mb") for s in summaries],
            "energy_drift_percent": [s.get("energy_drift_percent") for s in summaries],
            "outputs": outputs, "overall": overall(settings, outputs, costs, tol)}


def main(args) -> int:
    tol = parse_tolerance(args.tolerance)
    if getattr(args, "resume", None):
        scene, key, overrides, edir = _resumed(args)
    else:
        if not args.scene or not args.vary:
            raise ValueError("give a scene file and --vary, or --resume DIR")
        scene = load_scene(args.scene)
        if scene.scene.kind != "rhomboid_2d":
            raise ValueError(f"{args.scene}: erosim convergence runs rhomboid_2d scenes (got {scene.scene.kind})")
        key, values = _ladder(args.vary)
        overrides = _overrides(args.set, key)
        base = _with_overrides(tomllib.loads(Path(args.scene).read_text()), overrides)
        edir = ensemble.create(args.out, base, [(key, values)],
                               extra={"convergence": {"scene_file": args.scene, "overrides": overrides}})
    results = ensemble.run(edir, workers=args.workers)
    members = sorted(results.items(), key=lambda kv: int(kv[0]))      # in the order --vary lists them
    failed = [f"{v['variations'][key]} ({v.get('error', 'no summary')})" for _, v in members if "summary" not in v]
    if failed:
        raise RuntimeError(f"{key} = {'; '.join(failed)} failed; see {edir}")
    settings = [v["variations"][key] for _, v in members]
    report = build_report(args, scene, key, settings, [v["summary"] for _, v in members], overrides, tol, edir)
    out = Path(args.output) if args.output else edir / "convergence.json"
    out.parent.mkdir(parents=True, exist_ok=True)
    png = write_pareto(report, out.with_suffix(".png"))
    report["pareto_png"] = str(png)
    write_json_atomic(out, report)
    write_markdown(report, out.with_suffix(".md"), png.name)
    _print_summary(report)
    print(f"report {out}, {out.with_suffix('.md')}, {png}")
    return 0


def _print_summary(report: dict) -> None:
    tol = report["tolerance"]
    ref = report["settings"][report["reference_index"]]
    print(f"{report['setting']}: " + " ".join(str(s) for s in report["settings"]) + f" (reference {ref})")
    for name, r in report["outputs"].items():
        rich = r["richardson"]
        changes = " ".join("-" if c is None else f"{100 * c:+.1f}%" for c in r["change_vs_reference"])
        print(f"{name:20s} " + " ".join("-" if x is None else f"{x:10.4g}" for x in r["values"]) + f"  [{changes}]" +
              (f"  -> {rich['extrapolated']:.4g} (order {rich['order']:.2f})" if rich else "") +
              f"  cheapest within {100 * tol:g} %: {r['cheapest_within_tolerance']}")
    best = report["overall"]
    print(f"cost (CPU s): {' '.join(f'{c:.1f}' for c in report['cost_seconds'])}; within {100 * tol:g} % "
          f"for every output: {best['within_tolerance'] or 'none'}, cheapest {best['cheapest_within_tolerance']}")
