"""Run LIGGGHTS (Debian's ``liggghts`` 3.8.0, MPI through its Open MPI ``mpirun``).

:func:`build_argv` is pure; :func:`run_liggghts` starts what it builds, from an argument list.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import time
from pathlib import Path

from ..launch.local import error_lines

LIGGGHTS = "liggghts"


def find_liggghts(name: str | None = None) -> str:
    exe = shutil.which(name or os.environ.get("EROSIM_LIGGGHTS", LIGGGHTS))
    if exe is None:
        raise RuntimeError("LIGGGHTS not found: install Debian's package (apt-get install liggghts, "
                           "or make system-deps), or set EROSIM_LIGGGHTS to the executable")
    return exe


def build_argv(input_file: str, nprocs: int = 1, log_file: str = "log.liggghts", liggghts: str = LIGGGHTS,
               mpirun: str = "mpirun") -> list[str]:
    """Command line for one LIGGGHTS run of ``input_file`` in the current directory."""
    if not isinstance(nprocs, int) or isinstance(nprocs, bool) or not 1 <= nprocs <= 4096:
        raise ValueError(f"nprocs = {nprocs!r} must be an integer in [1, 4096]")
    for what, text in (("input file", input_file), ("log file", log_file)):
        if not text or str(text).startswith("-"):
            raise ValueError(f"{what} {text!r} must be a plain file name")
    argv = [mpirun, "--oversubscribe", "-np", str(nprocs)] if nprocs > 1 else []
    return argv + [liggghts, "-in", str(input_file), "-log", str(log_file), "-nocite", "-echo", "none"]


def run_liggghts(run_dir: str | Path, input_file: str = "in.liggghts", nprocs: int = 1,
                 timeout: float | None = None) -> float:
    """Run in run_dir (output in liggghts.out); returns the wall time in seconds."""
    run_dir = Path(run_dir)
    exe = find_liggghts()
    # LIGGGHTS is linked to Open MPI; a virtual environment's MPICH mpirun may come first in PATH
    mpirun = shutil.which("mpirun.openmpi") or shutil.which("mpirun") or "mpirun"
    argv = build_argv(input_file, nprocs, liggghts=exe, mpirun=mpirun)
    env = dict(os.environ, OMP_NUM_THREADS="1")
    if os.geteuid() == 0 and nprocs > 1:       # Open MPI refuses root unless told
        env.update(OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    start = time.perf_counter()
    with open(run_dir / "liggghts.out", "w") as out:
        proc = subprocess.run(argv, cwd=run_dir, stdout=out, stderr=subprocess.STDOUT, env=env, timeout=timeout)
    wall = time.perf_counter() - start
    if proc.returncode != 0:
        text = (run_dir / "liggghts.out").read_text(errors="replace")
        errors = error_lines(text)
        raise RuntimeError(f"LIGGGHTS failed in {run_dir} (exit {proc.returncode}): "
                           + ("\n".join(errors) or text[-2000:]))
    return wall
