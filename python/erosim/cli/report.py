"""``erosim report validation REPORT.json -o docs/validation.md``: a Markdown validation report
(tables and a plot, the reference study's model beside ours) from an `erosim validate` report.

``erosim report fidelity RP.json SPH2D.json SLICE.json -o docs/fidelity_table.md``: the rungs of
the fidelity ladder side by side on the same rows (errors, mechanisms, tumbling, CPU cost), one
`erosim validate` report per rung."""

from __future__ import annotations

import json
from pathlib import Path

from ..analysis import fidelity_table
from ..analysis.validation_report import markdown
from ..spec.rhomboid import RHOMBOID_CASES


def add_parser(sub):
    p = sub.add_parser("report", help="write a Markdown report from validation reports")
    p.add_argument("kind", choices=["validation", "fidelity"],
                   help="validation: one report in detail; fidelity: several rungs side by side")
    p.add_argument("report", nargs="+", help="JSON written by erosim validate (fidelity: one per rung)")
    p.add_argument("--cases", default=str(RHOMBOID_CASES),
                   help="the CSV validated (for the reference model's columns); default: the packaged one")
    p.add_argument("--title")
    p.add_argument("-o", "--output", required=True, help="Markdown file (the plot is written beside it)")


def read_report(name: str) -> dict:
    path = Path(name)
    if not path.is_file():
        raise FileNotFoundError(f"{path}: report not found")
    try:
        report = json.loads(path.read_text())
    except json.JSONDecodeError as exc:
        raise ValueError(f"{path}: not a JSON report ({exc})") from None
    if not isinstance(report, dict) or not isinstance(report.get("rows"), list):
        raise ValueError(f"{path}: not an erosim validate report (no 'rows' list)")
    bad = [i for i, r in enumerate(report["rows"]) if not isinstance(r, dict) or "point" not in r]
    if bad:
        raise ValueError(f"{path}: rows {bad[:5]} have no 'point'")
    return report


def main(args) -> int:
    reports = [read_report(name) for name in args.report]
    if args.kind == "validation":
        if len(reports) != 1:
            raise ValueError(f"erosim report validation: give one report (got {len(reports)})")
        out = markdown(reports[0], args.cases, args.output, args.title)
    else:
        out = fidelity_table.markdown(reports, list(args.report), args.cases, args.output)
    print(f"erosim report: {out}")
    return 0
