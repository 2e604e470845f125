"""``erosim status RUN|REPORT ...``: where runs stand while they run, or after they stopped
(erosim.workflow.progress); a validate report stands for each of its rows' run directories."""

from __future__ import annotations

import json
from pathlib import Path

from ..workflow.progress import as_dict, describe, run_progress


def add_parser(sub):
    p = sub.add_parser("status", help="where runs stand: simulated time, erodent contact, energy drift, step rate")
    p.add_argument("paths", nargs="+", metavar="RUN|REPORT",
                   help="run directories, or erosim validate reports (JSON), whose rows name theirs")
    p.add_argument("--json", action="store_true", help="one JSON object per run instead of a line")


def runs_of(path: Path) -> list[tuple[str, Path | None, str | None]]:
    """(label, run directory or None, note) for a run directory or each row of a validate report."""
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
            out.append((label, Path(run_dir), None))
        else:
            out.append((label, None, row.get("error") or ("done" if row.get("depth_um") is not None else "no run")))
    return out


def main(args) -> int:
    entries = [entry for p in args.paths for entry in runs_of(Path(p))]
    for label, run_dir, note in entries:
        if run_dir is None:
            print(json.dumps({"label": label, "state": None, "note": note}) if args.json else f"{label}: {note}")
            continue
        progress = run_progress(run_dir)
        if args.json:
            print(json.dumps({"label": label, **as_dict(progress)}, sort_keys=True))
        else:
            print(f"{label}: {describe(progress)}" + ("" if label == str(run_dir) else f"  [{run_dir}]"))
    return 0
