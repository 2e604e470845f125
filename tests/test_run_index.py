"""Several runs into one output root at once: distinct run directories, and the shared index
(index.jsonl, appended under an fcntl lock) keeps every event whole."""

import json
import os
import subprocess
import sys
from concurrent.futures import ProcessPoolExecutor

import datafiles
from erosim.workflow.run_index import latest_status, read_index, record

ENV = {**os.environ, "PYTHONPATH": str(datafiles.ROOT / "python"), "OMP_NUM_THREADS": "1"}


def _writer(root, worker, n):
    for k in range(n):
        # long lines (over the 4 kB a pipe write keeps whole) so that an unlocked append could tear
        record(root, f"{root}/run-{worker}", "created", k=k, pad="x" * 5000)
    return worker


def test_concurrent_writers_keep_every_index_line_whole(tmp_path):
    with ProcessPoolExecutor(max_workers=8) as pool:
        list(pool.map(_writer, [str(tmp_path)] * 8, range(8), [25] * 8))
    events = read_index(tmp_path)
    assert len(events) == 200
    for worker in range(8):
        ks = [e["k"] for e in events if e["run"] == f"run-{worker}"]
        assert ks == list(range(25))               # each writer's events whole and in order
    assert len((tmp_path / "index.jsonl").read_text().splitlines()) == 200


def test_three_runs_at_once_into_one_root(tmp_path):
    out = tmp_path / "runs"
    argv = [sys.executable, "-c", "import sys; from erosim.cli import main; sys.exit(main())", "run",
            str(datafiles.TINY_SCENE), "--out", str(out), "--no-progress"]
    procs = [subprocess.Popen(argv, env=ENV, stdout=subprocess.PIPE, stderr=subprocess.PIPE) for _ in range(3)]
    for p in procs:
        _, err = p.communicate(timeout=300)
        assert p.returncode == 0, err.decode()
    dirs = sorted(p for p in out.iterdir() if p.is_dir())
    assert len(dirs) == 3
    summaries = [json.loads((d / "summary.json").read_text()) for d in dirs]
    for s in summaries[1:]:                        # no run wrote into another's directory
        assert {k: v for k, v in s.items() if k not in ("wall_seconds", "cpu_seconds")} == \
            {k: v for k, v in summaries[0].items() if k not in ("wall_seconds", "cpu_seconds")}
    status = latest_status(out)
    assert sorted(status) == [d.name for d in dirs]
    assert {e["status"] for e in status.values()} == {"finished"}
    assert len(read_index(out)) == 6
