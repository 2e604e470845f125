"""Pictures of the target: snapshots coloured by a per-particle field with the erodents drawn,
and an animated GIF of an impact sequence (matplotlib, Agg backend; PillowWriter for GIFs).

2D: each particle is a square marker of one spacing coloured by the field, each erodent its
lab-frame outline at the frame's time (:func:`erosim.analysis.erodents.outline_at`).  3D: a
scatter of the particles, optionally only those above a height.  A dump frame's time comes
from its step through the trajectory's (step, time) columns (fix erodent writes them every
20 steps; the dumps every NDUMP steps, a multiple), since the time step varies.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .dumps import DumpFrame
from .erodents import COL, ErodentShape, outline_at

FIELDS = {"ep": "d_sph_ep", "plastic_strain": "d_sph_ep", "T": "d_sph_T", "temperature": "d_sph_T",
          "D": "d_sph_D", "damage": "d_sph_D", "p": "d_sph_p", "pressure": "d_sph_p",
          "epdot": "d_sph_epdot", "plastic_strain_rate": "d_sph_epdot"}
LABELS = {"d_sph_ep": "equivalent plastic strain", "d_sph_T": "temperature (K)", "d_sph_D": "damage D",
          "d_sph_p": "pressure (Pa)", "d_sph_epdot": "plastic strain rate (1/s)"}


def field_column(name: str) -> str:
    """The dump column of a field given by its column name or an alias."""
    if name in LABELS:
        return name
    if name in FIELDS:
        return FIELDS[name]
    raise ValueError(f"field {name!r} unknown; allowed: {', '.join(sorted(set(FIELDS) | set(LABELS)))}")


def step_time(trajectories: dict[int, np.ndarray], step: int) -> float:
    """Simulated time of a step, interpolated on the trajectory's (step, time) pairs."""
    rows = next(iter(trajectories.values()))
    return float(np.interp(step, rows[:, COL["step"]], rows[:, COL["time"]]))


def erodent_outlines(trajectories: dict[int, np.ndarray], shapes: dict[int, ErodentShape], time: float,
                     active_only: bool = True) -> dict[int, np.ndarray]:
    """Outline (k, 2) of every erodent at `time`; by default only those active by then."""
    out = {}
    for eid, rows in trajectories.items():
        if eid not in shapes:
            continue
        if active_only:
            before = rows[rows[:, COL["time"]] <= time]
            if not len(before) or before[-1, COL["active"]] < 0.5:
                continue
        out[eid] = outline_at(shapes[eid], rows, time)
    return out


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _draw_2d(ax, frame: DumpFrame, column: str, spacing, outlines, norm, window=None, cmap="viridis"):
    from matplotlib.patches import Polygon

    x, y, c = frame["x"], frame["y"], frame[column]
    sel = np.ones(len(x), bool)
    if window is not None:
        x0, x1, y0, y1 = window
        sel = (x >= x0) & (x <= x1) & (y >= y0) & (y <= y1)
    ax.set_aspect("equal")
    if window is not None:
        ax.set_xlim(1e3 * window[0], 1e3 * window[1])
        ax.set_ylim(1e3 * window[2], 1e3 * window[3])
    # marker size in points^2 so that a marker spans one spacing at the axes' scale (spacing: one
    # number, or one per particle in a graded target)
    ax.figure.canvas.draw()
    bbox = ax.get_window_extent()
    span = ax.get_xlim()[1] - ax.get_xlim()[0]
    each = np.broadcast_to(np.asarray(spacing, dtype=float), x.shape)[sel]
    side_pt = np.maximum(0.5, 1e3 * each / span * bbox.width * 72.0 / ax.figure.dpi)
    sc = ax.scatter(1e3 * x[sel], 1e3 * y[sel], c=c[sel], s=side_pt ** 2, marker="s", cmap=cmap, norm=norm,
                    linewidths=0)
    for eid, verts in outlines.items():
        ax.add_patch(Polygon(1e3 * verts, closed=True, facecolor="0.6", edgecolor="k", lw=1.0, alpha=0.9))
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    return sc


def _norm(values, column):
    from matplotlib.colors import LogNorm, Normalize

    lo, hi = float(np.nanmin(values)), float(np.nanmax(values))
    if column == "d_sph_epdot" and hi > 0.0:
        # Rates span decades (elastic zone 0, the tip 1e6 1/s): four decades below the peak.
        return LogNorm(hi * 1e-4, hi, clip=True)
    if column in ("d_sph_D",):
        lo, hi = 0.0, 1.0
    elif column == "d_sph_ep":
        lo = 0.0
    if hi <= lo:
        hi = lo + 1.0
    return Normalize(lo, hi)


def snapshot_2d(frame: DumpFrame, column: str, path, spacing, outlines=None, time: float | None = None,
                window=None) -> Path:
    """A 2D target frame coloured by `column` with erodent outlines {id: (k, 2)} drawn; `spacing`
    one number, or one per particle (a graded target)."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(7, 4.5))
    if window is None:
        window = _auto_window(frame, outlines or {}, float(np.min(spacing)))
    sc = _draw_2d(ax, frame, column, spacing, outlines or {}, _norm(frame[column], column), window)
    fig.colorbar(sc, ax=ax, label=LABELS.get(column, column), shrink=0.8)
    ax.set_title(f"step {frame.step}" + (f", t = {1e6 * time:.2f} us" if time is not None else ""))
    return _save(fig, path)


def _auto_window(frame, outlines, spacing):
    """The upper part of the target around the erodents (whole width if none), 10 spacings margin."""
    x, y = frame["x"], frame["y"]
    top = float(np.max(y))
    pts = [v for v in outlines.values()]
    if pts:
        allv = np.vstack(pts)
        xmin, xmax = min(allv[:, 0].min(), x.min()), max(allv[:, 0].max(), x.max())
        ymax = max(top, allv[:, 1].max())
    else:
        xmin, xmax, ymax = x.min(), x.max(), top
    depth = max(0.25 * (xmax - xmin), 20 * spacing)
    m = 2 * spacing
    return (xmin - m, xmax + m, max(y.min(), top - depth) - m, ymax + m)


def snapshot_3d(frame: DumpFrame, column: str, path, min_height: float | None = None, max_points: int = 200000,
                seed: int = 0) -> Path:
    """A 3D scatter of a target frame coloured by `column`; only particles above `min_height`
    (default: all), at most `max_points` of them (a recorded random subset beyond that)."""
    plt = _plt()
    x, y, z, c = frame["x"], frame["y"], frame["z"], frame[column]
    sel = np.ones(len(x), bool) if min_height is None else z >= min_height
    idx = np.nonzero(sel)[0]
    if len(idx) > max_points:
        idx = np.sort(np.random.default_rng(seed).choice(idx, max_points, replace=False))
    fig = plt.figure(figsize=(7, 5.5))
    ax = fig.add_subplot(projection="3d")
    sc = ax.scatter(1e3 * x[idx], 1e3 * y[idx], 1e3 * z[idx], c=c[idx], s=2, cmap="viridis",
                    norm=_norm(c[idx], column))
    fig.colorbar(sc, ax=ax, label=LABELS.get(column, column), shrink=0.7)
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.set_zlabel("z (mm)")
    ax.set_title(f"step {frame.step}")
    return _save(fig, path)


def animate_2d(frames: list[DumpFrame], column: str, path, spacing, outlines: list[dict] | None = None,
               times: list[float] | None = None, fps: int = 5, window=None) -> Path:
    """An animated GIF, one image per frame, on one colour scale and one window; `spacing` one
    number, or a list with each frame's per-particle spacings (a graded target)."""
    from matplotlib.animation import PillowWriter

    if not frames:
        raise ValueError("an animation needs at least one dump frame")
    plt = _plt()
    outlines = outlines or [{} for _ in frames]
    spacings = spacing if isinstance(spacing, list) else [spacing] * len(frames)
    if window is None:
        boxes = [_auto_window(f, o, float(np.min(s))) for f, o, s in zip(frames, outlines, spacings)]
        window = (min(b[0] for b in boxes), max(b[1] for b in boxes), min(b[2] for b in boxes),
                  max(b[3] for b in boxes))
    norm = _norm(np.concatenate([f[column] for f in frames]), column)
    fig, ax = plt.subplots(figsize=(7, 4.5))
    path = Path(path)
    tmp = path.with_name(f".{path.stem}.tmp{path.suffix}")
    writer = PillowWriter(fps=fps)
    with writer.saving(fig, str(tmp), dpi=100):
        for k, frame in enumerate(frames):
            ax.clear()
            sc = _draw_2d(ax, frame, column, spacings[k], outlines[k], norm, window)
            if k == 0:
                fig.colorbar(sc, ax=ax, label=LABELS.get(column, column), shrink=0.8)
            t = times[k] if times else None
            ax.set_title(f"step {frame.step}" + (f", t = {1e6 * t:.2f} us" if t is not None else ""))
            writer.grab_frame()
    plt.close(fig)
    tmp.replace(path)
    return path


def _save(fig, path) -> Path:
    from .plots import _save as save_figure

    return save_figure(fig, path)
