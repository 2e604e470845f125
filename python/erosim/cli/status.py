"""``erosim status RUN|REPORT ...``: where runs stand while they run, or after they stopped
(erosim.workflow.progress); a validate report stands for each of its rows' run directories."""

from __future__ import annotations

import json
from pathlib import Path

from ..analysis.validation_report import stopped_part_way
from ..workflow.progress import as_dict, describe, run_progress


def add_parser(sub):
    p = sub.add_parser("status", help="where runs stand: simulated time, erodent contact, energy drift, step rate")
    p.add_argument("paths", nargs="+", metavar="RUN|REPORT|ENSEMBLE",
                   help="run directories, erosim validate reports (JSON), whose rows name theirs, or ensemble "
                        "directories (plan.json), whose members are runs")
    p.add_argument("--json", action="store_true", help="one JSON object per run instead of a line")
    p.add_argument("--all", action="store_true",
                   help="a line for every run of an ensemble (default: only those neither finished nor waiting)")


def is_ensemble(path: Path) -> bool:
    """An ensemble directory: plan.json and member-NNNN run directories, no run of its own."""
    return path.is_dir() and (path / "plan.json").is_file() and not (path / "in.lammps").is_file()


def runs_of(path: Path) -> list[tuple[str, Path | None, str | None]]:
    """(label, run directory or None, note) for a run directory, each member of an ensemble
    directory or each row of a validate report."""
    if is_ensemble(path):
        members = sorted(p for p in path.glob("member-[0-9]*") if p.is_dir())
        return [(p.name, p, None) if (p / "in.lammps").is_file() else (p.name, None, "not prepared")
                for p in members]
    if path.is_dir():
        return [(str(path), path, None)]
    if not path.is_file():
        raise FileNotFoundError(f"{path}: neither a run directory nor a report")
    try:
        rows = json.loads(path.read_text())["rows"]
        if not isinstance(rows, list):
            raise TypeError("rows is not a list")
    except (ValueError, KeyError, TypeError) as exc:
        raise ValueError(f"{path}: not an erosim validate report ({exc})") from None
    out = []
    for row in rows:
        label = f"point {row.get('point')}"
        run_dir = row.get("run_dir")
        if run_dir and (Path(run_dir) / "in.lammps").is_file():
            # a row the report records as failed says so beside what its files say
            out.append((label, Path(run_dir), f"the report: {row['error'][:160]}" if stopped_part_way(row) else None))
        else:
            out.append((label, None, row.get("error") or ("done" if row.get("depth_um") is not None else "no run")))
    return out


# states an ensemble's line-per-run listing leaves out unless --all: the many members done or waiting
QUIET_STATES = ("finished", "not started")


def main(args) -> int:
    for path in map(Path, args.paths):
        entries = runs_of(path)
        ensemble = is_ensemble(path)
        counts: dict[str, int] = {}
        for label, run_dir, note in entries:
            progress = None if run_dir is None else run_progress(run_dir)
            state = note if progress is None else progress.state
            counts[state] = counts.get(state, 0) + 1
            if args.json:
                print(json.dumps({"label": label, "state": None, "note": note} if progress is None
                                 else {"label": label, **as_dict(progress), "note": note}, sort_keys=True))
            elif not ensemble or args.all or state not in QUIET_STATES:
                text = note if progress is None else describe(progress) + (f"; {note}" if note else "")
                print(f"{label}: {text}" + ("" if run_dir is None or label == str(run_dir) else f"  [{run_dir}]"))
        if ensemble and not args.json:
            print(f"{path}: {len(entries)} members: " + ", ".join(f"{n} {state}" for state, n in sorted(counts.items())))
    return 0
