"""Readers for LAMMPS text output: thermo tables in log files and fix ave/time files."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np


def run_parts(run_dir: str | Path, stem: str, suffix: str = ".txt") -> list[Path]:
    """The files one output of a run was written to: <stem>.<k><suffix> in order of k (a sequence
    and its resumes write one per part), else <stem><suffix> when it exists, else []."""
    run_dir = Path(run_dir)
    pattern = re.compile(re.escape(stem) + r"\.(\d+)" + re.escape(suffix))
    parts = sorted((int(m.group(1)), p) for p in run_dir.glob(f"{stem}.*{suffix}")
                   if (m := pattern.fullmatch(p.name)))
    if parts:
        return [p for _, p in parts]
    single = run_dir / f"{stem}{suffix}"
    return [single] if single.is_file() else []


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


def read_ave_time(path: str | Path) -> dict[str, np.ndarray]:
    """Columns of a fix ave/time file (one row per output), keyed by the header names."""
    names: list[str] = []
    with open(path) as fh:
        for line in fh:
            if line.startswith("#"):
                names = line[1:].split()
            else:
                break
    data = np.loadtxt(path, comments="#", ndmin=2)
    if len(names) != data.shape[1]:
        names = [f"c{i}" for i in range(data.shape[1])]
    return {name: data[:, i] for i, name in enumerate(names)}
