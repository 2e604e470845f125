"""Readers for LAMMPS text output: thermo tables in log files and fix ave/time files."""

from __future__ import annotations

import re
import warnings
from pathlib import Path

import numpy as np


def run_parts(run_dir: str | Path, stem: str, suffix: str = ".txt") -> list[Path]:
    """The files one output of a run was written to, in the order they were written: <stem><suffix>
    (a single impact's first part) when it exists, then <stem>.<k><suffix> in order of k (a
    sequence's parts, or a single impact's resumes); [] when there are none."""
    run_dir = Path(run_dir)
    pattern = re.compile(re.escape(stem) + r"\.(\d+)" + re.escape(suffix))
    parts = sorted((int(m.group(1)), p) for p in run_dir.glob(f"{stem}.*{suffix}")
                   if (m := pattern.fullmatch(p.name)))
    single = run_dir / f"{stem}{suffix}"
    return ([single] if single.is_file() else []) + [p for _, p in parts]


def current_rows(keys: list[np.ndarray]) -> list[np.ndarray]:
    """Which rows of each part of a resumed run to keep (boolean masks), given each part's
    step or time column: a part resumed from a checkpoint recomputes everything from its first
    row on, so the rows an earlier part wrote from there (up to where it was killed) are
    superseded; the last part keeps all its rows."""
    masks = []
    later_start = np.inf
    for key in reversed(keys):
        key = np.asarray(key, dtype=float)
        masks.append(key < later_start)
        if len(key):
            later_start = min(later_start, float(key.min()))
    return masks[::-1]


def read_thermo(log_file: str | Path) -> list[dict[str, np.ndarray]]:
    """Every thermo table of a LAMMPS log, one dict of columns per run command."""
    tables: list[dict[str, np.ndarray]] = []
    header: list[str] | None = None
    rows: list[list[float]] = []
    for line in Path(log_file).read_text(errors="replace").splitlines():
        words = line.split()
        if header is None:
            if words and words[0] == "Step":
                header, rows = words, []
            continue
        if words and words[0] == "Loop":
            tables.append({k: np.array([r[i] for r in rows]) for i, k in enumerate(header)})
            header = None
            continue
        try:
            values = [float(w) for w in words]
        except ValueError:
            continue    # warnings or other text interleaved with the table
        if len(values) == len(header):
            rows.append(values)
    if header is not None and rows:    # an interrupted run: keep what was printed
        tables.append({k: np.array([r[i] for r in rows]) for i, k in enumerate(header)})
    return tables


def numeric_rows(path: str | Path, torn_end_ok: bool = False) -> np.ndarray:
    """The numeric rows of a text table ('#' comments skipped), 2D.  torn_end_ok: the file is an
    earlier part of a resumed run, killed while it wrote, so its last line may be cut short; that
    line is dropped (a later part supersedes it anyway)."""
    if not torn_end_ok:
        # a run stopped before its first output leaves a header only: an empty table, not a warning
        with warnings.catch_warnings():
            warnings.filterwarnings("ignore", message="loadtxt: input contained no data")
            return np.loadtxt(path, comments="#", ndmin=2)
    lines = [ln for ln in Path(path).read_text(errors="replace").splitlines(keepends=True)
             if ln.strip() and not ln.lstrip().startswith("#")]
    if lines and not lines[-1].endswith("\n"):
        lines.pop()
    if lines and len(lines[-1].split()) != len(lines[0].split()):
        lines.pop()
    return np.loadtxt(lines, ndmin=2) if lines else np.empty((0, 0))


def read_ave_time(path: str | Path, torn_end_ok: bool = False) -> dict[str, np.ndarray]:
    """Columns of a fix ave/time file (one row per output), keyed by the header names
    (torn_end_ok: see numeric_rows)."""
    names: list[str] = []
    with open(path) as fh:
        for line in fh:
            if line.startswith("#"):
                names = line[1:].split()
            else:
                break
    data = numeric_rows(path, torn_end_ok)
    if data.size == 0:
        return {name: np.empty(0) for name in names}
    if len(names) != data.shape[1]:
        names = [f"c{i}" for i in range(data.shape[1])]
    return {name: data[:, i] for i, name in enumerate(names)}


_MEMORY_LINE = re.compile(r"Per MPI rank memory allocation \(min/avg/max\) = \S+ \| (\S+) \| \S+ Mbytes")
_GRID_LINE = re.compile(r"(\d+) by (\d+) by (\d+) MPI processor grid")


def _ranks_in(text: str) -> int | None:
    m = _GRID_LINE.search(text)
    return int(m.group(1)) * int(m.group(2)) * int(m.group(3)) if m else None


def mpi_ranks(log: str | Path) -> int | None:
    """MPI ranks of a LAMMPS log, from its processor grid line ("1 by 2 by 1 MPI processor grid")."""
    return _ranks_in(Path(log).read_text(errors="replace"))


def memory_mb(log: str | Path) -> float | None:
    """LAMMPS's own estimate of the memory a run held, in MB over all its ranks: the largest of the
    log's "Per MPI rank memory allocation (min/avg/max)" lines (one per run command), its average
    per rank times the ranks.  It counts the atoms, neighbour lists and styles' arrays LAMMPS
    allocated, not the executable or MPI's buffers.  None without such a line."""
    text = Path(log).read_text(errors="replace")
    averages = [float(m.group(1)) for m in _MEMORY_LINE.finditer(text)]
    ranks = _ranks_in(text)
    if not averages or ranks is None:
        return None
    return max(averages) * ranks


_AT_REST = re.compile(r"^fix erodent: erodent (\d+) at rest at step (\d+) \(t = ([0-9.eE+-]+) s\)", re.MULTILINE)


def erodents_at_rest(log: str | Path) -> dict[int, tuple[int, float]]:
    """The erodents fix erodent found at rest in contact (keyword at_rest), from its log line:
    erodent id -> (step, time in s).  Empty where none was (or the log is gone)."""
    path = Path(log)
    if not path.is_file():
        return {}
    return {int(m.group(1)): (int(m.group(2)), float(m.group(3)))
            for m in _AT_REST.finditer(path.read_text(errors="replace"))}
