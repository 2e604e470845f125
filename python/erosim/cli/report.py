"""``erosim report validation REPORT.json -o docs/validation.md``: a Markdown validation report
(tables and a plot, the reference study's model beside ours) from an `erosim validate` report.

``erosim report fidelity RP.json SPH2D.json SLICE.json -o docs/fidelity_table.md``: the rungs of
the fidelity ladder side by side on the same rows (errors, mechanisms, tumbling, CPU cost), one
`erosim validate` report per rung.

``erosim report sample ENSEMBLE_DIR -o docs/sample.md [--notes NOTES.md] [--join EARLIER.json]``:
the record of a sample of isolated impacts (a sample_3d ensemble, finished or part way) beside
the measured figures, with its distributions and a JSON of the figures and of every member;
``--join`` adds the members of earlier records of other shares of the same sample (run as
``--members`` shares in other jobs or sessions).

``erosim report spacing COARSE.json FINE.json [C2 F2 ...] -o docs/NAME.md``: the members two
sample records of one sample share, run at two spacings (or at one spacing on a graded and a
uniform target), side by side (what the finer spacing or the grading changes, impact by impact,
where a whole sample at it costs too much); with pairs of several samples, also taken together.

``erosim report overview REPORT.json ... RECORD.json ... -o docs/validation.md``: the validation
report, one page over the records kept in docs/: each goal of the validation against erosim's
figure (and the reference model's), the rhomboid rows of the first validate report given, the
errors of every rung over spacing and dimension, and the sample records side by side."""

from __future__ import annotations

import json
from pathlib import Path

from ..analysis import fidelity_table, sample_report, spacing_compared, validation_overview
from ..analysis.validation_report import markdown
from ..spec.rhomboid import RHOMBOID_CASES


def add_parser(sub):
    p = sub.add_parser("report", help="write a Markdown report from validation reports or a sample ensemble")
    p.add_argument("kind", choices=["validation", "fidelity", "sample", "spacing", "overview"],
                   help="validation: one report in detail; fidelity: several rungs side by side; "
                        "sample: a sample_3d ensemble directory; spacing: two sample records of one sample at two "
                        "spacings, or graded and uniform at one, member by member (pairs of several samples: also together); overview: the validation report over "
                        "validate reports (the first is the stated rung) and sample records")
    p.add_argument("report", nargs="+",
                   help="JSON written by erosim validate (fidelity: one per rung; sample: the ensemble directory; "
                        "spacing: two sample records (their JSON), or pairs of them, COARSE FINE COARSE FINE ...; overview: validate reports and the JSON of sample records, in any mix)")
    p.add_argument("--notes", help="sample: a Markdown file whose lines go under Notes (default: keep the earlier ones)")
    p.add_argument("--join", action="append", default=[],
                   help="sample: an earlier record (its JSON) of another share of the same sample, whose members "
                        "this ensemble has not done join the figures (repeatable)")
    p.add_argument("--cases", default=str(RHOMBOID_CASES),
                   help="the CSV validated (for the reference model's columns); default: the packaged one")
    p.add_argument("--title")
    p.add_argument("-o", "--output", required=True, help="Markdown file (the plot is written beside it)")


def read_json(name: str) -> dict:
    path = Path(name)
    if not path.is_file():
        raise FileNotFoundError(f"{path}: report not found")
    try:
        report = json.loads(path.read_text())
    except json.JSONDecodeError as exc:
        raise ValueError(f"{path}: not a JSON report ({exc})") from None
    if not isinstance(report, dict):
        raise ValueError(f"{path}: not an erosim report (a JSON object is expected)")
    return report


def read_report(name: str, report: dict | None = None) -> dict:
    path = Path(name)
    report = read_json(name) if report is None else report
    if not isinstance(report, dict) or not isinstance(report.get("rows"), list):
        raise ValueError(f"{path}: not an erosim validate report (no 'rows' list)")
    bad = [i for i, r in enumerate(report["rows"]) if not isinstance(r, dict) or "point" not in r]
    if bad:
        raise ValueError(f"{path}: rows {bad[:5]} have no 'point'")
    return report


def main(args) -> int:
    if args.kind == "sample":
        if len(args.report) != 1:
            raise ValueError(f"erosim report sample: give one ensemble directory (got {len(args.report)})")
        notes = None
        if args.notes:
            if not Path(args.notes).is_file():
                raise FileNotFoundError(f"--notes {args.notes}: file not found")
            notes = Path(args.notes).read_text().rstrip("\n").splitlines()
        out = sample_report.markdown(Path(args.report[0]), Path(args.output), args.title, notes,
                                     join=[Path(p) for p in args.join])
        print(f"erosim report: {out}")
        return 0
    if args.kind == "spacing":
        if len(args.report) < 2 or len(args.report) % 2:
            raise ValueError("erosim report spacing: give two sample records of one sample, or pairs of them "
                             f"(COARSE FINE COARSE FINE ...) for several samples (got {len(args.report)})")
        records = []
        for name in args.report:
            data = read_json(name)
            if not validation_overview.is_sample_record(data):
                raise ValueError(f"{name}: not a sample record of erosim report sample (no 'member_figures')")
            records.append((Path(name).name, data))
        if len(records) == 2:
            out = spacing_compared.markdown(*records, Path(args.output), args.title)
        else:
            pairs = list(zip(records[::2], records[1::2]))
            out = spacing_compared.markdown_pooled(pairs, Path(args.output), args.title)
        print(f"erosim report: {out}")
        return 0
    if args.kind == "overview":
        reports, records = [], []
        for name in args.report:
            data = read_json(name)
            if validation_overview.is_sample_record(data):
                records.append((name, data))
            elif "rows" not in data:
                raise ValueError(f"{name}: neither an erosim validate report (no 'rows') nor a sample record of "
                                 "erosim report sample (no 'member_figures'; records written before they were kept "
                                 "are not read)")
            else:
                reports.append((name, read_report(name, data)))
        samples = [(rec["alpha_deg"], rec.get("seed")) for _, rec in records]
        if len(set(samples)) < len(samples):
            raise ValueError(f"erosim report overview: give one record a sample (angle, seed: {samples}); "
                             "join the shares of one sample first (erosim report sample --join)")
        out = validation_overview.markdown(reports, records, args.cases, args.output, args.title)
        print(f"erosim report: {out}")
        return 0
    reports = [read_report(name) for name in args.report]
    if args.kind == "validation":
        if len(reports) != 1:
            raise ValueError(f"erosim report validation: give one report (got {len(reports)})")
        out = markdown(reports[0], args.cases, args.output, args.title)
    else:
        out = fidelity_table.markdown(reports, list(args.report), args.cases, args.output)
    print(f"erosim report: {out}")
    return 0
