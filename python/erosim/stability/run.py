"""Run one case of the stability matrix and judge it: within the energy tolerance, stopped by a
named guard, or neither (the outcome the matrix exists to find)."""

from __future__ import annotations

import math
import re
import shutil
import time
from pathlib import Path

import numpy as np

from ..analysis.lammps_output import read_ave_time
from ..spec.rhomboid import RhomboidImpact
from ..spec.sequence import SequenceImpacts
from ..workflow import sequence, single_impact
from .diagnostics import classify, error_line
from .matrix import Case
from .nonfinite import nonfinite_files

OK = "ok"
UNCLASSIFIED = "unclassified error"
DRIFT = "drift beyond tolerance"
# a sequence that finished without launching all its erodents (one before never left): it did
# less than asked without saying so in LAMMPS, so the matrix counts it as neither
NOT_LAUNCHED = "erodents not launched"


def energy_drift_percent(run_dir: Path) -> tuple[float | None, float | None]:
    """Largest |E - E0| / |E0| of the total energy written so far, in %, and the last time (s)."""
    tables = sorted(run_dir.glob("energy*.txt"))
    totals, times = [], []
    for path in tables:
        try:
            e = read_ave_time(path)
        except (OSError, ValueError):
            continue
        if "v_etot" in e and len(e["v_etot"]):
            totals.append(e["v_etot"])
            times.append(e["v_t"])
    if not totals:
        return None, None
    total = np.concatenate(totals)
    e0 = total[0]
    if not (math.isfinite(e0) and e0 != 0.0):
        return None, None
    return float(100.0 * np.max(np.abs(total - e0)) / abs(e0)), float(np.concatenate(times)[-1])


def guard_drift_percent(message: str) -> float | None:
    """The drift the energy guard measured when it stopped the run (signed, %), else None."""
    m = re.search(r"by ([0-9.eE+-]+) % \(tolerance", message)
    if m:
        return float(m.group(1))
    m = re.search(r"is ([0-9.eE+-]+) % below its initial value", message)
    return -float(m.group(1)) if m else None


def _prepare(case: Case, run_dir: Path):
    impact = RhomboidImpact(**case.impact_settings())
    if case.sequence is None:
        single_impact.prepare(impact, run_dir)
        return impact, lambda: single_impact.run(run_dir, progress=False)
    spec = SequenceImpacts(single=impact, **case.sequence)
    sequence.prepare(spec, run_dir)
    return impact, lambda: sequence.run(run_dir)


def run_case(case: Case, root: Path) -> dict:
    """Run the case in root/<name> (from scratch) and return its record."""
    run_dir = Path(root) / case.name
    if run_dir.exists():
        shutil.rmtree(run_dir)
    run_dir.mkdir(parents=True)
    impact, launch = _prepare(case, run_dir)
    start = time.perf_counter()
    message = ""
    try:
        launch()
    except RuntimeError:
        message = error_line((run_dir / "lammps.out").read_text(errors="replace")) or "LAMMPS failed without an ERROR line"
    wall = time.perf_counter() - start
    drift, t_end = energy_drift_percent(run_dir)
    tolerance = 100.0 * impact.energy_tolerance
    record = {"name": case.name, "group": case.group, "axes": case.axes, "settings": case.settings,
              "sequence": case.sequence, "wall_seconds": wall, "energy_drift_percent": drift,
              "energy_tolerance_percent": tolerance, "simulated_time_us": None if t_end is None else 1e6 * t_end,
              "max_time_us": 1e6 * impact.max_time_s, "message": message}
    if message:
        record["diagnostic"] = classify(message)
        record["guard_drift_percent"] = guard_drift_percent(message)
        record["outcome"] = f"stopped: {record['diagnostic']}" if record["diagnostic"] else UNCLASSIFIED
    else:
        record["diagnostic"] = None
        # the guard checks on the steps energy.txt samples, so a finished run is within it;
        # anything else is a hole in the guards and is reported as such
        record["outcome"] = OK if drift is not None and drift <= tolerance else DRIFT
        if case.sequence is not None:
            launch = launch_record(run_dir)
            record.update(launch)
            if record["outcome"] == OK and launch["erodents_launched"] < case.sequence["n_erodents"]:
                record["outcome"] = NOT_LAUNCHED
        else:
            try:
                summary = single_impact.analyze(run_dir)
                record["depth_um"] = summary["depth_um"]
                record["rebound_speed_mps"] = summary["rebound_speed_mps"]
            except (OSError, ValueError, IndexError) as exc:
                record["analysis_error"] = str(exc)
    record["nonfinite_files"] = nonfinite_files(run_dir)
    return record


def launch_record(run_dir: Path) -> dict:
    """How far a sequence run got: erodents launched (those of its complete groups), the groups
    cut at their time limit, and the group it was held back before (None)."""
    spec = sequence.load_spec(run_dir)
    stop = sequence.held_back(run_dir)
    return {"erodents_launched": sequence.planned_erodents(spec, sequence.completed_groups(run_dir)),
            "groups_cut_at_time_limit": sequence.cut_at_time_limit(run_dir, spec),
            "held_back_group": None if stop is None else stop.group}


def acceptable(record: dict) -> bool:
    """What issue 7 asks of every run: within the tolerance or stopped by a guard, and no NaN
    or inf in any output."""
    ok = record["outcome"] == OK or record.get("diagnostic") is not None
    return ok and not record["nonfinite_files"]
