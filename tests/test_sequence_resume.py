"""Launch groups with a restart after each: a run killed during a group resumes from the last
complete group, recomputes nothing finished, and ends where an uninterrupted run ends."""

import os
import signal
import subprocess
import time

import numpy as np
import pytest

from erosim.launch.local import build_argv
from erosim.spec.rhomboid import RhomboidImpact
from erosim.spec.sequence import SequenceImpacts
from erosim.workflow import sequence


def _spec():
    single = RhomboidImpact(long_diagonal_m=1.0e-3, speed_mps=60.0, alpha_deg=60.0, theta_deg=0.0, spacing_m=80e-6,
                            viscosity_alpha=0.0, viscosity_beta=0.0)
    return SequenceImpacts(single=single, n_erodents=3, group_size=1, impact_width_m=1.0e-3, seed=5)


def _final_erodents(run_dir):
    rows = []
    for f in sorted(run_dir.glob("erodent.*.txt")):
        rows.append(np.loadtxt(f, ndmin=2))
    traj = np.vstack(rows)
    last_step = traj[:, 0].max()
    return traj[traj[:, 0] == last_step][:, 3:9]


def test_killed_run_resumes_from_the_last_complete_group(tmp_path):
    spec = _spec()
    full = tmp_path / "full"
    full.mkdir()
    sequence.prepare(spec, full)
    sequence.run(full)
    assert sequence.completed_groups(full) == 3

    cut = tmp_path / "cut"
    cut.mkdir()
    sequence.prepare(spec, cut)
    proc = subprocess.Popen(build_argv("in.lammps", log_file="log.lammps"), cwd=cut, start_new_session=True,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 300
    while sequence.completed_groups(cut) < 1 and time.time() < deadline:
        time.sleep(0.05)
    time.sleep(0.5)                                # well into group 2
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    assert sequence.completed_groups(cut) == 1
    stamp = (cut / "group_1.restart").stat().st_mtime_ns

    sequence.run(cut)                              # resume
    assert sequence.completed_groups(cut) == 3
    assert (cut / "group_1.restart").stat().st_mtime_ns == stamp      # not recomputed
    assert (cut / "in.resume_1.lammps").is_file()
    # the resumed part's energy guard compares with the total at the start of the whole run:
    # rendered in full, and the resumed guard's own reference (written again) is that value
    e0 = float((cut / "energy_reference.txt").read_text())
    ref = next(ln for ln in (cut / "in.resume_1.lammps").read_text().splitlines() if ln.startswith("variable E0REF"))
    assert float(ref.split()[-1]) == e0 and e0 > 0.0
    assert e0 == float((full / "energy_reference.txt").read_text())
    # the resumed part's clock goes on from the restart (LAMMPS alone would start it at 0 again)
    ends_full, ends_cut = sequence.group_ends(full), sequence.group_ends(cut)
    assert ends_cut[1] == ends_full[1]
    for g in (2, 3):
        assert ends_cut[g].time_s == pytest.approx(ends_full[g].time_s, rel=1e-3)
    a, b = _final_erodents(full), _final_erodents(cut)
    scale = np.abs(a).max(axis=0) + 1e-30
    assert np.max(np.abs(a - b) / scale) < 1e-3
    # the target after the last group agrees as well
    ta = np.loadtxt(full / "target_group_3.dump", skiprows=9)
    tb = np.loadtxt(cut / "target_group_3.dump", skiprows=9)
    assert np.max(np.abs(ta[:, 2:4] - tb[:, 2:4])) < 1e-3 * 80e-6 * 10


def _activations(text):
    return [line.split()[1] for line in text.splitlines() if line.strip().startswith("activate")]


def test_erodent_file_is_seeded_and_groups_activate_in_turn():
    spec = _spec()
    text = spec.erodent_file()
    assert text == _spec().erodent_file()
    assert _activations(text) == ["0.0", "after_previous", "after_previous"]
    clock = spec.model_copy(update={"activation": "clock"})
    assert [float(a) for a in _activations(clock.erodent_file())] == pytest.approx(
        [0.0, spec.group_time(), 2 * spec.group_time()])


def test_later_members_of_a_group_go_with_its_first():
    spec = _spec().model_copy(update={"n_erodents": 5, "group_size": 2})
    assert _activations(spec.erodent_file()) == ["0.0", "with_previous", "after_previous", "with_previous",
                                                 "after_previous"]
