"""Energy histories of a run (``fix ave/time ... file energy.txt``) and the drift of the total.

The templates write, per output row: time, target kinetic (``c_en[1]``), target internal
(``c_en[2]``: elastic + plastic + viscous heat), plastic work (``c_en[4]``, part of internal),
artificial-viscosity dissipation (``c_en[6]``, part of internal), erodent kinetic
(``f_ero[4]``), contact (penalty) energy (``f_ero[1]``), sliding (friction) work
(``f_ero[2]``), contact damping work (``f_ero[3]``) and the total ``v_etot`` = target kinetic +
internal + erodent kinetic + contact + sliding + damping, which a stable model conserves (the
reference accepted runs within about 3 %).  A sequence run writes ``energy.<k>.txt`` per launch
(k = the group it resumed from), a single impact ``energy.txt`` and ``energy.<k>.txt`` per resume
from a checkpoint; each part's rows supersede those an earlier part wrote from its first time on.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .lammps_output import current_rows, read_ave_time, run_parts

NAMES = {"time": "v_t", "target_kinetic": "c_en[1]", "internal": "c_en[2]", "plastic": "c_en[4]",
         "viscous": "c_en[6]", "erodent_kinetic": "f_ero[4]", "contact": "f_ero[1]", "sliding": "f_ero[2]",
         "damping": "f_ero[3]", "total": "v_etot"}


def energy_files(run_dir: str | Path) -> list[Path]:
    return run_parts(run_dir, "energy")


def energy_columns(run_dir: str | Path, required=()) -> dict[str, np.ndarray]:
    """The raw fix ave/time columns of energy.txt, joined over the parts of a resumed run (a
    later part's rows superseding an earlier part's from its first time on); {} if none.
    required: column names every part must have (ValueError naming the file otherwise)."""
    files = energy_files(run_dir)
    tables = []
    for i, path in enumerate(files):
        cols = read_ave_time(path, torn_end_ok=i + 1 < len(files))
        missing = [raw for raw in required if raw not in cols]
        if missing:
            raise ValueError(f"{path}: no energy column {', '.join(missing)}; has {', '.join(cols)}")
        tables.append(cols)
    if not tables:
        return {}
    keep = current_rows([cols["v_t"] for cols in tables])
    return {name: np.concatenate([cols[name][k] for cols, k in zip(tables, keep)]) for name in tables[-1]}


def energy_histories(run_dir: str | Path) -> dict[str, np.ndarray]:
    """Histories keyed by the names of :data:`NAMES` (J; per unit thickness in 2D); {} if none."""
    cols = energy_columns(run_dir, required=NAMES.values())
    return {name: cols[raw] for name, raw in NAMES.items()} if cols else {}


def max_drift_percent(total: np.ndarray) -> float:
    """Largest departure of a total-energy history from its first value, in % of that value."""
    total = np.asarray(total, dtype=float)
    if total[0] == 0:
        raise ValueError("the total energy starts at 0: no relative drift")
    return float(100.0 * np.max(np.abs(total - total[0])) / abs(total[0]))


def drift(histories: dict[str, np.ndarray]) -> dict:
    """Largest departure of the total from its first value, in % of that value, and the final one."""
    total = histories["total"]
    return {"max_drift_percent": max_drift_percent(total),
            "final_drift_percent": float(100.0 * (total[-1] - total[0]) / abs(total[0]))}
