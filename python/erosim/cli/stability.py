"""``erosim stability [--quick] -o docs/stability.json``: the stability matrix (grazing incidence,
10-500 m/s, coarse to fine spacing, time steps past the stable limit, thin targets, chip forming,
many impacts); writes the records as JSON and, beside them, the table (.md) and the map (.png)."""

from __future__ import annotations

import json
import time
from pathlib import Path

from ..stability.matrix import full_matrix, quick_matrix
from ..stability.report import write_map, write_markdown
from ..stability.run import acceptable, run_case
from ..workflow.rundir import write_json_atomic


def _in_order(records: list[dict]) -> list[dict]:
    names = [c.name for c in full_matrix() + quick_matrix()]
    return sorted(records, key=lambda r: names.index(r["name"]) if r["name"] in names else len(names))


def add_parser(sub):
    p = sub.add_parser("stability", help="stability matrix at the extremes: every run within its energy "
                                         "tolerance or stopped by a guard")
    p.add_argument("--quick", action="store_true", help="the fast subset of the test suite (a few seconds a run)")
    p.add_argument("-o", "--output", default=None,
                   help="JSON records, .md and .png beside it (default docs/stability.json; with --quick "
                        "runs/stability-quick.json, so that the quick subset never overwrites the docs)")
    p.add_argument("--runs", default="runs/stability", help="where the run directories go")
    p.add_argument("--only", default="", help="comma-separated case names (default: all)")


def main(args) -> int:
    cases = quick_matrix() if args.quick else full_matrix()
    if args.only:
        wanted = set(args.only.split(","))
        unknown = wanted - {c.name for c in cases}
        if unknown:
            raise ValueError(f"--only: no such cases {sorted(unknown)}")
        cases = [c for c in cases if c.name in wanted]
    out = Path(args.output or ("runs/stability-quick.json" if args.quick else "docs/stability.json"))
    out.parent.mkdir(parents=True, exist_ok=True)
    root = Path(args.runs)
    # --only reruns some cases of an existing report and keeps the others
    kept = []
    if args.only and out.is_file():
        order = [c.name for c in (quick_matrix() if args.quick else full_matrix())]
        kept = [r for r in json.loads(out.read_text())["runs"] if r["name"] not in wanted and r["name"] in order]
    records = []
    start = time.perf_counter()
    for k, case in enumerate(cases, 1):
        r = run_case(case, root)
        records.append(r)
        drift = "" if r["energy_drift_percent"] is None else f" drift {r['energy_drift_percent']:.2f} %"
        print(f"[{k}/{len(cases)}] {case.name}: {r['outcome']}{drift} ({r['wall_seconds']:.1f} s)"
              + ("" if acceptable(r) else "  <-- neither within tolerance nor stopped"), flush=True)
        runs = _in_order(kept + records)
        # the kept records' times count too: with --only, this is still the whole matrix's cost
        report = {"quick": args.quick, "output": str(out), "runs": runs,
                  "total_wall_seconds": sum(r["wall_seconds"] for r in runs)}
        write_json_atomic(out, report)    # after every run: an interrupted matrix keeps what it has
    records = report["runs"]
    png = write_map(records, out.with_suffix(".png"))
    write_markdown(report, out.with_suffix(".md"), png.name if png else None)
    bad = [r["name"] for r in records if not acceptable(r)]
    print(f"{len(records)} runs, {len(bad)} neither within tolerance nor stopped: {bad or 'none'}; "
          f"report {out.with_suffix('.md')}")
    return 1 if bad else 0
