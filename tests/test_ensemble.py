"""Ensembles: the plan of a sweep, running over a process pool, resuming without recomputing."""

import json

import pytest

from erosim.cli import main as cli
from erosim.workflow import ensemble

TINY = """
[scene]
name = "tiny"
[target]
spacing_um = 80
[erodent]
speed_mps = 29
[run]
max_time_us = 40
"""


def test_plan_is_the_product_of_the_variations_and_names_a_bad_member():
    import tomllib

    base = tomllib.loads(TINY)
    members = ensemble.plan(base, ensemble.parse_vary(["erodent.speed_mps=20,30,40", "contact.friction=0,0.1"]))
    assert len(members) == 6
    assert {m["variations"]["erodent.speed_mps"] for m in members} == {20, 30, 40}
    with pytest.raises(ValueError, match="ensemble member 1"):
        ensemble.plan(base, ensemble.parse_vary(["erodent.speed_mps=20,-5"]))
    with pytest.raises(ValueError, match="table.key"):
        ensemble.parse_vary(["speed=3"])


def test_ensemble_runs_resumes_and_reanalyses_only_what_it_must(tmp_path, capsys):
    scene = tmp_path / "tiny.toml"
    scene.write_text(TINY)
    assert cli(["ensemble", str(scene), "--vary", "physics.thermal_softening=true,false", "--workers", "2",
                "--out", str(tmp_path / "runs")]) == 0
    (edir,) = (tmp_path / "runs").iterdir()
    results = json.loads((edir / "results.json").read_text())
    assert set(results) == {"0", "1"} and all("summary" in r for r in results.values())
    kept = edir / "member-0000" / "summary.json"
    stamp = kept.stat().st_mtime_ns
    # lose member 1 as if the session had been killed, then resume
    (edir / "member-0001" / "summary.json").unlink()
    (edir / "results.json").write_text(json.dumps({"0": results["0"]}))
    assert cli(["ensemble", "--resume", str(edir), "--workers", "1"]) == 0
    again = json.loads((edir / "results.json").read_text())
    assert set(again) == {"0", "1"}
    assert kept.stat().st_mtime_ns == stamp                     # member 0 was not recomputed
    assert again["1"]["summary"]["depth_um"] == pytest.approx(results["1"]["summary"]["depth_um"], rel=1e-9)
    # reanalyse: nothing runs, the finished members are analysed again, their launch's seconds kept
    log = edir / "member-0000" / "log.lammps"
    log_stamp = log.stat().st_mtime_ns
    spoilt = json.loads(kept.read_text())
    wall = spoilt["wall_seconds"]
    spoilt["depth_um"] = -1.0
    kept.write_text(json.dumps(spoilt))
    (edir / "member-0001" / "lammps.finished.json").unlink()         # as if member 1 had not finished
    assert cli(["ensemble", "--resume", str(edir), "--reanalyze"]) == 0
    fresh = json.loads((edir / "results.json").read_text())
    assert fresh["0"]["summary"]["depth_um"] == pytest.approx(results["0"]["summary"]["depth_um"], rel=1e-9)
    assert fresh["0"]["summary"]["wall_seconds"] == wall and "reanalysed_with" in fresh["0"]["summary"]
    assert "reanalysed_with" not in fresh["1"]["summary"]               # kept as it was
    assert log.stat().st_mtime_ns == log_stamp
    assert cli(["ensemble", str(scene), "--reanalyze"]) == 2
    assert "--reanalyze: give --resume DIR" in capsys.readouterr().err


def test_members_are_parsed_by_number_and_range_and_a_bad_one_is_named():
    assert ensemble.parse_members("0-3,7, 9", 10) == {0, 1, 2, 3, 7, 9}
    with pytest.raises(ValueError, match="10 not among the members"):
        ensemble.parse_members("2,10", 10)
    with pytest.raises(ValueError, match="'5-3' runs backwards"):
        ensemble.parse_members("5-3", 10)
    with pytest.raises(ValueError, match="'x' is not a number"):
        ensemble.parse_members("1,x", 10)


def test_a_share_of_the_members_runs_and_resume_runs_the_rest(tmp_path, capsys):
    """Three members: --members 0,2 runs those two only; --resume then runs member 1 alone."""
    scene = tmp_path / "tiny.toml"
    scene.write_text(TINY)
    assert cli(["ensemble", str(scene), "--vary", "erodent.speed_mps=20,25,29", "--members", "0,2", "--workers", "2",
                "--out", str(tmp_path / "runs")]) == 0
    (edir,) = (tmp_path / "runs").iterdir()
    assert set(json.loads((edir / "results.json").read_text())) == {"0", "2"}
    assert not (edir / "member-0001" / "summary.json").exists()
    assert "1 not run" in capsys.readouterr().out
    stamp = (edir / "member-0000" / "summary.json").stat().st_mtime_ns
    assert cli(["ensemble", "--resume", str(edir), "--workers", "1"]) == 0
    assert set(json.loads((edir / "results.json").read_text())) == {"0", "1", "2"}
    assert (edir / "member-0000" / "summary.json").stat().st_mtime_ns == stamp
    assert cli(["ensemble", "--resume", str(edir), "--members", "3"]) == 2
    assert "--members '3': 3 not among the members (0-2)" in capsys.readouterr().err


def test_ensemble_job_array(tmp_path):
    scene = tmp_path / "tiny.toml"
    scene.write_text(TINY)
    assert cli(["ensemble", str(scene), "--vary", "erodent.speed_mps=20,30,40", "--scheduler", "slurm",
                "--out", str(tmp_path / "runs")]) == 0
    (edir,) = (tmp_path / "runs").iterdir()
    job = (edir / "job.sh").read_text()
    assert "#SBATCH --array=0-2" in job and 'member-$(printf %04d "$SLURM_ARRAY_TASK_ID")' in job
    assert all((edir / f"member-{k:04d}" / "in.lammps").is_file() for k in range(3))


def test_run_members_is_checked_before_anything_is_created(tmp_path, capsys):
    """erosim run --members: a range outside the sample's 124 particles, or a scene that is no
    sample, is refused by name and leaves no run directory."""
    from datafiles import SAMPLE_3D_SCENES

    out = tmp_path / "runs"
    assert cli(["run", str(SAMPLE_3D_SCENES[1]), "--members", "100-124", "--out", str(out)]) == 2
    assert "--members '100-124': 124 not among the members (0-123)" in capsys.readouterr().err
    scene = tmp_path / "tiny.toml"
    scene.write_text(TINY)
    assert cli(["run", str(scene), "--members", "0", "--out", str(out)]) == 2
    assert "--members: only for sample scenes" in capsys.readouterr().err
    assert not out.exists() or not any(out.iterdir())
