"""A single impact that stopped before its end (a fault, a guard, a kill, a time limit on a
cluster), measured as it stood at its last complete periodic target dump.

``erosim analyze RUN --last-frame`` stages ``RUN/last_frame/``: that dump rewritten in the
columns of ``target_final.dump`` (as the run's own ``in.lammps`` names them), the erodent
trajectory and the energy history cut at its step, and the run's scene, inputs and logs; then
measures it as a finished run is measured.  The summary there carries ``last_frame``: the step,
the time, the dump it came from, why the run stopped (the first ERROR line of its output) and
whether the erodent had struck and was still in contact (before it strikes and while in contact
it has not rebounded: the rebound speed and angle are None, its speed at the frame is
``erodent_speed_mps``).
The run directory itself is left as it is: no ``summary.json`` appears in it, so a run that
stopped is never taken for a finished one (``erosim run --resume`` relies on that)."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np

from ..analysis.dumps import DumpFormatError, DumpFrame, dump_series, read_frame
from ..analysis.energy import energy_columns
from ..analysis.validation_report import reported_lip
from ..analysis.erodents import TRAJECTORY_COLUMNS, read_trajectories, trajectory_files
from ..atomic import write_text_atomic
from .rundir import write_json_atomic

LAST_FRAME_DIR = "last_frame"
RECORD = "last_frame.json"
# small files copied as they are: the scene, the inputs and logs of every part, the erodent's
# geometry (the analysis reads the logs for memory and at-rest events, the scene for the model)
COPIED = ("scene.json", "versions.json", "erodent.in", "erodent.0.vtk", "in.lammps", "log.lammps", "lammps.out")
COPIED_PATTERNS = ("in.resume_*.lammps", "log.in.resume_*.lammps")


def final_dump_columns(in_lammps: Path) -> list[str]:
    """The columns of target_final.dump as the run's rendered input writes them."""
    for line in Path(in_lammps).read_text().splitlines():
        words = line.split()
        if words[:4] == ["write_dump", "all", "custom", "target_final.dump"]:
            return words[4:words.index("modify")] if "modify" in words else words[4:]
    raise ValueError(f"{in_lammps}: no 'write_dump all custom target_final.dump ...' line; not a single-impact input")


def last_complete_frame(run_dir: Path, columns: list[str]) -> tuple[int, Path, DumpFrame]:
    """The step, path and frame (in ``columns``) of the latest complete target.<step>.dump, read
    once (a torn last one is passed over)."""
    for step, path in reversed(dump_series(Path(run_dir) / "target.*.dump")):
        try:
            return step, path, read_frame(path, columns)
        except DumpFormatError:          # torn: killed while LAMMPS wrote it
            continue
    raise FileNotFoundError(f"{run_dir}: no complete target.<step>.dump to measure; the run stopped before its "
                            "first periodic dump (scene run.dump_every sets how often one is written)")


def stop_reason(run_dir: Path) -> str | None:
    """The first ERROR line of the run's output (lammps.out, else its logs), None if there is none."""
    run_dir = Path(run_dir)
    for name in ("lammps.out", "log.lammps", *sorted(p.name for p in run_dir.glob("log.in.resume_*.lammps"))):
        path = run_dir / name
        if path.is_file():
            for line in path.read_text(errors="replace").splitlines():
                if line.lstrip().startswith("ERROR"):
                    return line.strip()
    return None


def _write_frame(path: Path, source: Path, frame: DumpFrame, columns: list[str]) -> None:
    """``source``'s frame (read in ``columns``) with its header, ids and types as integers."""
    with open(source, errors="replace") as fh:                         # TIMESTEP ... BOX BOUNDS
        header = [fh.readline().rstrip("\n") for _ in range(8)]
    data = np.column_stack([frame.columns[c] for c in columns])
    fmt = ["%d" if c in ("id", "type") else "%.17g" for c in columns]
    lines = [*header, "ITEM: ATOMS " + " ".join(columns)]
    body = "\n".join(" ".join(f % v for f, v in zip(fmt, row)) for row in data)
    write_text_atomic(path, "\n".join(lines) + "\n" + body + "\n")


def _write_trajectory(path: Path, run_dir: Path, step: int) -> np.ndarray:
    """The erodent rows up to ``step`` over every part of the run, which it returns."""
    rows = read_trajectories(trajectory_files(run_dir))
    step_col = TRAJECTORY_COLUMNS.index("step")
    kept = [r[r[:, step_col] <= step] for r in rows.values()]
    table = np.vstack(kept)
    table = table[np.lexsort((table[:, TRAJECTORY_COLUMNS.index("id")], table[:, step_col]))]
    if not len(table):
        raise ValueError(f"{run_dir}: no erodent trajectory row at or before step {step}")
    head = "# erosim erodent trajectory (cut at the last frame): " + " ".join(TRAJECTORY_COLUMNS)
    write_text_atomic(path, head + "\n" + "\n".join(" ".join(f"{v:.17g}" for v in row) for row in table) + "\n")
    return table


def _write_energy(path: Path, run_dir: Path, step: int) -> None:
    """energy.txt up to ``step`` (the parts of a resumed run joined); nothing if the run has none."""
    cols = energy_columns(run_dir)
    if not cols or "TimeStep" not in cols:
        return
    keep = cols["TimeStep"] <= step
    names = list(cols)
    rows = np.column_stack([cols[n][keep] for n in names])
    text = "# Time-averaged data for fix energy (cut at the last frame)\n# " + " ".join(names) + "\n"
    write_text_atomic(path, text + "\n".join(" ".join(f"{v:.17g}" for v in row) for row in rows) + "\n")


def stage(run_dir: Path) -> Path:
    """Make RUN/last_frame/ as described in the module docstring; returns it."""
    run_dir = Path(run_dir)
    out = run_dir / LAST_FRAME_DIR
    if out.exists():
        if not (out / RECORD).is_file() and any(out.iterdir()):
            raise FileExistsError(f"{out} exists and was not made by --last-frame; move it away first")
        shutil.rmtree(out)          # derived from the run: made again from its files
    columns = final_dump_columns(run_dir / "in.lammps")
    step, source, frame = last_complete_frame(run_dir, columns)
    out.mkdir()
    for name in COPIED:
        if (run_dir / name).is_file():
            shutil.copy2(run_dir / name, out / name)
    for pattern in COPIED_PATTERNS:
        for p in run_dir.glob(pattern):
            shutil.copy2(p, out / p.name)
    (out / "target_initial.dump").symlink_to(Path("..") / "target_initial.dump")
    _write_frame(out / "target_final.dump", source, frame, columns)
    rows = _write_trajectory(out / "erodent.txt", run_dir, step)
    _write_energy(out / "energy.txt", run_dir, step)
    col = {name: TRAJECTORY_COLUMNS.index(name) for name in ("step", "time", "vx", "vy", "vz", "contacts")}
    at_frame = rows[rows[:, col["step"]] == rows[-1, col["step"]]]
    speeds = np.sqrt(at_frame[:, col["vx"]] ** 2 + at_frame[:, col["vy"]] ** 2 + at_frame[:, col["vz"]] ** 2)
    write_json_atomic(out / RECORD, {
        "frame_step": step, "frame_time_us": 1e6 * float(at_frame[0, col["time"]]), "source_dump": source.name,
        "stop_reason": stop_reason(run_dir), "run_finished": (run_dir / "target_final.dump").is_file(),
        # an erodent that has not struck yet, or is still in contact, has not rebounded: its
        # velocity at the frame is no rebound
        "erodent_has_struck": bool(np.any(rows[:, col["contacts"]] > 0)),
        "erodent_in_contact": bool(np.any(at_frame[:, col["contacts"]] > 0)),
        "erodent_speed_mps": float(speeds.max())})
    return out


def analyze_last_frame(run_dir: Path) -> dict:
    """Stage the last frame and measure it (rhomboid or isolated single impact); the summary,
    with its ``last_frame`` record, goes to RUN/last_frame/summary.json."""
    from .isolated import single_impact_analyzers

    run_dir = Path(run_dir)
    kind = json.loads((run_dir / "scene.json").read_text()).get("kind")
    analyzers = single_impact_analyzers()
    if kind not in analyzers:
        raise ValueError(f"{run_dir}: --last-frame measures single impacts ({', '.join(analyzers)}), not {kind!r}")
    out = stage(run_dir)
    record = json.loads((out / RECORD).read_text())
    summary = analyzers[kind](out)
    # the logs are the whole run's: an at-rest event after the frame did not happen by then
    rest = summary.get("at_rest_time_us")
    if rest is not None and rest > record["frame_time_us"]:
        summary.update(erodent_at_rest=False, at_rest_time_us=None)
    if record["erodent_in_contact"] or not record["erodent_has_struck"]:
        summary.update(rebound_speed_mps=None, rebound_angle_deg=None)
    summary["last_frame"] = record
    write_json_atomic(out / "summary.json", summary)
    return summary


# a stopped row's figures that a validation report shows beside its finished rows
PARTIAL_KEYS = ("depth_um", "lip_um", "lip_front_um", "lip_rear_um", "crater_area_um2", "crater_volume_mm3",
                "mechanism", "tumbling")
RECORD_KEYS = ("frame_step", "frame_time_us", "stop_reason", "erodent_in_contact", "erodent_speed_mps")


def _before_strike(record: dict) -> dict:
    return {"error": f"its last complete dump (step {record['frame_step']}, {record['frame_time_us']:.3g} us) "
                     "comes before the erodent struck: no crater to measure"}


def partial_figures(run_dir: Path | str | None) -> dict | None:
    """A single impact that stopped (a guard, a fault, a kill) measured at its last frame, for
    the report row that records its failure: the frame's step and time, why it stopped, whether
    the erodent was still in contact and its speed, and the crater figures then.
    None where there is nothing to measure this way: no run directory, or a run that finished
    (its failure lies in the analysis, which the last frame would repeat).  Where the frame
    cannot be measured, or comes before the erodent struck, ``{"error": why}``: the row stays
    failed either way."""
    if run_dir is None or not (Path(run_dir) / "scene.json").is_file():
        return None
    run_dir = Path(run_dir)
    if (run_dir / "target_final.dump").is_file():
        return None
    try:
        summary = analyze_last_frame(run_dir)
    except (OSError, ValueError, KeyError, IndexError) as exc:
        staged = run_dir / LAST_FRAME_DIR / RECORD
        record = json.loads(staged.read_text()) if staged.is_file() else None
        if record is not None and not record["erodent_has_struck"]:
            return _before_strike(record)     # the analysis of a frame with no impact in it may fail
        return {"error": f"not measurable at its last frame: {exc}"}
    record = summary["last_frame"]
    if not record["erodent_has_struck"]:
        return _before_strike(record)
    figures = {k: summary.get(k) for k in PARTIAL_KEYS}
    figures["lip_um"] = reported_lip(summary.get("lip_um"))    # as a finished row reports it
    return {**{k: record[k] for k in RECORD_KEYS}, **figures,
            "summary": str(run_dir / LAST_FRAME_DIR / "summary.json")}
