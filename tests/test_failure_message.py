"""Why a LAMMPS run failed, as erosim reports it (erosim.launch.local.failure_message)."""

from pathlib import Path

import pytest

from erosim.launch.local import failure_message, stopping_signal

OUTPUT = "Setting up Verlet run ...\n   Step Time\n     0 0\n   500 5.5e-07\n"


@pytest.mark.parametrize("returncode, name", [(-15, "SIGTERM"), (-9, "SIGKILL"), (241, "SIGTERM"), (247, "SIGKILL"),
                                              (137, "SIGKILL"), (143, "SIGTERM"), (1, None), (2, None), (0, None)])
def test_the_stopping_signal_is_read_off_the_exit_status(returncode, name):
    """-N: killed itself; 256 - N: the wheel's lmp launcher exits with its killed child's -N;
    128 + N: a shell or mpiexec reports a killed child; 1 and 2 are LAMMPS's own errors."""
    assert stopping_signal(returncode) == name


def test_a_run_stopped_from_outside_says_so_instead_of_quoting_its_output():
    msg = failure_message(Path("runs/x"), 241, OUTPUT)
    assert msg.startswith("LAMMPS in runs/x was stopped by SIGTERM (exit status 241), from outside the run")
    assert "erosim run --resume runs/x" in msg and "Verlet" not in msg
    assert msg.endswith("(its output ended: Step Time | 0 0 | 500 5.5e-07)")


def test_error_lines_come_first_and_other_failures_quote_the_end_of_the_output():
    assert failure_message(Path("d"), 1, OUTPUT + "ERROR: Lost atoms (src/thermo.cpp:488)\n") == \
        "LAMMPS failed in d: ERROR: Lost atoms (src/thermo.cpp:488)"
    assert failure_message(Path("d"), 3, OUTPUT).endswith("   500 5.5e-07\n")


def test_run_lammps_names_the_signal_of_a_run_killed_from_outside(tmp_path):
    """A LAMMPS run that kills itself mid-run (its input's shell command sends SIGKILL to its
    own process) fails with the signal named, not with an empty message."""
    from erosim.launch.local import run_lammps

    script = tmp_path / "in.kill"
    script.write_text("units si\nshell 'kill -9 $PPID'\nprint 'not reached'\n")
    result = run_lammps(script, tmp_path / "run", check=False)
    assert not result.ok and "stopped by SIGKILL" in result.error_message()
    with pytest.raises(RuntimeError, match="stopped by SIGKILL"):
        run_lammps(script, tmp_path / "again")
