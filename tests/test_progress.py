"""erosim status: where a run stands, read off hand-written run directories whose figures can
be counted by hand (a thermo table of three lines, an ERROR line, a finished marker, a resumed
part), and one directory a live process named lmp works in."""

import json
import os
import signal
import subprocess
import time

import pytest

from erosim.cli import main as cli
from erosim.workflow.progress import SILENT_AFTER_S, describe, lammps_running_in, run_progress

HEADER = "   Step          Time            Dt           v_evy           v_wz         f_ero[5]       c_en[4]         v_etot          CPU      "


def _table(rows) -> str:
    return "\n".join([HEADER, *("  ".join(str(v) for v in r) for r in rows)]) + "\n"


def _run_dir(tmp_path, rows, tail="", name="run"):
    """A run directory as the rhomboid template writes it: TMAX 2 us, ETOL 2 %, one log."""
    d = tmp_path / name
    d.mkdir()
    (d / "in.lammps").write_text("variable TMAX index 2e-06\nvariable ETOL index 0.02\nrun 100000000\n")
    (d / "log.lammps").write_text("LAMMPS (29 Aug 2024)\n" + _table(rows) + tail)
    return d


# step, time, dt, v_evy, v_wz, contacts, internal energy, total, wall (thermo 'cpu')
ROWS = [(0, 0.0, 1e-9, -30.0, 0.0, 0, 0.0, 100.0, 0.0),
        (500, 5e-7, 1e-9, -25.0, 1.0, 12, 10.0, 99.5, 10.0),
        (1000, 1e-6, 1e-9, -20.0, 2.0, 15, 20.0, 99.0, 30.0)]


def test_a_run_is_read_at_its_last_thermo_line(tmp_path):
    d = _run_dir(tmp_path, ROWS)
    p = run_progress(d)
    # no LAMMPS process works in it here, and its log is fresh: another node, or just killed
    assert p.state == "not running here" and p.stop_reason is None and p.parts == 1
    assert (p.step, p.time_us, p.max_time_us, p.contacts, p.erodent_vy_mps) == (1000, 1.0, 2.0, 15, -20.0)
    assert p.energy_drift_percent == pytest.approx(-1.0) and p.energy_tolerance_percent == pytest.approx(2.0)
    # 500 steps in the last 20 s of wall time; 1 us to TMAX is 1000 steps of 1 ns: at most 40 s
    assert p.steps_per_s == pytest.approx(25.0) and p.at_most_s == pytest.approx(40.0)
    assert p.wall_s == 30.0 and p.checkpoint_age_s is None
    assert "1 us simulated per 40 s" in describe(p) and "energy -1.00 % (guard 2 %)" in describe(p)


def test_a_sinking_erodent_in_contact_is_said_to_turn_where_its_fitted_speed_reaches_zero(tmp_path):
    """ROWS: in contact from 0.5 us, -25 then -20 m/s 0.5 us apart, 10 m/s per us: zero 2 us
    after the last line, 2000 steps of 1 ns, at 25 steps/s 80 s; the approach line (no
    contact) is left out of the fit."""
    p = run_progress(_run_dir(tmp_path, ROWS))
    assert p.turn_in_us == pytest.approx(2.0) and p.turn_in_s == pytest.approx(80.0)
    assert "turns in about 2 us, 80 s at its present deceleration" in describe(p)
    # four lines in contact slowing unevenly (-24, -21, -20, -16 at 0..3 ns): the fit's slope is
    # 2.5 m/s per ns, so -16 m/s turns in 6.4 ns
    uneven = [(k, k * 1e-9, 1e-9, v, 0.0, 9, 0.0, 100.0, float(k)) for k, v in enumerate([-24.0, -21.0, -20.0, -16.0])]
    assert run_progress(_run_dir(tmp_path, uneven, name="uneven")).turn_in_us == pytest.approx(6.4e-3)
    leaving = [(*r[:3], -r[3], *r[4:]) for r in ROWS]                       # rising: it has turned
    approaching = [(*r[:5], 0, *r[6:]) for r in ROWS]                       # not yet in contact
    speeding = [ROWS[0], ROWS[2], (*ROWS[1][:1], 1.5e-6, *ROWS[1][2:])]     # -20 then -25: not slowing
    for name, rows in (("leaving", leaving), ("approaching", approaching), ("speeding", speeding)):
        q = run_progress(_run_dir(tmp_path, rows, name=name))
        assert q.turn_in_us is None and "turns in" not in describe(q), name
    stopped = _run_dir(tmp_path, ROWS, tail="ERROR: fix erodent: it passed through the target\n", name="stopped")
    assert run_progress(stopped).turn_in_us is None


def test_a_log_silent_for_long_is_reported_so(tmp_path):
    d = _run_dir(tmp_path, ROWS)
    p = run_progress(d, now=time.time() + SILENT_AFTER_S + 60)
    assert p.state == "silent" and p.at_most_s is None and p.silent_s > SILENT_AFTER_S


def test_a_stopped_run_names_its_error_and_a_finished_one_says_so(tmp_path):
    error = "ERROR: fix sph/solid/energy_guard: energy loss: the total energy v_etot = 97.9 at step 1050"
    stopped = _run_dir(tmp_path, ROWS, tail=error + "\nLast input line: run 100000000\n", name="stopped")
    p = run_progress(stopped)
    assert p.state == "stopped" and p.stop_reason == error and p.at_most_s is None
    assert describe(p).endswith(error)
    finished = _run_dir(tmp_path, ROWS, tail="Loop time of 30 on 1 procs\n", name="finished")
    (finished / "lammps.finished.json").write_text(json.dumps({"wall_seconds": 30.0}))
    assert run_progress(finished).state == "finished"
    empty = tmp_path / "empty"
    empty.mkdir()
    (empty / "in.lammps").write_text("run 1\n")
    assert run_progress(empty).state == "not started"
    with pytest.raises(FileNotFoundError, match="no in.lammps"):
        run_progress(tmp_path / "nowhere")


def test_a_resumed_run_is_read_at_its_latest_part(tmp_path):
    """Part 0 was killed at step 1000 (30 s), part 1 went on from the checkpoint at 500: the
    state is part 1's, the wall time both parts', the energy drift against part 0's start."""
    d = _run_dir(tmp_path, ROWS)
    (d / "in.resume_1.lammps").write_text("run 100000000\n")
    later = [(500, 5e-7, 1e-9, -25.0, 1.0, 12, 10.0, 99.5, 0.0),
             (1500, 1.5e-6, 1e-9, -10.0, 3.0, 4, 30.0, 98.0, 50.0)]
    (d / "log.in.resume_1.lammps").write_text(_table(later))
    p = run_progress(d)
    assert p.parts == 2 and p.step == 1500 and p.contacts == 4
    assert p.wall_s == 80.0 and p.steps_per_s == pytest.approx(20.0)
    assert p.energy_drift_percent == pytest.approx(-2.0)


def test_a_process_named_lmp_working_in_the_directory_makes_it_running(tmp_path):
    d = _run_dir(tmp_path, ROWS)
    assert not lammps_running_in(d)
    proc = subprocess.Popen(["bash", "-c", "exec -a lmp sleep 30"], cwd=d)
    # the wheel's `lmp` is a Python wrapper that waits (sleeps) for the binary it launched
    wrapper = subprocess.Popen(["bash", "-c", "exec -a lmp sleep 30"], cwd=d)
    try:
        for _ in range(50):                       # until exec has replaced bash
            if lammps_running_in(d):
                break
            time.sleep(0.05)
        assert run_progress(d).state == "running"
        proc.send_signal(signal.SIGSTOP)          # as a scheduler suspends a job
        for _ in range(50):
            if run_progress(d).state == "paused":
                break
            time.sleep(0.05)
        assert run_progress(d).state == "paused"
        proc.send_signal(signal.SIGCONT)
        old = time.time() - SILENT_AFTER_S - 60
        os.utime(d / "log.lammps", (old, old))
        for _ in range(50):
            if run_progress(d).state == "stalled":
                break
            time.sleep(0.05)
        assert run_progress(d).state == "stalled"
    finally:
        for p in (proc, wrapper):
            p.kill()
            p.wait()


def test_the_command_reads_a_validate_report_row_by_row(tmp_path, capsys):
    d = _run_dir(tmp_path, ROWS)
    report = tmp_path / "report.json"
    report.write_text(json.dumps({"rows": [{"point": 1, "run_dir": str(d)},
                                           {"point": 2, "run_dir": None, "error": "not run: not among --points"},
                                           {"point": 3, "run_dir": str(d), "error": "LAMMPS was stopped by SIGTERM"}]}))
    assert cli(["status", str(report)]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0].startswith("point 1: not running here; 1 us of at most 2; 15 contacts")
    assert out[1] == "point 2: not run: not among --points"
    assert "; the report: LAMMPS was stopped by SIGTERM" in out[2]      # what the report recorded, beside the files
    assert cli(["status", str(d), "--json"]) == 0
    record = json.loads(capsys.readouterr().out)
    assert record["step"] == 1000 and record["state"] == "not running here"
    (tmp_path / "bad.json").write_text("{}")
    assert cli(["status", str(tmp_path / "bad.json")]) == 2
    assert "not an erosim validate report" in capsys.readouterr().err


def test_an_ensemble_is_summed_up_by_state_and_lists_its_unfinished_members(tmp_path, capsys):
    """Three members: one finished, one stopped by its guard, one prepared and not started;
    the listing names the stopped one only, the last line counts all three."""
    ens = tmp_path / "ensemble"
    ens.mkdir()
    (ens / "plan.json").write_text("[]")
    done = _run_dir(ens, ROWS, tail="Loop time of 30 on 1 procs\n", name="member-0000")
    (done / "lammps.finished.json").write_text("{}")
    _run_dir(ens, ROWS, tail="ERROR: fix sph/solid/energy_guard: energy growth\n", name="member-0001")
    (ens / "member-0002").mkdir()
    (ens / "member-0002" / "in.lammps").write_text("run 1\n")
    assert cli(["status", str(ens)]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert len(lines) == 2 and lines[0].startswith("member-0001: stopped;")
    assert lines[1] == f"{ens}: 3 members: 1 finished, 1 not started, 1 stopped"
    assert cli(["status", str(ens), "--all"]) == 0
    assert len(capsys.readouterr().out.splitlines()) == 4
