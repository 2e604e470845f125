"""Checkpoints of single impacts: a run killed between checkpoints continues from the newest
complete one and ends where an uninterrupted run ends; a torn checkpoint is never read; the
parts of a resumed run are joined with the later part's rows winning."""

import json
import os
import signal
import subprocess
import time
import warnings

import numpy as np
import pytest

from erosim.analysis.energy import energy_columns
from erosim.analysis.lammps_output import current_rows, numeric_rows, run_parts
from erosim.cli import main as cli
from erosim.launch.local import build_argv
from erosim.spec.rhomboid import impact_for_case
from erosim.workflow import checkpoint, single_impact
from erosim.workflow.checkpoint import MAGIC, is_complete_restart, latest_checkpoint
from erosim.workflow.rundir import versions

DX = 80e-6


def _spec():
    # row 1 on a 6 x 2 mm target at 80 um: 2380 steps, a few seconds
    return impact_for_case(1, spacing_m=DX, target_width_m=6.0e-3, target_depth_m=2.0e-3)


def _killed(run_dir, spec, after="checkpoint.b.restart", checkpoint_steps=200):
    """run_dir prepared and launched, killed (SIGKILL, as by a scheduler) shortly after `after` is complete."""
    run_dir.mkdir(parents=True)
    single_impact.prepare(spec, run_dir, checkpoint_steps=checkpoint_steps)
    proc = subprocess.Popen(build_argv("in.lammps", log_file="log.lammps"), cwd=run_dir, start_new_session=True,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 120
    while not is_complete_restart(run_dir / after) and time.time() < deadline and proc.poll() is None:
        time.sleep(0.01)
    time.sleep(0.2)
    assert proc.poll() is None, "the run ended before it could be killed"
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    assert single_impact.lammps_finished(run_dir) is None
    return run_dir


@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory):
    run_dir = tmp_path_factory.mktemp("full")
    single_impact.prepare(_spec(), run_dir, checkpoint_steps=200)
    single_impact.run(run_dir, progress=False)
    return run_dir, single_impact.analyze(run_dir)


def test_a_killed_impact_continues_from_its_newest_checkpoint(tmp_path, uninterrupted):
    full, s_full = uninterrupted
    cut = _killed(tmp_path / "cut", _spec())
    newest = latest_checkpoint(cut)
    assert newest is not None
    wall, how = single_impact.resume(cut)
    assert how == f"continued from {newest.name} as part 1 (in.resume_1.lammps)"
    # the resumed guard compares with the start of the whole run, not of the part
    e0 = float(np.loadtxt(cut / "energy.txt", ndmin=2)[0, 10])
    resumed = (cut / "in.resume_1.lammps").read_text()
    assert f"variable E0REF index {e0!r}" in resumed and f"variable RESTART index {newest.name}" in resumed
    assert "reference " + repr(e0) in (cut / "log.in.resume_1.lammps").read_text()
    assert not list(cut.glob("checkpoint.*.restart"))           # removed once the run has ended
    s_cut = single_impact.analyze(cut)
    # the same impact: a restart re-neighbours, so sums run in another order and the two runs
    # part at round-off (a few 1e-5 of the rebound, observed); a crater within a hundredth of a
    # spacing and a rebound within 0.1 % leave room for that and nothing else
    assert abs(s_cut["depth_um"] - s_full["depth_um"]) < 0.01 * 1e6 * DX
    assert s_cut["rebound_speed_mps"] == pytest.approx(s_full["rebound_speed_mps"], rel=1e-3)
    assert s_cut["tumbling"] == s_full["tumbling"]
    assert s_cut["energy_drift_percent"] == pytest.approx(s_full["energy_drift_percent"], abs=0.01)
    # the joined histories run once through time, as long as the uninterrupted run's
    traj, traj_full = single_impact._trajectory(cut), single_impact._trajectory(full)
    assert np.all(np.diff(traj[:, 0]) > 0) and traj[-1, 0] == traj_full[-1, 0]
    # and its clock goes on from the checkpoint's time (LAMMPS alone restarts it)
    assert np.all(np.diff(traj[:, 1]) > 0) and traj[-1, 1] == pytest.approx(traj_full[-1, 1], rel=1e-4)
    energy = energy_columns(cut)
    assert np.all(np.diff(energy["v_t"]) > 0)
    assert len(energy["v_t"]) == len(energy_columns(full)["v_t"])
    # the cost of both parts: the killed one up to the checkpoint the second started from
    assert 0.0 < single_impact.cpu_seconds(cut) < 10 * json.loads((full / "lammps.finished.json").read_text())[
        "cpu_seconds"]
    assert single_impact.ranks(cut) == 1          # as the last part ran


def test_a_torn_checkpoint_is_passed_over_for_the_complete_one(tmp_path, uninterrupted):
    """Killed while it wrote the newer checkpoint: the older, complete one is used."""
    cut = _killed(tmp_path / "cut", _spec(), after="checkpoint.a.restart")
    time.sleep(0.05)
    a, b = cut / "checkpoint.a.restart", cut / "checkpoint.b.restart"
    if not b.is_file():        # the run was killed before it reached step 400: give it a second file
        b.write_bytes(a.read_bytes())
    os.utime(b, ns=(a.stat().st_mtime_ns + 10**9,) * 2)
    with open(b, "r+b") as fh:         # cut short, as a kill during the write leaves it
        fh.truncate(b.stat().st_size // 2)
    assert latest_checkpoint(cut) == a
    wall, how = single_impact.resume(cut)
    assert how.startswith("continued from checkpoint.a.restart")
    s = single_impact.analyze(cut)
    assert abs(s["depth_um"] - uninterrupted[1]["depth_um"]) < 0.01 * 1e6 * DX


def test_another_plugin_runs_the_impact_again_from_the_start(tmp_path):
    """A checkpoint holds the state of the models that wrote it: with a changed plugin the
    run starts again (saying why), the parts of the old one discarded."""
    cut = _killed(tmp_path / "cut", _spec(), after="checkpoint.a.restart")
    (cut / "in.resume_1.lammps").write_text("# a part of the run before\n")
    (cut / "energy.1.txt").write_text("# stale\n0 1 2\n")
    recorded = json.loads((cut / "versions.json").read_text())
    (cut / "versions.json").write_text(json.dumps({**recorded, "plugin_sha256": "0" * 64}))
    wall, how = single_impact.resume(cut)
    assert how.startswith("ran again from the start (its checkpoint cannot be continued: plugin_sha256 was '000")
    assert not (cut / "energy.1.txt").exists() and not (cut / "in.resume_1.lammps").exists()
    assert single_impact.lammps_finished(cut) == cut / "lammps.finished.json"
    assert json.loads((cut / "versions.json").read_text())["plugin_sha256"] == recorded["plugin_sha256"]


def test_a_changed_template_runs_the_impact_again_from_the_start(tmp_path):
    """The parts of one run must run one input: where the template renders another in.lammps
    than the run started with, the checkpoint is not continued."""
    cut = _killed(tmp_path / "cut", _spec(), after="checkpoint.a.restart")
    script = cut / "in.lammps"
    script.write_text(script.read_text().replace("thermo 500", "thermo 250"))
    assert "renders another in.lammps now" in single_impact.continuation_refused(cut, _spec(), versions())
    wall, how = single_impact.resume(cut)
    assert how.startswith("ran again from the start (its checkpoint cannot be continued: rhomboid_2d.lmp.j2 renders")


def test_erosim_run_resume_continues_a_single_impact(tmp_path, capsys):
    cut = _killed(tmp_path / "cut", _spec(), after="checkpoint.a.restart")
    assert cli(["run", "--resume", str(cut), "--no-progress"]) == 0
    out = capsys.readouterr().out
    assert "the LAMMPS run did not finish; continued from checkpoint." in out
    summary = json.loads((cut / "summary.json").read_text())
    assert summary["cpu_seconds"] > 0.0 and summary["depth_um"] > 0.0


def test_validate_resume_continues_an_unfinished_row_in_its_directory(tmp_path, capfd, monkeypatch):
    """A validation killed while a row ran: --resume REPORT goes on with that row's run
    directory from its checkpoint instead of running the row again."""
    from erosim.cli.validate import SphRung, _spec as validate_spec, read_cases

    cases = tmp_path / "cases.csv"
    cases.write_text("point,angularity_deg,v_mps,theta_deg,alpha_deg,depth_um,lip_um,mechanism\n"
                     "1,45,29,0,90,114,47,pile-up\n")
    case = read_cases(cases)[0]
    row_dir = _killed(tmp_path / "runs" / "point-001", validate_spec(case, SphRung(80.0)), after="checkpoint.a.restart",
                      checkpoint_steps=100)
    # the report as validate leaves it when killed before its first row finished: written as the
    # rows start, the row pending and naming its run directory
    first = tmp_path / "first.json"

    def killed_at_the_start(*args, **kwargs):
        raise KeyboardInterrupt

    with monkeypatch.context() as m:
        m.setattr("concurrent.futures.ProcessPoolExecutor", killed_at_the_start)
        with pytest.raises(KeyboardInterrupt):
            cli(["validate", "rhomboid", str(cases), "--spacing-um", "80", "-o", str(first),
                 "--out", str(tmp_path / "killed")])
    report = json.loads(first.read_text())
    assert report["rows"][0]["error"] == "not run: still running when this report was written"
    assert report["rows"][0]["run_dir"].startswith(str(tmp_path / "killed"))
    report["rows"][0]["run_dir"] = str(row_dir)        # the killed row of this test ran there
    first.write_text(json.dumps(report))
    out = tmp_path / "report.json"
    assert cli(["validate", "rhomboid", str(cases), "--spacing-um", "80", "--resume", str(first), "-o", str(out),
                "--out", str(tmp_path / "unused"), "--workers", "1"]) == 0
    text = capfd.readouterr().out
    assert f"point 1: continuing {row_dir}" in text and "as part 1" in text
    row = json.loads(out.read_text())["rows"][0]
    assert row["run_dir"] == str(row_dir) and row["depth_um"] > 0.0 and not row.get("error")
    assert not (tmp_path / "unused").exists()


def _restart_file(path, body=b"x" * 100, complete=True):
    path.write_bytes(MAGIC + body + (MAGIC if complete else b""))


def test_only_a_restart_file_with_both_magic_strings_counts(tmp_path):
    a, b = tmp_path / "checkpoint.a.restart", tmp_path / "checkpoint.b.restart"
    assert latest_checkpoint(tmp_path) is None
    _restart_file(a)
    _restart_file(b, complete=False)
    os.utime(b, ns=(a.stat().st_mtime_ns + 10**9,) * 2)
    assert is_complete_restart(a) and not is_complete_restart(b)
    assert latest_checkpoint(tmp_path) == a                     # the newer one is torn
    _restart_file(b)
    os.utime(b, ns=(a.stat().st_mtime_ns + 10**9,) * 2)
    assert latest_checkpoint(tmp_path) == b
    (tmp_path / "short.restart").write_bytes(MAGIC[:8])
    assert not is_complete_restart(tmp_path / "short.restart")
    checkpoint.remove_checkpoints(tmp_path)
    assert latest_checkpoint(tmp_path) is None and not a.exists() and not b.exists()


def test_later_parts_supersede_what_an_earlier_part_wrote_after_their_start():
    # part 0 ran to step 700 before it was killed; part 1 resumed from step 400, part 2 from 600
    keep = current_rows([np.array([0, 200, 400, 600, 700]), np.array([400, 600, 800]), np.array([600, 800, 1000])])
    assert [k.tolist() for k in keep] == [[True, True, False, False, False], [True, False, False],
                                          [True, True, True]]
    # a part resumed from an older checkpoint than the one before it started from
    keep = current_rows([np.array([0, 200, 400]), np.array([400, 600]), np.array([200, 400, 600, 800])])
    assert [k.sum() for k in keep] == [1, 0, 4]


def test_parts_are_listed_in_the_order_written_and_a_torn_last_line_dropped(tmp_path):
    for name in ("energy.txt", "energy.10.txt", "energy.2.txt"):
        (tmp_path / name).write_text("# header\n1 2\n")
    assert [p.name for p in run_parts(tmp_path, "energy")] == ["energy.txt", "energy.2.txt", "energy.10.txt"]
    torn = tmp_path / "torn.txt"
    torn.write_text("# t a\n1 2\n3 4\n5")
    assert numeric_rows(torn, torn_end_ok=True).tolist() == [[1, 2], [3, 4]]
    torn.write_text("# t a\n1 2\n3 4\n5\n")
    assert numeric_rows(torn, torn_end_ok=True).tolist() == [[1, 2], [3, 4]]
    with pytest.raises(ValueError):
        numeric_rows(torn)
    # a run stopped before its first output row: an empty table, and no warning
    torn.write_text("# t a\n")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert numeric_rows(torn).size == 0


def test_a_resumed_part_needs_the_initial_energy_and_checkpoints_are_counted_in_steps():
    spec = _spec()
    with pytest.raises(ValueError, match="initial total energy"):
        spec.template_values(part=1, restart_file="checkpoint.a.restart")
    with pytest.raises(ValueError, match="checkpoint_steps = -1 must be >= 0"):
        spec.template_values(checkpoint_steps=-1)
    assert spec.template_values()["CHECKPOINT"] == 1000 and spec.template_values(0)["CHECKPOINT"] == 0


def test_the_checkpoint_interval_is_a_run_setting_of_the_scene(tmp_path):
    import datafiles
    from erosim.spec.scene import SceneError, parse_scene

    text = datafiles.SQUARE_60UM.read_text()
    scene = parse_scene(text + "\n" if "[run]" not in text else text)
    assert scene.run.checkpoint_steps == 1000
    none = scene.model_copy(update={"run": scene.run.model_copy(update={"checkpoint_steps": 0})})
    single_impact.prepare(none.impact(), tmp_path, none.run.checkpoint_steps)
    assert "variable CHECKPOINT index 0\n" in (tmp_path / "in.lammps").read_text()
    bad = text.replace("[run]", "[run]\ncheckpoint_steps = -5") if "[run]" in text else text + "\n[run]\ncheckpoint_steps = -5\n"
    with pytest.raises(SceneError, match="checkpoint_steps"):
        parse_scene(bad)


def test_a_job_submitted_again_goes_on_from_the_checkpoint(tmp_path, uninterrupted):
    """The job script of erosim submit, run (by bash, as a PBS job on one rank) in a run
    directory killed at its time limit: it continues the newest checkpoint with the scheduler's
    launcher, removes the checkpoints, marks LAMMPS finished and analyses; run once more, it does
    nothing, and killed in its analysis it only analyses when submitted again."""
    from erosim.launch.local import venv_bin
    from erosim.launch.schedulers import JobRequest, job_script

    cut = _killed(tmp_path / "cut", _spec())
    job = cut / "job.sh"
    job.write_text(job_script(JobRequest(name="again", workdir=str(cut), scheduler="pbs", lmp=venv_bin("lmp"),
                                         mpiexec=venv_bin("mpiexec"), erosim=venv_bin("erosim"))))
    done = subprocess.run(["bash", str(job)], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert "continued from checkpoint." in done.stderr and (cut / "log.in.resume_1.lammps").is_file()
    assert not list(cut.glob("checkpoint.*.restart"))
    summary = json.loads((cut / "summary.json").read_text())
    assert abs(summary["depth_um"] - uninterrupted[1]["depth_um"]) < 0.01 * 1e6 * DX
    stamp = (cut / "summary.json").stat().st_mtime_ns
    assert subprocess.run(["bash", str(job)], timeout=60).returncode == 0
    assert (cut / "summary.json").stat().st_mtime_ns == stamp and not (cut / "in.resume_2.lammps").exists()
    # killed in its analysis: the marker it wrote after LAMMPS tells erosim the run is complete,
    # so the job submitted again only analyses
    assert single_impact.lammps_finished(cut) == cut / "lammps.in.resume_1.finished.json"
    (cut / "summary.json").unlink()
    log = (cut / "log.in.resume_1.lammps").stat().st_mtime_ns
    again = subprocess.run(["bash", str(job)], capture_output=True, text=True, timeout=120)
    assert again.returncode == 0 and "the LAMMPS run is complete" in again.stderr
    assert (cut / "summary.json").is_file() and (cut / "log.in.resume_1.lammps").stat().st_mtime_ns == log
    assert not (cut / "in.resume_2.lammps").exists()


def test_script_only_is_for_single_impacts(tmp_path, capsys):
    assert cli(["run", "--resume", str(tmp_path), "--script-only"]) != 0
    assert "--script-only: " + str(tmp_path) + " is no erosim run directory" in capsys.readouterr().err
    (tmp_path / "scene.json").write_text('{"kind": "sequence_2d"}')
    assert cli(["run", "--resume", str(tmp_path), "--script-only"]) != 0
    assert "is a sequence_2d run; only single impacts" in capsys.readouterr().err


def test_a_resume_without_a_usable_initial_energy_is_refused_naming_the_file(tmp_path):
    header = "# Time-averaged data for fix energy\n# TimeStep v_t v_etot\n"
    for first in ("0 0 0", "0 0 nan"):
        (tmp_path / "energy.txt").write_text(header + first + "\n50 1e-7 37.0\n")
        with pytest.raises(RuntimeError, match="energy.txt holds no initial total energy"):
            checkpoint.initial_total_energy(tmp_path)
    (tmp_path / "energy.txt").write_text(header + "0 0 37.001371875\n")
    assert checkpoint.initial_total_energy(tmp_path) == 37.001371875


def test_validate_resume_analyses_a_finished_row_whose_template_changed_and_reruns_an_unprepared_one(tmp_path):
    """What --resume does with the run directory of a row an earlier report left unfinished:
    - the run finished and only its analysis was lost (the validation was stopped, or a template
      was edited while it ran): it is analysed as it is, although the template now renders
      another in.lammps, since nothing more runs;
    - its preparation stopped before in.lammps was written (a template failed to render): it
      runs afresh, rather than --resume failing on the missing file."""
    from erosim.cli.validate import continuable_run_dir

    spec = _spec()
    finished = tmp_path / "finished"
    finished.mkdir()
    single_impact.prepare(spec, finished)
    script = finished / "in.lammps"
    script.write_text(script.read_text().replace("thermo 500", "thermo 250"))
    assert "renders another in.lammps now" in single_impact.continuation_refused(finished, spec, versions())
    assert continuable_run_dir({"run_dir": str(finished)}, spec) is None          # not finished: refused
    single_impact.finished_marker(finished).write_text(json.dumps({"wall_seconds": 1.0}))
    assert continuable_run_dir({"run_dir": str(finished)}, spec) == finished      # finished: analysed
    unprepared = tmp_path / "unprepared"
    unprepared.mkdir()
    single_impact.prepare(spec, unprepared)
    (unprepared / "in.lammps").unlink()
    assert "no in.lammps" in single_impact.continuation_refused(unprepared, spec, versions())
    assert continuable_run_dir({"run_dir": str(unprepared)}, spec) is None
