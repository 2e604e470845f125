"""Checkpoints of a single impact: which restart file to continue from, and the parts of a run.

The templates write ``restart N checkpoint.a.restart checkpoint.b.restart``: LAMMPS writes the
two in turn, so while one is being written the other is complete.  A restart file begins and
ends with LAMMPS's magic string; one cut short (the run killed while writing it) lacks the end
one and is never chosen.  Part 0 is ``in.lammps``; part k > 0 is ``in.resume_<k>.lammps``, which
writes ``erodent.<k>.txt`` and ``energy.<k>.txt`` (see :func:`erosim.analysis.lammps_output.current_rows`).
"""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

from ..analysis.lammps_output import read_ave_time
from ..inputs.render import index_variable

CHECKPOINT_FILES = ("checkpoint.a.restart", "checkpoint.b.restart")
# LAMMPS's MAGIC_STRING with its terminating NUL, at the start and (revision >= 1) the end of a restart
MAGIC = b"LammpS RestartT\0"
# what must be the same for a part to continue another: the models a checkpoint holds the state of
SAME_FOR_RESUME = ("plugin_sha256", "lammps_wheel")
_RESUME_SCRIPT = re.compile(r"in\.resume_(\d+)\.lammps")


def is_complete_restart(path: Path) -> bool:
    """A restart file written to its end (the magic string at both ends)."""
    try:
        size = path.stat().st_size
        if size < 2 * len(MAGIC):
            return False
        with open(path, "rb") as fh:
            head = fh.read(len(MAGIC))
            fh.seek(size - len(MAGIC))
            tail = fh.read(len(MAGIC))
    except OSError:
        return False
    return head == MAGIC and tail == MAGIC


def latest_checkpoint(run_dir: Path) -> Path | None:
    """The newest complete checkpoint of run_dir, None when it has none."""
    complete = [p for p in (Path(run_dir) / name for name in CHECKPOINT_FILES) if is_complete_restart(p)]
    return max(complete, key=lambda p: p.stat().st_mtime_ns) if complete else None


def remove_checkpoints(run_dir: Path) -> None:
    """Delete the checkpoints once the run they belong to has ended (each can be hundreds of MB)."""
    for name in CHECKPOINT_FILES:
        (Path(run_dir) / name).unlink(missing_ok=True)


def resumed_parts(run_dir: Path) -> list[int]:
    """The parts k > 0 rendered so far (in.resume_<k>.lammps), in order."""
    return sorted(int(m.group(1)) for p in Path(run_dir).glob("in.resume_*.lammps")
                  if (m := _RESUME_SCRIPT.fullmatch(p.name)))


def last_script(run_dir: Path) -> str:
    """The script of the run's latest part: in.lammps, or in.resume_<k>.lammps."""
    parts = resumed_parts(run_dir)
    return f"in.resume_{parts[-1]}.lammps" if parts else "in.lammps"


def discard_resumed_parts(run_dir: Path) -> None:
    """Remove what resumed parts wrote, before the run starts again from the beginning: their
    trajectory and energy parts would otherwise be read as later than the new part 0."""
    run_dir = Path(run_dir)
    for k in resumed_parts(run_dir):
        for name in (f"in.resume_{k}.lammps", f"erodent.{k}.txt", f"energy.{k}.txt",
                     f"lammps.in.resume_{k}.finished.json", f"versions.resume_{k}.json"):
            (run_dir / name).unlink(missing_ok=True)


def checkpoint_steps(run_dir: Path) -> int:
    """The steps between checkpoints that in.lammps was rendered with (0: none)."""
    value = index_variable(Path(run_dir) / "in.lammps", "CHECKPOINT")
    return 0 if value is None else int(value)


def initial_total_energy(run_dir: Path) -> float:
    """The total energy at the start of the run (first v_etot of energy.txt, 12 digits), which
    the energy guard of every resumed part compares with."""
    path = Path(run_dir) / "energy.txt"
    total = read_ave_time(path).get("v_etot") if path.is_file() else None
    if total is None or not len(total) or not (math.isfinite(total[0]) and total[0] != 0.0):
        raise RuntimeError(f"{run_dir}: energy.txt holds no initial total energy, which the energy guard of a "
                           f"resumed part needs; run it again from the start")
    return float(total[0])


def version_change(run_dir: Path, current: dict) -> str | None:
    """Why the run's checkpoint cannot be continued with the software of `current` (versions()):
    the plugin or LAMMPS differs from the one that wrote it; None when it can."""
    path = Path(run_dir) / "versions.json"
    try:
        recorded = json.loads(path.read_text())
    except (OSError, ValueError):
        return f"{path} is missing or unreadable"
    for key in SAME_FOR_RESUME:
        if recorded.get(key) != current.get(key):
            return f"{key} was {recorded.get(key)!r} when the run started and is {current.get(key)!r} now"
    return None
