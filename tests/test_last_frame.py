"""erosim analyze RUN --last-frame: a single impact stopped early, measured at its last dump.

Row 1 (the square, corner first, 29 m/s) at 80 um on a 6 x 2 mm target, dumped every 100
steps: once to its end, once with an energy guard so tight (0.01 %) that it stops the run at
step 750, while the erodent is still pressing into the target."""

import json
import re
import shutil
from pathlib import Path

import numpy as np
import pytest

from erosim.analysis.erodents import COL
from erosim.cli import main as cli
from erosim.spec.rhomboid import impact_for_case
from erosim.workflow import single_impact
from erosim.workflow.last_frame import LAST_FRAME_DIR, analyze_last_frame, final_dump_columns

DX = 80e-6


def _run(base, name, **extra):
    spec = impact_for_case(1, spacing_m=DX, target_width_m=6e-3, target_depth_m=2e-3, dump_every=100, **extra)
    run_dir = base / name
    run_dir.mkdir()
    single_impact.prepare(spec, run_dir)
    try:
        single_impact.run(run_dir, nprocs=1, progress=False)
        error = None
    except RuntimeError as exc:
        error = str(exc)
    return run_dir, error


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    base = tmp_path_factory.mktemp("last_frame")
    finished, error = _run(base, "finished")
    assert error is None
    stopped, error = _run(base, "stopped", energy_tolerance=1e-4)
    return {"finished": finished, "stopped": stopped, "error": error}


def test_a_run_stopped_by_its_guard_is_measured_at_its_last_dump(runs, tmp_path):
    run_dir = tmp_path / "stopped"
    shutil.copytree(runs["stopped"], run_dir)
    stop_step = int(re.search(r"at step (\d+)", runs["error"]).group(1))
    assert not (run_dir / "target_final.dump").exists()
    s = analyze_last_frame(run_dir)
    lf = s["last_frame"]
    # the latest dump before the stop, and why the run stopped, as LAMMPS said it
    assert lf["frame_step"] == 100 * (stop_step // 100) and lf["source_dump"] == f"target.{lf['frame_step']}.dump"
    assert lf["stop_reason"].startswith("ERROR: fix sph/solid/energy_guard") and not lf["run_finished"]
    # still pressing in: slowed, not yet rebounded
    assert lf["erodent_has_struck"] and lf["erodent_in_contact"] and 0.0 < lf["erodent_speed_mps"] < 29.0
    assert s["rebound_speed_mps"] is None and s["rebound_angle_deg"] is None
    # the trajectory is cut at the frame: the tip has gone down as far as the crater floor, to a
    # spacing (the full trajectory's lowest point would not be)
    traj = np.loadtxt(run_dir / LAST_FRAME_DIR / "erodent.txt")
    assert traj[-1, COL["step"]] == lf["frame_step"]
    first = np.argmax(traj[:, COL["contacts"]] > 0)
    pressed = 1e6 * (traj[first, COL["y"]] - traj[-1, COL["y"]])
    assert s["depth_um"] > 0.0 and abs(s["depth_um"] - pressed) < 1e6 * DX
    # the run directory is left as it was: nothing there says it finished
    assert not (run_dir / "summary.json").exists()
    assert json.loads((run_dir / LAST_FRAME_DIR / "summary.json").read_text())["last_frame"] == lf


def test_the_frame_is_rewritten_in_the_final_dumps_columns(runs, tmp_path):
    """The periodic dump has more columns (epdot, seq) than target_final.dump; the staged frame
    has the final dump's, with the periodic one's values."""
    run_dir = tmp_path / "stopped"
    shutil.copytree(runs["stopped"], run_dir)
    s = analyze_last_frame(run_dir)
    columns = final_dump_columns(run_dir / "in.lammps")
    staged = (run_dir / LAST_FRAME_DIR / "target_final.dump").read_text().splitlines()
    source = (run_dir / s["last_frame"]["source_dump"]).read_text().splitlines()
    assert staged[8] == "ITEM: ATOMS " + " ".join(columns) and staged[:8] == source[:8]
    names = source[8].split()[2:]
    a = np.loadtxt(staged[9:])
    b = np.loadtxt(source[9:])
    for k, name in enumerate(columns):
        np.testing.assert_array_equal(a[:, k], b[:, names.index(name)])


def test_a_torn_last_dump_is_passed_over(runs, tmp_path):
    run_dir = tmp_path / "stopped"
    shutil.copytree(runs["stopped"], run_dir)
    newest = max(run_dir.glob("target.*.dump"), key=lambda p: int(p.name.split(".")[1]))
    text = newest.read_text()
    newest.write_text(text[: len(text) // 2])             # killed while writing it
    s = analyze_last_frame(run_dir)
    assert s["last_frame"]["frame_step"] == int(newest.name.split(".")[1]) - 100


def test_a_finished_run_at_its_last_dump_reads_its_end_to_a_spacing(runs, tmp_path):
    """The last dump of the finished run falls in the erodent's last contact, 60 steps before the
    end: the crater there is its final one to a spacing (what remains is the elastic spring-back
    under the lifting tip)."""
    run_dir = tmp_path / "finished"
    shutil.copytree(runs["finished"], run_dir)
    final = single_impact.analyze(run_dir)
    s = analyze_last_frame(run_dir)
    assert s["last_frame"]["run_finished"] and s["last_frame"]["stop_reason"] is None
    assert abs(s["depth_um"] - final["depth_um"]) < 1e6 * DX
    assert abs(s["lip_um"] - final["lip_um"]) < 1e6 * DX
    assert json.loads((run_dir / "summary.json").read_text())["depth_um"] == final["depth_um"]   # untouched


def test_the_command_measures_the_last_frame_and_says_why_the_run_stopped(runs, tmp_path, capsys):
    run_dir = tmp_path / "stopped"
    shutil.copytree(runs["stopped"], run_dir)
    assert cli(["analyze", str(run_dir)]) != 0
    assert "--last-frame measures a stopped run" in capsys.readouterr().err
    assert cli(["analyze", str(run_dir), "--last-frame"]) == 0
    out = capsys.readouterr().out
    assert "measured at step" in out and "the run stopped: ERROR: fix sph/solid/energy_guard" in out
    assert cli(["analyze", str(run_dir), "--last-frame"]) == 0     # again: the staged directory is made anew


def test_what_last_frame_cannot_measure_is_refused_by_name(runs, tmp_path):
    run_dir = tmp_path / "stopped"
    shutil.copytree(runs["stopped"], run_dir)
    (run_dir / LAST_FRAME_DIR).mkdir()
    (run_dir / LAST_FRAME_DIR / "notes.txt").write_text("mine")
    with pytest.raises(FileExistsError, match="was not made by --last-frame"):
        analyze_last_frame(run_dir)
    shutil.rmtree(run_dir / LAST_FRAME_DIR)
    for p in run_dir.glob("target.*.dump"):
        p.unlink()
    with pytest.raises(FileNotFoundError, match=r"no complete target.<step>.dump"):
        analyze_last_frame(run_dir)
    scene = json.loads((run_dir / "scene.json").read_text())
    (run_dir / "scene.json").write_text(json.dumps({**scene, "kind": "sequence_2d"}))
    with pytest.raises(ValueError, match="measures single impacts"):
        analyze_last_frame(run_dir)


def test_an_isolated_3d_impact_at_its_last_dump(tmp_path):
    """A 100 um alumina sphere at 117 m/s, 15 um: finished, its last frame reads its end to a
    spacing and its rebound to 1 %; stopped by a 0.01 % guard before it has struck, the frame
    has no crater and no rebound (the erodent still flies at its launch speed)."""
    from erosim.samples.sample_file import spheres
    from erosim.spec.isolated import IsolatedImpact, Piece
    from erosim.workflow import isolated

    rec = spheres(1, 0, 100.0, 3800.0, subdivisions=1)[0]
    out = {}
    for name, extra in (("finished", {}), ("early", {"energy_tolerance": 1e-4})):
        spec = IsolatedImpact(pieces=[Piece(**p) for p in rec["pieces"]], speed_mps=117.0, alpha_deg=90.0,
                              spacing_m=15e-6, max_time_s=2e-6, dump_every=20, **extra)
        run_dir = tmp_path / name
        run_dir.mkdir()
        isolated.prepare(spec, run_dir)
        try:
            isolated.run(run_dir, nprocs=1, progress=False)
        except RuntimeError:
            assert name == "early"
        out[name] = (isolated.analyze(run_dir) if name == "finished" else None, analyze_last_frame(run_dir))
    final, last = out["finished"]
    assert last["last_frame"]["erodent_has_struck"] and not last["last_frame"]["erodent_in_contact"]
    assert abs(last["depth_um"] - final["depth_um"]) < 15.0
    assert last["rebound_speed_mps"] == pytest.approx(final["rebound_speed_mps"], rel=0.01)
    _, early = out["early"]
    assert not early["last_frame"]["erodent_has_struck"] and early["last_frame"]["stop_reason"].startswith("ERROR")
    assert early["rebound_speed_mps"] is None and early["depth_um"] == 0.0
    assert early["last_frame"]["erodent_speed_mps"] == pytest.approx(117.0, rel=1e-9)
    # a validate row stopped so early has no crater to report, and says why
    from erosim.workflow.last_frame import partial_figures

    assert partial_figures(tmp_path / "early")["error"].endswith("comes before the erodent struck: no crater to measure")


def test_partial_figures_are_the_last_frames_or_none_where_there_is_nothing_to_measure(runs, tmp_path):
    from erosim.workflow.last_frame import partial_figures

    run_dir = tmp_path / "stopped"
    shutil.copytree(runs["stopped"], run_dir)
    figures = partial_figures(run_dir)
    s = json.loads((run_dir / LAST_FRAME_DIR / "summary.json").read_text())
    assert figures["depth_um"] == s["depth_um"] > 0
    assert figures["lip_um"] == (s["lip_um"] or None)      # as in a finished row: no pile-up yet, no lip
    assert figures["frame_step"] == s["last_frame"]["frame_step"] and figures["erodent_in_contact"]
    assert figures["stop_reason"].startswith("ERROR: fix sph/solid/energy_guard")
    # a finished run (its failure is its analysis's) and no run at all: nothing to measure this way
    assert partial_figures(runs["finished"]) is None and partial_figures(None) is None
    assert partial_figures(tmp_path / "never-made") is None
    for p in run_dir.glob("target.*.dump"):
        p.unlink()
    assert "no complete target.<step>.dump" in partial_figures(run_dir)["error"]


STOPPED_RUN = {}                          # the stopped run a stand-in row copies (set before the pool forks)


def _run_or_stop(run_dir, case, *args):
    """Stands in for validate's run: point 1 gives a row, point 2 stops as the guard stopped
    the fixture's run (its files copied into the row's directory)."""
    if int(case["point"]) == 2:
        shutil.copytree(STOPPED_RUN["dir"], run_dir, dirs_exist_ok=True)
        raise RuntimeError(f"LAMMPS failed in {run_dir}: {STOPPED_RUN['error']}")
    return {"point": 1, "depth_um": 120.0, "lip_um": 40.0, "crater_area_um2": 1.0, "crater_volume_mm3": 1.0,
            "rebound_speed_mps": 1.0, "rebound_angle_deg": 90.0, "tumbling": "none", "mechanism": "pile-up",
            "removed_particles": 0, "cpu_s": 1.0, "wall_s": 1.0, "particles": 10, "run_dir": run_dir}


def test_validate_measures_a_stopped_row_at_its_last_frame_outside_the_means(runs, tmp_path, monkeypatch, capsys):
    """Row 2 stops on the guard: it stays failed, with every quantity None and out of the MAPE
    (row 1's alone), and carries its last frame's figures with their errors against row 2's
    measured 212 um; the Markdown report lists it apart.  --reanalyze measures it again."""
    import erosim.cli.validate as validate
    from erosim.analysis.validation_report import markdown

    STOPPED_RUN.update(dir=str(runs["stopped"]), error=runs["error"])
    monkeypatch.setattr(validate, "_run_case", _run_or_stop)
    cases = tmp_path / "cases.csv"
    cases.write_text("point,angularity_deg,v_mps,theta_deg,alpha_deg,depth_um,lip_um,mechanism\n"
                     "1,45,29,0,90,114,47,pile-up\n2,45,46,0,90,212,83,pile-up\n")
    out = tmp_path / "report.json"
    argv = ["validate", "rhomboid", str(cases), "--spacing-um", "80", "--out", str(tmp_path / "runs"), "--workers", "1"]
    assert cli([*argv, "-o", str(out)]) == 1
    rep = json.loads(out.read_text())
    ok, stopped = rep["rows"]
    assert stopped["error"].startswith("LAMMPS failed") and stopped["depth_um"] is None
    lf = stopped["last_frame"]
    measured = json.loads((Path(stopped["run_dir"]) / LAST_FRAME_DIR / "summary.json").read_text())
    assert lf["depth_um"] == measured["depth_um"] > 0
    assert lf["error_percent_depth_um"] == pytest.approx(100 * (lf["depth_um"] / 212 - 1))
    assert rep["mape_percent"]["depth_um"] == pytest.approx(100 * (120 / 114 - 1))
    assert rep["stopped_rows_measured"] == [2]
    assert "at its last dump" in capsys.readouterr().out
    md = markdown(rep, cases, tmp_path / "report.md").read_text()
    section = md.split("## Rows stopped before their end")[1]
    assert "| 2 |" in section and "fix sph/solid/energy_guard" in section and "in contact" in section
    # analysed again from the earlier report: the stopped row's frame is measured anew
    shutil.rmtree(Path(stopped["run_dir"]) / LAST_FRAME_DIR)
    again = tmp_path / "again.json"
    assert cli([*argv, "-o", str(again), "--resume", str(out), "--points", "none", "--reanalyze"]) == 0
    rep2 = json.loads(again.read_text())
    assert rep2["rows"][1]["last_frame"]["depth_um"] == lf["depth_um"] and rep2["stopped_rows_measured"] == [2]


@pytest.mark.parametrize(("failure", "hinted"), [
    ("ERROR: fix sph/solid/energy_guard: energy loss: the total energy v_etot = 1 at step 750", True),
    ("was stopped by SIGTERM (exit status 241), from outside the run", False),   # --resume is its remedy
])
def test_erosim_run_of_an_impact_a_guard_stopped_names_last_frame(tmp_path, monkeypatch, capsys, failure, hinted):
    from datafiles import TINY_SCENE

    def stopped(run_dir, **_):
        raise RuntimeError(f"LAMMPS in {run_dir}: {failure}")

    monkeypatch.setattr(single_impact, "run", stopped)
    assert cli(["run", str(TINY_SCENE), "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert failure in err and ("--last-frame` measures the impact as it stood" in err) == hinted
