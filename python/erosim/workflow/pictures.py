"""Snapshots and animations of a run directory (rhomboid_2d or sequence_2d) from its dumps:
the series ``target.<step>.dump`` written every NDUMP steps, the group dumps
``target_group_<g>.dump`` and ``target_final.dump``; the erodents from the trajectory."""

from __future__ import annotations

import json
from pathlib import Path

from ..analysis import pictures
from ..analysis.dumps import dump_series, read_frame, read_header
from ..analysis.erodents import read_trajectories, run_erodent_shapes, trajectory_files


def _scene_grading(run_dir: Path) -> tuple[float, int]:
    """The scene's spacing and coarse factor (2 for a graded rhomboid_2d target, else 1), read once."""
    scene = json.loads((run_dir / "scene.json").read_text())
    if scene.get("kind") == "sequence_2d":
        return float(scene["single"]["spacing_m"]), 1
    return float(scene["spacing_m"]), int(scene.get("coarse_factor", 1))


def _spacings(dx: float, factor: int, types=None):
    """dx, or in a graded target each particle's spacing by its type (1: fine, 2: coarse)."""
    if factor == 1 or types is None:
        return dx
    import numpy as np

    return np.where(np.asarray(types) == 2, factor * dx, dx)


def particle_spacing(run_dir: Path, types=None):
    """Each particle's spacing: the scene's one, or in a graded target (coarse_factor 2) the
    spacing of each particle's type (1: fine, 2: coarse) from `types`."""
    return _spacings(*_scene_grading(run_dir), types)


def _frame_columns(factor: int, column: str) -> list[str]:
    return ["id", "type", "x", "y", column] if factor != 1 else ["id", "x", "y", column]


def frame_files(run_dir: Path, column: str) -> list[tuple[int, Path]]:
    """Dump files holding `column`, one per step (the series first where steps repeat)."""
    files: dict[int, Path] = {}
    candidates = dump_series(run_dir / "target.*.dump") + [(None, p) for p in sorted(run_dir.glob("target_group_*.dump"))]
    if (run_dir / "target_final.dump").is_file():
        candidates.append((None, run_dir / "target_final.dump"))
    for step, path in candidates:
        first_step, _, names = read_header(path)
        if column in names:
            files.setdefault(first_step if step is None else step, path)
    if not files:
        raise FileNotFoundError(f"{run_dir}: no target dump with the column {column} (target.*.dump, "
                                f"target_group_*.dump, target_final.dump)")
    return sorted(files.items())


def snapshots(run_dir: Path, field: str, times_s: list[float] | None = None) -> list[Path]:
    """PNG snapshots at the dump frames nearest the given times (default: the last frame)."""
    run_dir = Path(run_dir)
    column = pictures.field_column(field)
    files = frame_files(run_dir, column)
    traj = read_trajectories(trajectory_files(run_dir))
    shapes = run_erodent_shapes(run_dir)
    dx, factor = _scene_grading(run_dir)
    frame_times = [pictures.step_time(traj, s) for s, _ in files]
    chosen = [len(files) - 1] if not times_s else \
        [min(range(len(files)), key=lambda k: abs(frame_times[k] - t)) for t in times_s]
    out = []
    for k in dict.fromkeys(chosen):
        step, path = files[k]
        frame = read_frame(path, _frame_columns(factor, column))
        spacing = _spacings(dx, factor, frame["type"] if factor != 1 else None)
        t = frame_times[k]
        name = run_dir / f"snapshot_{column.removeprefix('d_sph_')}_{1e6 * t:.2f}us.png"
        out.append(pictures.snapshot_2d(frame, column, name, spacing, pictures.erodent_outlines(traj, shapes, t), t))
    return out


def animation(run_dir: Path, field: str, fps: int = 5, max_frames: int = 200) -> Path:
    """An animated GIF of every dump frame (evenly thinned to at most `max_frames`)."""
    run_dir = Path(run_dir)
    column = pictures.field_column(field)
    files = frame_files(run_dir, column)
    if len(files) > max_frames:
        keep = sorted({round(i * (len(files) - 1) / (max_frames - 1)) for i in range(max_frames)})
        files = [files[i] for i in keep]
    traj = read_trajectories(trajectory_files(run_dir))
    shapes = run_erodent_shapes(run_dir)
    dx, factor = _scene_grading(run_dir)
    frames = [read_frame(p, _frame_columns(factor, column)) for _, p in files]
    spacing = [_spacings(dx, factor, f["type"]) for f in frames] if factor != 1 else dx
    times = [pictures.step_time(traj, s) for s, _ in files]
    outlines = [pictures.erodent_outlines(traj, shapes, t) for t in times]
    return pictures.animate_2d(frames, column, run_dir / f"impacts_{column.removeprefix('d_sph_')}.gif",
                               spacing, outlines, times, fps)
