"""``erosim calibrate CASES.csv --fit A,B,n,D,P[,D1..D5] -o fit.toml``: fit target-material
parameters so that simulated craters match measured ones (docs/calibration.md).

Writes fit.toml (the fitted material entry and a [calibration] table) and, beside it, fit.json
with everything: every stage's values, standard errors, correlations, identifiability, the
history of evaluations, the errors per row, the prediction on held-out rows, the cost."""

from __future__ import annotations

import math
import time
from pathlib import Path

from ..calibration.objective import parse_quantities, parse_sigma
from ..calibration.parameters import PARAMETERS, parse_bounds, parse_fit
from ..number_lists import parse_number_list
from ..workflow.rundir import versions, write_json_atomic


def add_parser(sub):
    p = sub.add_parser("calibrate", help="fit material parameters to measured craters")
    p.add_argument("cases", help="CSV in the format of data/rhomboid_impacts_al6061.csv (erosim validate's)")
    p.add_argument("--fit", required=True, help=f"parameters to fit, comma-separated, from {', '.join(PARAMETERS)}")
    p.add_argument("--bounds", default=None, help="NAME=LOW:HIGH,... (SI units); defaults in docs/calibration.md")
    p.add_argument("--fidelity", choices=["auto", "rigid-plastic", "sph"], default="auto",
                   help="rung: auto = the cheapest adequate for the fitted quantities (rigid-plastic for depth "
                        "alone, SPH for lip, rebound or damage)")
    p.add_argument("--quantities", default=None, help="depth,lip,rebound (default: every one the rows measured "
                                                      "that the rung gives)")
    p.add_argument("--rows", default=None, help="points to fit, e.g. 1-5 or 1,2,5 (default: all)")
    p.add_argument("--predict", default=None, help="points to predict with the fitted and the literature set, e.g. 6-8")
    p.add_argument("--base-material", default="al6061_t6", help="material the fit starts from and copies the rest of")
    p.add_argument("--materials", default=None, help="extra material file searched before data/materials.toml")
    p.add_argument("--name", default=None, help="name of the fitted material entry (default: BASE_fit)")
    p.add_argument("--sigma", default=None, help="measurement uncertainty in %%, e.g. depth=3,lip=10,rebound=10")
    p.add_argument("--max-evaluations", type=int, default=None, help="parameter sets per stage (default 300 "
                                                                      "rigid-plastic, 40 SPH)")
    p.add_argument("--synthetic", default=None, help="identifiability check: NAME=VALUE,... known parameters; "
                                                     "the rows' measurements are replaced by the model's own "
                                                     "predictions with them, plus noise at --sigma")
    p.add_argument("--identifiability-only", action="store_true",
                   help="no fit: the identifiability at the start (or --synthetic) values, 2 p parameter sets a "
                        "stage; writes only the JSON report (the -o name with .json)")
    p.add_argument("--bootstrap", type=int, default=0,
                   help="refits on rows resampled with replacement, for the spread of the values (each a full fit: "
                        "cheap on the rigid-plastic rung, hours on SPH)")
    p.add_argument("--no-noise", action="store_true", help="synthetic measurements without noise")
    p.add_argument("--seed", type=int, default=0, help="seed of the synthetic noise")
    p.add_argument("--workers", type=int, default=2, help="rows run at a time")
    p.add_argument("--np", type=int, default=1, help="MPI ranks per SPH run")
    p.add_argument("--spacing-um", type=float, default=None, help="SPH spacing (default 60 pile-up, 20 chip rows)")
    p.add_argument("--cells-per-scale", type=int, default=100, help="rigid-plastic resolution")
    p.add_argument("--out", default="runs", help="root of the run directories (SPH)")
    p.add_argument("-o", "--output", required=True, help="fit.toml to write (fit.json beside it)")


def select_cases(cases: list[dict], text: str | None, option: str) -> list[dict]:
    """The cases of the points listed in ``text`` ("1-5", "1,3,6-8"), in the order given; every
    case when text is None."""
    if text is None:
        return cases
    by_point = {int(c["point"]): c for c in cases}
    return [by_point[p] for p in parse_number_list(text, option, by_point, "points of the CSV")]


def parse_synthetic(text: str | None, names: list[str]) -> dict | None:
    if text is None:
        return None
    out = {}
    for item in (w.strip() for w in text.split(",") if w.strip()):
        name, _, value = (s.strip() for s in item.partition("="))
        if name not in PARAMETERS:
            raise ValueError(f"--synthetic {item!r}: unknown parameter; allowed: {', '.join(PARAMETERS)}")
        try:
            out[name] = float(value)
        except ValueError:
            raise ValueError(f"--synthetic {item!r}: expected NAME=VALUE with a number") from None
        if not math.isfinite(out[name]):
            raise ValueError(f"--synthetic {item!r}: value must be finite")
    return out


def main(args) -> int:
    from ..calibration import stages
    from ..calibration.output import fit_document
    from ..calibration.toml_out import write_toml_atomic
    from ..spec.materials import _load, material_file, target_material
    from .validate import read_cases

    names = parse_fit(args.fit)
    bounds = parse_bounds(args.bounds, names)
    synthetic = parse_synthetic(args.synthetic, names)
    if synthetic:
        outside = [n for n in names if n in synthetic and not bounds[n][0] <= synthetic[n] <= bounds[n][1]]
        if outside:
            raise ValueError(f"--synthetic: {', '.join(outside)} outside the bounds {[bounds[n] for n in outside]}")
    sigma = parse_sigma(args.sigma)
    quantities = parse_quantities(args.quantities) if args.quantities else None
    if args.max_evaluations is not None and not 2 <= args.max_evaluations <= 100000:
        raise ValueError(f"--max-evaluations {args.max_evaluations}: allowed 2..100000")
    if not 0 <= args.bootstrap <= 10000:
        raise ValueError(f"--bootstrap {args.bootstrap}: allowed 0..10000")
    cases = read_cases(args.cases)
    fit_cases = select_cases(cases, args.rows, "--rows")
    predict_cases = select_cases(cases, args.predict, "--predict") if args.predict else None
    base_path = material_file(args.base_material, args.materials)
    base = target_material(args.base_material, base_path)
    base_raw = _load(base_path)[args.base_material]
    name = args.name or f"{args.base_material}_fit"
    if not (name.replace("_", "").isalnum() and name.isascii() and len(name) <= 64):
        raise ValueError(f"--name {name!r}: letters, digits and _ only, at most 64 characters")
    for c in fit_cases + (predict_cases or []):
        c["target"] = args.base_material
    output = Path(args.output)
    t0 = time.perf_counter()
    result = stages.calibrate(
        fit_cases, base, names, bounds, fidelity=args.fidelity, quantities=quantities, sigma_percent=sigma,
        max_evaluations=args.max_evaluations, predict_cases=predict_cases, synthetic=synthetic,
        noise=not args.no_noise, seed=args.seed, analyse_only=args.identifiability_only, bootstrap=args.bootstrap,
        opts={"workers": args.workers, "nprocs": args.np, "spacing_um": args.spacing_um,
              "cells_per_scale": args.cells_per_scale, "out": args.out})
    result["cost"]["elapsed_s"] = time.perf_counter() - t0
    if args.identifiability_only:
        report = {k: v for k, v in result.items() if k != "material"}
        report.update({"base_material": args.base_material, "cases": str(args.cases), "versions": versions()})
        write_json_atomic(output.with_suffix(".json"), _plain(report))
        _print_identifiability(result, output.with_suffix(".json"))
        return 0
    doc = fit_document(result, base_raw, name, args.base_material, str(args.cases))
    write_toml_atomic(output, doc, header=f"Written by erosim calibrate {' '.join(_argv(args))}\n"
                                          f"Load with: erosim validate rhomboid CASES.csv --materials {output.name}")
    report = {k: v for k, v in result.items() if k != "material"}
    report.update({"material_name": name, "base_material": args.base_material, "cases": str(args.cases),
                   "versions": versions()})
    write_json_atomic(output.with_suffix(".json"), _plain(report))
    _print(result, output)
    return 0


def _argv(args) -> list[str]:
    """The options as given (with defaults filled in), for the header of fit.toml."""
    return [str(args.cases)] + [f"--{k.replace('_', '-')}={v}" for k, v in sorted(vars(args).items())
                                if k not in ("command", "cases") and v not in (None, False)]


def _plain(x):
    """JSON-safe: infinities and NaN as None."""
    if isinstance(x, dict):
        return {str(k): _plain(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_plain(v) for v in x]
    if isinstance(x, float) and not math.isfinite(x):
        return None
    if hasattr(x, "item"):
        return _plain(x.item())
    return x


def _print_identifiability(result: dict, output: Path) -> None:
    for st in result["stages"]:
        ident = st["identifiability"]
        print(f"{st['label']} ({result['fidelity']}, rows {st['rows']}) at {st['values']}:")
        for d in ident["eigen_directions"]:
            print(f"  {'constrained' if d['constrained'] else 'unconstrained'} direction: {d['text']}"
                  f" (se {d['design_standard_error']:.3g} at the stated uncertainty)")
        print(f"  constrained alone: {ident['constrained'] or 'none'}; not: {ident['unconstrained'] or 'none'}")
    print(f"cost {result['cost']['evaluations']} evaluations, {result['cost']['cpu_s']:.1f} CPU s; wrote {output}")


def _print(result: dict, output: Path) -> None:
    for st in result["stages"]:
        ident = st["identifiability"]
        print(f"{st['label']} ({result['fidelity']}, rows {st['rows']}): chi2 {st['chi2_start']:.4g} -> "
              f"{st['chi2']:.4g} in {st['cost']['evaluations']} evaluations, {st['cost']['cpu_s']:.1f} CPU s")
        for n in st["fitted"]:
            se = st["standard_error"][n]
            tag = f"+- {se:.3g}" if n in ident["constrained"] else "(not constrained by these data)"
            print(f"  {n} = {st['values'][n]:.5g} {tag}")
        for d in ident["eigen_directions"]:
            print(f"  {'constrained' if d['constrained'] else 'unconstrained'} direction: {d['text']}"
                  f" (se {d['standard_error']:.3g})")
        for q, d in st.get("derived", {}).items():
            print(f"  {q} = {d['value']:.4g} +- {100 * d['relative_standard_error']:.2g} %"
                  f"{'' if d['constrained'] else ' (not constrained)'}")
        for k, b in st.get("bootstrap", {}).get("parameters", {}).items():
            print(f"  bootstrap ({st['bootstrap']['draws']} draws): {k} = {b['mean']:.4g} +- {b['std']:.3g} "
                  f"(16-84 %: {b['p16']:.4g} .. {b['p84']:.4g})")
        if "synthetic" in st:
            print(f"  recovery error %: {st['synthetic']['error_percent']} "
                  f"{st['synthetic'].get('derived_error_percent', '')}")
    p = result.get("prediction")
    if p:
        print(f"prediction rows {p['rows']}: MAPE fitted {p['fitted']['mape_percent']}, "
              f"literature {p['literature']['mape_percent']}")
    print(f"cost {result['cost']['evaluations']} evaluations, {result['cost']['runs']} runs, "
          f"{result['cost']['cpu_s']:.1f} CPU s; wrote {output} and {output.with_suffix('.json')}")
