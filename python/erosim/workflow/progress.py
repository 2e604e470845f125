"""Where a run stands, read from the files it writes, while it runs or after it stopped
(``erosim status RUN|REPORT ...``).

A long single impact (hours at 10 um) ends when its erodent is done, not at a fixed step, so
no progress bar can say how long it has left.  What can be said, and what this reads: the
simulated time reached against the run's time limit (TMAX), the erodent's contacts and
vertical speed now (approaching, in contact, leaving), the energy drift so far against the
guard's tolerance, the step rate, the newest checkpoint, and how long ago the run last wrote.
From these an upper bound on the time left follows (to TMAX at the current rate), and, while
the erodent is in contact and still sinking, when it turns: its vertical speed brought to zero
at the deceleration of the last few thermo lines (a crater is about at its deepest there; the
rebound and the run's end come after).  Nothing here writes to the run directory."""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from ..analysis.lammps_output import read_thermo
from ..inputs.render import index_variable
from . import checkpoint
from .last_frame import stop_reason

# thermo lines (at most) of the latest part that the erodent's deceleration is fitted over
TURN_FIT_LINES = 4
# a run whose log has not grown for this long is reported as silent (killed, or stalled)
SILENT_AFTER_S = 600.0
# the states a run can be in, as status reports them
STATES = {
    "finished": "LAMMPS ran the latest part to its end",
    "stopped": "a guard or a fault stopped it (its ERROR line)",
    "running": "a LAMMPS process of this machine runs in it and its log grows",
    "stalled": "a LAMMPS process of this machine runs in it, but its log has not grown for a while",
    "paused": "a LAMMPS process of this machine working in it is stopped (SIGSTOP, a suspended job); SIGCONT resumes them",
    "not running here": "no LAMMPS process of this machine runs in it, its log grew lately: it runs on "
                        "another node, or was killed just now",
    "silent": "no process here and no output for a while: killed, or its node lost",
    "not started": "no log yet",
}


@dataclass(frozen=True)
class RunProgress:
    """One run's state; None where its files do not say (no thermo line yet, no such column)."""

    run_dir: str
    state: str                          # one of STATES
    stop_reason: str | None             # the ERROR line of a stopped run
    parts: int                          # 1 + the resumed parts
    step: int | None
    time_us: float | None
    max_time_us: float | None           # TMAX: the run ends there at the latest
    contacts: int | None                # target particles in contact with the erodent (fix erodent)
    erodent_vy_mps: float | None        # its vertical speed (negative: into the target)
    energy_drift_percent: float | None  # total energy now against the run's start
    energy_tolerance_percent: float | None
    dt_s: float | None                  # the time step now
    steps_per_s: float | None           # over the last two thermo lines of the latest part
    wall_s: float | None                # over the parts, as their thermo 'cpu' column gives it
    checkpoint_age_s: float | None      # since the newest complete checkpoint was written
    silent_s: float | None              # since the latest log was last written
    at_most_s: float | None             # wall time to TMAX at the current step rate: an upper bound
    turn_in_us: float | None = None     # simulated time until the sinking erodent's vertical speed is zero
    turn_in_s: float | None = None      # the same in wall time at the current step rate


def _variable(in_lammps: Path, name: str) -> float | None:
    """A number the rendered input sets (``variable NAME index VALUE``), None where it sets none."""
    value = index_variable(in_lammps, name)
    try:
        return None if value is None else float(value)
    except ValueError:
        return None


def lammps_processes_in(run_dir: Path) -> list[str]:
    """The states (the /proc stat letter: R, S, D, T ...) of the LAMMPS processes of this machine
    whose working directory is run_dir, one per rank; [] where there are none or /proc cannot
    be read (another system)."""
    target = Path(run_dir).resolve()
    states = []
    for proc in Path("/proc").glob("[0-9]*"):
        try:
            if Path(proc / "cwd").resolve() == target and b"lmp" in (proc / "cmdline").read_bytes():
                # stat: pid (comm) state ...; comm may hold spaces, the state follows its ')'
                states.append((proc / "stat").read_text().rsplit(")", 1)[1].split()[0])
        except (OSError, IndexError):
            continue
    return states


def lammps_running_in(run_dir: Path) -> bool:
    """Whether a LAMMPS process of this machine works in run_dir."""
    return bool(lammps_processes_in(run_dir))


def _last(table: dict, name: str) -> float | None:
    column = table.get(name)
    return float(column[-1]) if column is not None and len(column) else None


def _vertical_speed_column(table: dict) -> str:
    """The name of the erodent's vertical speed column: v_evy in 2D inputs, v_evz in 3D ones."""
    return "v_evy" if "v_evy" in table else "v_evz"


def simulated_time_to_turn_s(table: dict) -> float | None:
    """Simulated seconds until the erodent's vertical speed reaches zero, at the deceleration
    fitted (least squares) over the last TURN_FIT_LINES thermo lines in which it was in
    contact; None unless it is in contact, sinking and slowing down."""
    vy, t, contacts = table.get(_vertical_speed_column(table)), table.get("Time"), table.get("f_ero[5]")
    if vy is None or t is None or contacts is None:
        return None
    tail = [(float(a), float(b)) for a, b, c in zip(t[-TURN_FIT_LINES:], vy[-TURN_FIT_LINES:],
                                                     contacts[-TURN_FIT_LINES:]) if c > 0]
    if len(tail) < 2 or contacts[-1] <= 0 or tail[-1][1] >= 0.0:
        return None
    times, speeds = np.array(tail).T
    if np.ptp(times) <= 0.0:
        return None
    deceleration = np.polyfit(times, speeds, 1)[0]
    return float(-speeds[-1] / deceleration) if deceleration > 0.0 else None


def run_progress(run_dir: str | Path, now: float | None = None) -> RunProgress:
    """The state of the run in run_dir (module docstring); now: the clock to age files by."""
    from .single_impact import lammps_finished, part_logs

    run_dir = Path(run_dir)
    if not (run_dir / "in.lammps").is_file():
        raise FileNotFoundError(f"{run_dir}: no in.lammps; not an erosim run directory")
    now = time.time() if now is None else now
    logs = [log for log in part_logs(run_dir) if log.is_file()]
    tables = [t for log in logs for t in read_thermo(log)[-1:]]   # each part's run command
    latest = tables[-1] if tables else {}
    t_max = _variable(run_dir / "in.lammps", "TMAX")
    etol = _variable(run_dir / "in.lammps", "ETOL")
    step, t, dt = _last(latest, "Step"), _last(latest, "Time"), _last(latest, "Dt")
    rate = None
    if "CPU" in latest and len(latest["CPU"]) >= 2:
        d_wall = float(latest["CPU"][-1] - latest["CPU"][-2])
        rate = float(latest["Step"][-1] - latest["Step"][-2]) / d_wall if d_wall > 0 else None
    walls = [_last(table, "CPU") for table in tables]
    drift = None
    try:                                  # the total every part's guard compares with
        first = checkpoint.initial_total_energy(run_dir)
    except RuntimeError:
        first = next((table["v_etot"][0] for table in tables if len(table.get("v_etot", []))), None)
    if first is not None and _last(latest, "v_etot") is not None and first != 0.0:
        drift = 100.0 * (_last(latest, "v_etot") / float(first) - 1.0)
    newest = checkpoint.latest_checkpoint(run_dir)
    silent = now - max(log.stat().st_mtime for log in logs) if logs else None
    reason = stop_reason(run_dir)
    if lammps_finished(run_dir) is not None:
        state = "finished"
    elif reason is not None:
        state = "stopped"
    elif not logs:
        state = "not started"
    elif processes := lammps_processes_in(run_dir):
        # one stopped rank holds the whole run; the wheel's lmp wrapper only sleeps beside it
        if any(letter in "Tt" for letter in processes):
            state = "paused"                  # SIGSTOP, or a job suspended by its scheduler
        else:
            state = "running" if silent < SILENT_AFTER_S else "stalled"
    else:
        state = "not running here" if silent < SILENT_AFTER_S else "silent"
    at_most = None
    if state in ("running", "not running here") and rate and dt and t is not None and t_max is not None:
        at_most = max(0.0, (t_max - t) / dt / rate)
    contacts = _last(latest, "f_ero[5]")
    turn = simulated_time_to_turn_s(latest) if state in ("running", "not running here", "paused", "stalled") else None
    return RunProgress(
        run_dir=str(run_dir), state=state, stop_reason=reason, parts=max(1, len(logs)),
        step=None if step is None else int(step), time_us=None if t is None else 1e6 * t,
        max_time_us=None if t_max is None else 1e6 * t_max,
        contacts=None if contacts is None else int(contacts),
        erodent_vy_mps=_last(latest, _vertical_speed_column(latest)),
        energy_drift_percent=drift, energy_tolerance_percent=None if etol is None else 100.0 * etol,
        dt_s=dt, steps_per_s=rate, wall_s=sum(w for w in walls if w is not None) if any(w is not None for w in walls) else None,
        checkpoint_age_s=None if newest is None else now - newest.stat().st_mtime,
        silent_s=silent, at_most_s=at_most, turn_in_us=None if turn is None else 1e6 * turn,
        turn_in_s=turn / dt / rate if turn is not None and dt and rate else None)


def as_dict(progress: RunProgress) -> dict:
    return asdict(progress)


def _duration(seconds: float | None) -> str:
    if seconds is None or not math.isfinite(seconds):
        return "-"
    if seconds < 120:
        return f"{seconds:.0f} s"
    if seconds < 7200:
        return f"{seconds / 60:.0f} min"
    return f"{seconds / 3600:.1f} h"


def describe(p: RunProgress) -> str:
    """One line a person reads: the state, how far, the erodent, the energy, the rate."""
    parts = [p.state]
    if p.time_us is not None:
        parts.append(f"{p.time_us:.3g} us" + (f" of at most {p.max_time_us:.3g}" if p.max_time_us else ""))
    if p.contacts is not None:
        motion = "" if p.erodent_vy_mps is None else f", erodent {p.erodent_vy_mps:+.3g} m/s vertically"
        parts.append(f"{p.contacts} contacts{motion}")
    if p.energy_drift_percent is not None:
        tol = f" (guard {p.energy_tolerance_percent:g} %)" if p.energy_tolerance_percent else ""
        parts.append(f"energy {p.energy_drift_percent:+.2f} %{tol}")
    if p.steps_per_s:
        per_us = _duration(1e-6 / p.dt_s / p.steps_per_s) if p.dt_s else None
        parts.append(f"{p.steps_per_s:.3g} steps/s" + (f" (1 us simulated per {per_us})" if per_us else ""))
    if p.turn_in_us is not None:
        wall = f", {_duration(p.turn_in_s)}" if p.turn_in_s is not None else ""
        parts.append(f"turns in about {p.turn_in_us:.3g} us{wall} at its present deceleration")
    if p.at_most_s is not None:
        parts.append(f"at most {_duration(p.at_most_s)} left (to TMAX)")
    if p.state in ("silent", "stalled", "paused", "not running here"):
        parts.append(f"no output for {_duration(p.silent_s)}; newest checkpoint "
                     + (f"{_duration(p.checkpoint_age_s)} old" if p.checkpoint_age_s is not None else "none"))
    if p.state == "stopped" and p.stop_reason:
        parts.append(p.stop_reason)
    return "; ".join(parts)
