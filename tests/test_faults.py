"""Faults injected into single-impact runs: SIGKILL of LAMMPS at a random point, a torn final
dump (a kill while LAMMPS writes it), SIGKILL of the analysis at random points, and a full disk.
After each, `erosim run --resume` ends with the summary of the uninterrupted run: every number
identical where it runs LAMMPS again from the start (serial LAMMPS and the analysis are
deterministic, so the tolerance is zero), the same impact to round-off where it continues from a
checkpoint (tests/test_checkpoint.py); the analysis never measures a torn dump."""

import json
import os
import shutil
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

import datafiles
from erosim.analysis.dumps import TornDump, read_dump
from erosim.atomic import WriteError
from erosim.cli import main as cli
from erosim.launch.local import build_argv
from erosim.workflow.rundir import write_json_atomic
from erosim.workflow.run_index import read_index

PYTHON = [sys.executable, "-c", "import sys; from erosim.cli import main; sys.exit(main())"]
ENV = {**os.environ, "PYTHONPATH": str(datafiles.ROOT / "python"), "OMP_NUM_THREADS": "1"}
RESULTS = ("summary.json", "results.h5", "profile.png", "target.png")


def _numbers(summary):
    return {k: v for k, v in summary.items() if k not in ("wall_seconds", "cpu_seconds")}


def _same_impact(text, resumed, summary):
    """The resumed run is the uninterrupted one: identical when it ran again from the start; when
    it went on from a checkpoint, the same to round-off (a restart re-neighbours, so sums run in
    another order): depth within a hundredth of a spacing, rebound within 0.1 %, the same tumbling
    and mechanism (discrete profile measures such as the crater width may move by a cell)."""
    if "ran again from the start" in text:
        assert _numbers(resumed) == _numbers(summary)
        return
    assert "continued from checkpoint." in text
    assert abs(resumed["depth_um"] - summary["depth_um"]) < 0.01 * summary["spacing_um"]
    assert resumed["rebound_speed_mps"] == pytest.approx(summary["rebound_speed_mps"], rel=1e-3)
    assert (resumed["tumbling"], resumed["mechanism"]) == (summary["tumbling"], summary["mechanism"])


def _copy(run_dir, dest, drop=()):
    shutil.copytree(run_dir, dest)
    for name in drop:
        (dest / name).unlink(missing_ok=True)
    return dest


def _resume(run_dir, capsys):
    capsys.readouterr()
    assert cli(["run", "--resume", str(run_dir), "--no-progress"]) == 0
    return capsys.readouterr().out, json.loads((run_dir / "summary.json").read_text())


# ------------------------------------------------------------------ torn dumps

def test_torn_dumps_are_detected_wherever_they_are_cut(square_run, tmp_path):
    run_dir, _ = square_run
    whole = (run_dir / "target_final.dump").read_bytes()
    rows = read_dump(run_dir / "target_final.dump")
    assert rows.shape == (3400, 10)
    header_end = whole.index(b"ITEM: ATOMS")
    rng = np.random.default_rng(9)
    cuts = [header_end // 2, header_end + 5, len(whole) - 1, whole.rindex(b"\n", 0, len(whole) - 1) + 1]
    cuts += [int(c) for c in rng.integers(header_end + 100, len(whole) - 2, 6)]
    for cut in cuts:
        torn = tmp_path / "torn.dump"
        torn.write_bytes(whole[:cut])
        with pytest.raises(TornDump, match="torn.dump: .*erosim run --resume"):
            read_dump(torn)


def test_kill_while_writing_the_final_dump_then_resume(square_run, tmp_path, capsys):
    """The final dump cut mid-row (what SIGKILL during write_dump leaves: no finished marker,
    no results): `erosim analyze` refuses it naming the file, --resume reruns LAMMPS and gives
    the uninterrupted run's summary."""
    run_dir, summary = square_run
    cut = _copy(run_dir, tmp_path / "cut", drop=RESULTS + ("lammps.finished.json",))
    dump = cut / "target_final.dump"
    text = dump.read_bytes()
    dump.write_bytes(text[: int(0.6 * len(text))])
    assert cli(["analyze", str(cut)]) == 2
    err = capsys.readouterr().err
    assert "target_final.dump" in err and ("cut short" in err or "announces 3400 atoms" in err)
    assert not (cut / "summary.json").exists()
    out, resumed = _resume(cut, capsys)
    assert "did not finish; ran again from the start (it has no complete checkpoint)" in out
    assert _numbers(resumed) == _numbers(summary)
    assert read_dump(dump).shape == (3400, 10)


def test_lammps_killed_inside_the_final_dump_write_then_resume(square_run, tmp_path, capsys):
    """A real SIGKILL while LAMMPS is inside write_dump: target_final.dump is made a pipe, so
    LAMMPS blocks in the write once the test has read 100 kB of it and is killed there; the
    bytes it had written become the file, as on a disk.  --resume reruns and gives the
    uninterrupted run's numbers."""
    run_dir, summary = square_run
    work = _copy(run_dir, tmp_path / "w", drop=RESULTS + ("lammps.finished.json", "target_final.dump"))
    os.mkfifo(work / "target_final.dump")
    lmp = subprocess.Popen(build_argv("in.lammps", log_file="log.lammps"), cwd=work, env=ENV,
                           start_new_session=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    with open(work / "target_final.dump", "rb") as pipe:      # opens once LAMMPS opens it to write
        written = b""
        while len(written) < 100_000:
            chunk = pipe.read(4096)
            assert chunk, "LAMMPS closed the dump early"
            written += chunk
        os.killpg(lmp.pid, signal.SIGKILL)
        lmp.wait()
    (work / "target_final.dump").unlink()
    (work / "target_final.dump").write_bytes(written)
    assert cli(["analyze", str(work)]) == 2
    assert "target_final.dump" in capsys.readouterr().err
    text, resumed = _resume(work, capsys)
    # killed after the run's last step: it goes on from the last checkpoint
    assert "did not finish; continued from checkpoint." in text
    _same_impact(text, resumed, summary)


def test_lammps_killed_at_a_random_point_then_resume(square_run, tmp_path, capsys):
    run_dir, summary = square_run
    out = tmp_path / "runs"
    proc = subprocess.Popen(PYTHON + ["run", str(datafiles.SQUARE_60UM), "--out", str(out), "--no-progress"],
                            env=ENV, start_new_session=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 120
    while not list(out.glob("*/log.lammps")) and time.time() < deadline:
        time.sleep(0.05)
    time.sleep(float(np.random.default_rng(4).uniform(0.5, 3.0)))    # into the impact
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    (killed,) = [p for p in out.iterdir() if p.is_dir()]
    assert not (killed / "summary.json").exists() and not (killed / "lammps.finished.json").exists()
    assert [e["status"] for e in read_index(out)] == ["created"]
    text, resumed = _resume(killed, capsys)
    assert "did not finish" in text
    _same_impact(text, resumed, summary)
    assert [e["status"] for e in read_index(out)] == ["created", "finished"]


def test_torn_group_dump_falls_back_to_the_group_before(tmp_path, capsys):
    """A sequence whose last group dump was cut (a kill while writing it, after LAMMPS listed
    the group): the group counts as not done, --resume recomputes it from the restart of the
    group before, and ends where the uninterrupted run ended (within 1e-3 of a spacing:
    a continued run re-derives forces, so it is not bitwise)."""
    from erosim.workflow.sequence import completed_groups

    out = tmp_path / "runs"
    assert cli(["run", str(datafiles.TINY_SEQUENCE), "--out", str(out), "--no-progress"]) == 0
    (full,) = [p for p in out.iterdir() if p.is_dir()]
    cut = _copy(full, tmp_path / "cut", drop=("dose.json",))
    dump = cut / "target_group_3.dump"
    dump.write_bytes(dump.read_bytes()[:-700])
    assert completed_groups(cut) == 2
    text, _ = _resume_sequence(cut, capsys)
    assert "2 group(s) complete" in text and completed_groups(cut) == 3
    a, b = read_dump(full / "target_group_3.dump"), read_dump(dump)
    assert np.max(np.abs(a[:, 2:4] - b[:, 2:4])) < 1e-3 * 60e-6
    assert json.loads((cut / "dose.json").read_text()) == json.loads((full / "dose.json").read_text())


def _resume_sequence(run_dir, capsys):
    capsys.readouterr()
    assert cli(["run", "--resume", str(run_dir), "--no-progress"]) == 0
    return capsys.readouterr().out, json.loads((run_dir / "dose.json").read_text())


# ------------------------------------------------------------------ killed analysis

def test_analysis_killed_at_random_points_then_resume(square_run, tmp_path, capsys):
    """`erosim analyze` is killed three times at random moments; a reader never finds a torn
    result (each is absent or complete), and --resume analyses again without rerunning LAMMPS."""
    run_dir, summary = square_run
    work = _copy(run_dir, tmp_path / "a", drop=RESULTS)
    t0 = time.perf_counter()
    subprocess.run(PYTHON + ["analyze", str(work)], env=ENV, check=True, capture_output=True)
    full = time.perf_counter() - t0
    assert _numbers(json.loads((work / "summary.json").read_text())) == _numbers(summary)
    stamp = (work / "target_final.dump").stat().st_mtime_ns, (work / "lammps.out").stat().st_size
    rng = np.random.default_rng(11)
    for delay in rng.uniform(0.3 * full, 0.95 * full, 3):
        for name in RESULTS:
            (work / name).unlink(missing_ok=True)
        proc = subprocess.Popen(PYTHON + ["analyze", str(work)], env=ENV, stdout=subprocess.DEVNULL,
                                stderr=subprocess.DEVNULL)
        time.sleep(delay)
        proc.send_signal(signal.SIGKILL)
        proc.wait()
        if (work / "summary.json").exists():        # finished before the kill: complete, not torn
            assert _numbers(json.loads((work / "summary.json").read_text())) == _numbers(summary)
        if (work / "results.h5").exists():
            import h5py

            with h5py.File(work / "results.h5") as h5:
                assert h5["summary"].attrs["depth_um"] == summary["depth_um"]
        (work / "summary.json").unlink(missing_ok=True)
        text, resumed = _resume(work, capsys)
        assert "the LAMMPS run is complete, analysing it again" in text
        assert _numbers(resumed) == _numbers(summary)
        assert resumed["wall_seconds"] == summary["wall_seconds"]
        assert not list(work.glob(".*.tmp"))
    assert ((work / "target_final.dump").stat().st_mtime_ns, (work / "lammps.out").stat().st_size) == stamp


def test_ensemble_member_killed_in_its_analysis_is_only_analysed_again(tmp_path, capsys):
    out = tmp_path / "runs"
    assert cli(["ensemble", str(datafiles.TINY_SCENE), "--vary", "erodent.speed_mps=30", "--workers", "1",
                "--out", str(out)]) == 0
    (edir,) = [p for p in out.iterdir() if p.is_dir()]
    member = edir / "member-0000"
    before = json.loads((member / "summary.json").read_text())
    stamp = (member / "log.lammps").stat().st_mtime_ns
    for name in RESULTS + ("results.json",):
        (member / name).unlink(missing_ok=True)
    (edir / "results.json").unlink()
    assert cli(["ensemble", "--resume", str(edir), "--workers", "1"]) == 0
    assert (member / "log.lammps").stat().st_mtime_ns == stamp            # LAMMPS not rerun
    assert json.loads((member / "summary.json").read_text()) == before


# ------------------------------------------------------------------ full disk

@pytest.fixture
def small_disk(tmp_path):
    """A 2 MB tmpfs (root only; skipped otherwise), unmounted afterwards."""
    mount = tmp_path / "disk"
    mount.mkdir()
    if os.geteuid() != 0 or shutil.which("mount") is None:
        pytest.skip("mounting a small tmpfs needs root")
    done = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=2M", "tmpfs", str(mount)], capture_output=True)
    if done.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here: {done.stderr.decode(errors='replace').strip()}")
    yield mount
    subprocess.run(["umount", "-l", str(mount)], check=False)


def _fill(disk, leave_bytes):
    """Fill the disk, then give back leave_bytes; returns the filler file."""
    filler = disk / "filler"
    with open(filler, "wb") as fh:
        try:
            while True:
                fh.write(b"\0" * 65536)
                fh.flush()
        except OSError:
            pass
    with open(filler, "r+b") as fh:
        fh.truncate(max(0, filler.stat().st_size - leave_bytes))
    return filler


def test_full_disk_keeps_old_results_and_names_the_file(small_disk):
    from erosim.analysis.store import write_results
    from erosim.samples.sample_file import write_sample
    from erosim.workflow.run_index import record

    write_json_atomic(small_disk / "summary.json", {"depth_um": 1.0})
    record(small_disk, small_disk / "run-1", "created")
    _fill(small_disk, 0)
    big = {"values": list(range(200000))}
    with pytest.raises(WriteError, match=r"no space left on device while writing .*summary.json"):
        write_json_atomic(small_disk / "summary.json", big)
    with pytest.raises(WriteError, match=r"no space left on device while writing .*results.h5"):
        write_results(small_disk / "results.h5", "rhomboid_2d", {"depth_um": 1.0}, trajectory=np.zeros((50000, 22)))
    with pytest.raises(WriteError, match=r"no space left on device while writing .*sample.json"):
        write_sample(small_disk / "sample.json", {"particles": big["values"]})
    with pytest.raises(WriteError, match="index.jsonl"):
        record(small_disk, small_disk / "run-2", "created", note="x" * 100000)
    assert json.loads((small_disk / "summary.json").read_text()) == {"depth_um": 1.0}
    assert [e["run"] for e in read_index(small_disk)] == ["run-1"]
    assert sorted(p.name for p in small_disk.iterdir()) == ["filler", "index.jsonl", "index.lock", "summary.json"]


def test_full_disk_during_a_run_then_resume(small_disk, tmp_path, capsys):
    """LAMMPS meets the full disk while writing its dumps: `erosim run` stops with the cause,
    nothing claims to be finished; with space freed, --resume completes it, and the summary is
    that of the same scene run on a roomy disk."""
    assert cli(["run", str(datafiles.TINY_SCENE), "--out", str(tmp_path / "roomy"), "--no-progress"]) == 0
    (roomy,) = [p for p in (tmp_path / "roomy").iterdir() if p.is_dir()]
    out = small_disk / "runs"
    filler = _fill(small_disk, 64 * 1024)
    capsys.readouterr()
    assert cli(["run", str(datafiles.TINY_SCENE), "--out", str(out), "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert "No space left on device" in err or "no space left on device" in err
    (run_dir,) = [p for p in out.iterdir() if p.is_dir()]
    assert not (run_dir / "summary.json").exists() and not (run_dir / "lammps.finished.json").exists()
    assert json.loads((run_dir / "scene.json").read_text())["kind"] == "rhomboid_2d"     # intact
    assert [e["status"] for e in read_index(out)] == ["created", "failed"]
    assert "No space left on device" in read_index(out)[-1]["error"]
    filler.unlink()
    _, resumed = _resume(run_dir, capsys)
    assert _numbers(resumed) == _numbers(json.loads((roomy / "summary.json").read_text()))
    assert [e["status"] for e in read_index(out)] == ["created", "failed", "finished"]


def test_stale_temporaries_of_killed_writers_are_removed(tmp_path):
    """SIGKILL leaves a writer's temporary behind; --resume removes those of dead processes and
    keeps those of live ones (another process may be writing)."""
    from erosim.atomic import remove_stale_temporaries

    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True)
    stale = tmp_path / f".summary.json.{int(dead.stdout)}.tmp"
    stale.write_text("{")
    sleeper = subprocess.Popen(["sleep", "30"])
    try:
        live = tmp_path / f".results.h5.{sleeper.pid}.tmp"
        live.write_text("x")
        (tmp_path / "summary.json").write_text("{}")
        assert remove_stale_temporaries(tmp_path) == [stale]
        assert live.exists() and (tmp_path / "summary.json").exists() and not stale.exists()
    finally:
        sleeper.kill()
        sleeper.wait()
