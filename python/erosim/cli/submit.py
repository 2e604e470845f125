"""``erosim submit scene.toml --scheduler slurm|pbs``: prepare a run directory and a job script."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

from ..atomic import write_text_atomic
from ..launch.local import venv_bin
from ..launch.schedulers import JobRequest, display, job_script, submit_argv
from ..spec.scene import load_scene
from ..workflow import single_impact
from ..workflow.rundir import new_scene_run_dir


def add_parser(sub):
    p = sub.add_parser("submit", help="write (and submit) an HPC job for a scene")
    p.add_argument("scene")
    p.add_argument("--scheduler", choices=["slurm", "pbs"], required=True)
    p.add_argument("--nodes", type=int, default=1)
    p.add_argument("--tasks-per-node", type=int, default=None, help="default: the scene's run.nprocs")
    p.add_argument("--walltime", default="01:00:00")
    p.add_argument("--partition")
    p.add_argument("--account")
    p.add_argument("--out", default="runs")
    p.add_argument("--dry-run", action="store_true", help="print the job script, submit nothing")


def main(args) -> int:
    scene = load_scene(args.scene)
    req = JobRequest(name=scene.scene.name, workdir="/placeholder", scheduler=args.scheduler, nodes=args.nodes,
                     tasks_per_node=args.tasks_per_node or scene.run.nprocs, walltime=args.walltime,
                     partition=args.partition, account=args.account, lmp=venv_bin("lmp"),
                     mpiexec=venv_bin("mpiexec"), erosim=venv_bin("erosim"))
    req.check()
    if args.dry_run:
        print(job_script(JobRequest(**{**req.__dict__, "workdir": str(Path(args.out).resolve() / "RUN_DIR")})), end="")
        return 0
    run_dir = new_scene_run_dir(args.out, args.scene, scene)
    single_impact.prepare(scene.impact(), run_dir, scene.run.checkpoint_steps)
    req = JobRequest(**{**req.__dict__, "workdir": str(run_dir.resolve())})
    script = write_text_atomic(run_dir / "job.sh", job_script(req))
    argv = submit_argv(req, str(script))
    if shutil.which(argv[0]) is None:
        print(f"erosim submit: {argv[0]} not found; job script written to {script}; submit it with: {display(argv)}")
        return 0
    out = subprocess.run(argv, capture_output=True, text=True, cwd=run_dir)
    (run_dir / "submit.out").write_text(out.stdout + out.stderr)
    if out.returncode != 0:
        raise RuntimeError(f"{display(argv)} failed: {out.stderr.strip()}")
    print(out.stdout.strip())
    return 0
