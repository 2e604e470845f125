"""Run LAMMPS locally, serial or with the virtual environment's MPICH.

:func:`build_argv` is pure (unit-testable); :func:`run_lammps` executes what it builds.  Values
passed with ``-var`` are checked so that no text can turn into LAMMPS script code: LAMMPS expands
``$`` and ``${...}`` inside variable values, and has ``shell`` and ``python`` commands.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Mapping, Sequence

from ..inputs.values import UnsafeValue, check_name, lammps_value


class LaunchError(ValueError):
    """A launch request that cannot be turned into a safe command line."""


def format_value(name: str, value) -> str:
    """Format one ``-var`` value (see :mod:`erosim.inputs.values`)."""
    try:
        return lammps_value(name, value)
    except UnsafeValue as exc:
        raise LaunchError(f"variable {exc}") from None


def venv_bin(name: str) -> str:
    """Path of an executable in this Python's environment (lmp, mpiexec)."""
    path = Path(sys.prefix) / "bin" / name
    return str(path) if path.exists() else name


def build_argv(
    input_file: str | os.PathLike,
    variables: Mapping[str, object] | None = None,
    nprocs: int = 1,
    log_file: str | os.PathLike | None = "log.lammps",
    screen: bool = False,
    lmp: str | None = None,
    mpiexec: str | None = None,
) -> list[str]:
    """Command line for one LAMMPS run of ``input_file``."""
    if not isinstance(nprocs, int) or nprocs < 1 or nprocs > 4096:
        raise LaunchError(f"nprocs = {nprocs!r} must be an integer in [1, 4096]")
    argv: list[str] = []
    if nprocs > 1:
        argv += [mpiexec or venv_bin("mpiexec"), "-n", str(nprocs)]
    argv += [lmp or venv_bin("lmp"), "-in", str(input_file), "-nocite"]
    argv += ["-log", str(log_file) if log_file is not None else "none"]
    if not screen:
        argv += ["-screen", "none"]
    for name, value in (variables or {}).items():
        try:
            check_name(name)
        except UnsafeValue as exc:
            raise LaunchError(str(exc)) from None
        argv += ["-var", name, format_value(name, value)]
    return argv


# set by an MPI launcher (MPICH's hydra) for its own ranks; a LAMMPS run started from such a rank
# (an MPI ensemble worker) must not inherit them, or its MPI_Init joins the parent's job
_LAUNCHER_PREFIXES = ("PMI_", "PMIX_", "HYDI_", "HYDRA_", "MPI_LOCALNRANKS", "MPI_LOCALRANKID", "OMPI_", "SLURM_STEP_")


def child_environment(env: Mapping[str, str] | None = None) -> dict[str, str]:
    """The environment for a LAMMPS child process: ours without an MPI launcher's rank variables."""
    env = dict(os.environ if env is None else env)
    return {k: v for k, v in env.items() if not k.startswith(_LAUNCHER_PREFIXES)}


@dataclass(frozen=True)
class RunResult:
    argv: Sequence[str]
    returncode: int
    stdout: str
    stderr: str
    workdir: Path

    @property
    def ok(self) -> bool:
        return self.returncode == 0

    def error_message(self) -> str:
        """The LAMMPS ERROR line(s), from the output or the log; else the signal that stopped
        the run from outside, if one did; else empty."""
        lines = error_lines(self.stdout + self.stderr)
        log = self.workdir / "log.lammps"
        if not lines and log.exists():
            lines = error_lines(log.read_text(errors="replace"))
        if not lines and (name := stopping_signal(self.returncode)) is not None:
            lines = [f"stopped by {name} (exit status {self.returncode}) from outside the run: "
                     "a time or memory limit, or by hand"]
        return "\n".join(lines)


def run_lammps(
    input_file: str | os.PathLike,
    workdir: str | os.PathLike,
    variables: Mapping[str, object] | None = None,
    nprocs: int = 1,
    timeout: float | None = None,
    check: bool = True,
) -> RunResult:
    """Run LAMMPS in ``workdir`` and return its outcome; raise on failure when ``check``."""
    workdir = Path(workdir)
    workdir.mkdir(parents=True, exist_ok=True)
    argv = build_argv(Path(input_file).resolve(), variables, nprocs, log_file="log.lammps", screen=True)
    env = child_environment()
    env.setdefault("OMP_NUM_THREADS", "1")
    # errors='replace': LAMMPS echoes input lines, which may hold bytes that are not UTF-8
    proc = subprocess.run(argv, cwd=workdir, capture_output=True, text=True, encoding="utf-8", errors="replace",
                          timeout=timeout, env=env)
    result = RunResult(argv, proc.returncode, proc.stdout, proc.stderr, workdir)
    if check and not result.ok:
        raise RuntimeError(f"LAMMPS failed ({' '.join(argv)}):\n{result.error_message() or proc.stderr[-2000:]}")
    return result


def error_lines(output: str) -> list[str]:
    """The ERROR lines of a LAMMPS (or LIGGGHTS) output."""
    return [ln for ln in output.splitlines() if "ERROR" in ln]


def stopping_signal(returncode: int) -> str | None:
    """The name of the signal that stopped a LAMMPS run, from its exit status, or None.

    -N: the process itself was killed by signal N; 256 - N: the wheel's ``lmp`` launcher, whose
    LAMMPS binary was killed, passes the child's -N to ``sys.exit``; 128 + N: a shell or
    ``mpiexec`` reporting a killed child.  The ranges do not overlap for N < 32."""
    if -32 < returncode < 0:
        number = -returncode
    elif 225 <= returncode <= 255:
        number = 256 - returncode
    elif 129 <= returncode <= 159:
        number = returncode - 128
    else:
        return None
    try:
        return signal.Signals(number).name
    except ValueError:
        return f"signal {number}"


def failure_message(run_dir: Path, returncode: int, output: str) -> str:
    """Why a LAMMPS run failed: its ERROR lines; else the signal that stopped it (killed from
    outside: a job's time or memory limit, or by hand); else the end of its output."""
    errors = error_lines(output)
    if errors:
        return f"LAMMPS failed in {run_dir}: " + "\n".join(errors)
    name = stopping_signal(returncode)
    if name is not None:
        last = " | ".join(ln.strip() for ln in output.strip().splitlines()[-3:])
        return (f"LAMMPS in {run_dir} was stopped by {name} (exit status {returncode}), from outside the run: "
                f"a job's time or memory limit, or by hand; erosim run --resume {run_dir} runs it again "
                f"(its output ended: {last})")
    return f"LAMMPS failed in {run_dir} (exit status {returncode}): " + output[-2000:]
