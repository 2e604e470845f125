"""Run directories: unique under concurrency, atomic JSON, self-describing."""

import json
from concurrent.futures import ProcessPoolExecutor

from erosim.workflow.rundir import new_run_dir, versions, write_json_atomic


def _make(root):
    return str(new_run_dir(root, "same-label"))


def test_concurrent_runs_into_one_root_get_distinct_directories(tmp_path):
    with ProcessPoolExecutor(max_workers=4) as pool:
        dirs = list(pool.map(_make, [str(tmp_path)] * 32))
    assert len(set(dirs)) == 32
    assert len(list(tmp_path.iterdir())) == 32


def test_json_is_replaced_atomically_and_leaves_no_temporary(tmp_path):
    path = tmp_path / "summary.json"
    write_json_atomic(path, {"a": 1})
    write_json_atomic(path, {"a": 2})
    assert json.loads(path.read_text()) == {"a": 2}
    assert [p.name for p in tmp_path.iterdir()] == ["summary.json"]


def test_versions_name_the_code_and_the_engine():
    v = versions()
    assert v["erosim"] and v["lammps_wheel"] == "2025.7.22.4.0"
    assert v["erosim_git"] is None or len(v["erosim_git"]) == 40


def test_the_finished_marker_names_the_software_lammps_ran_with(tmp_path):
    """versions.json is written when a run is prepared; an ensemble member may be launched hours
    later, after the plugin was rebuilt.  The finished marker reads the versions at launch, so
    a run whose versions.json names another plugin (as if rebuilt in between) is recorded with
    the one it ran with, and versions.json keeps the preparation's."""
    from erosim.spec.rhomboid import impact_for_case
    from erosim.workflow import single_impact

    run_dir = tmp_path / "run"
    run_dir.mkdir()
    # row 1 on a 6 x 2 mm target at 80 um: a few seconds
    single_impact.prepare(impact_for_case(1, spacing_m=80e-6, target_width_m=6.0e-3, target_depth_m=2.0e-3),
                          run_dir, checkpoint_steps=0)
    stale = {**json.loads((run_dir / "versions.json").read_text()), "plugin_sha256": "0" * 64}
    write_json_atomic(run_dir / "versions.json", stale)
    single_impact.run(run_dir, progress=False)
    launched = json.loads((run_dir / "lammps.finished.json").read_text())["versions"]
    assert launched["plugin_sha256"] == versions()["plugin_sha256"] != stale["plugin_sha256"]
    assert launched["lammps_wheel"] == versions()["lammps_wheel"]
    assert json.loads((run_dir / "versions.json").read_text()) == stale
