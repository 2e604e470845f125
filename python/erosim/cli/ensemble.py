"""``erosim ensemble scene.toml --vary table.key=v1,v2 ...``: independent runs over a process pool
(or a scheduler job array with --scheduler), resumable with ``--resume DIR``; ``--resume DIR
--reanalyze`` analyses the finished members again and runs nothing (also the statistics of an
unfinished sample so far)."""

from __future__ import annotations

import json
import tomllib
from pathlib import Path

from ..atomic import write_text_atomic
from ..launch.local import venv_bin
from ..launch.schedulers import JobRequest, job_script
from ..spec.scene import load_scene
from ..workflow import ensemble


def add_parser(sub):
    p = sub.add_parser("ensemble", help="run a parameter sweep of a scene")
    p.add_argument("scene", nargs="?", help="base scene (TOML); not needed with --resume")
    p.add_argument("--vary", action="append", default=[], help="table.key=v1,v2 (repeatable: all combinations)")
    p.add_argument("--workers", type=int, default=2, help="parallel runs (one MPI rank each)")
    p.add_argument("--out", default="runs")
    p.add_argument("--resume", help="ensemble directory to complete")
    p.add_argument("--scheduler", choices=["slurm", "pbs"], help="write a job array instead of running")
    p.add_argument("--walltime", default="01:00:00")
    p.add_argument("--reanalyze", action="store_true",
                   help="with --resume: analyse the finished members again with this version, run nothing")
    p.add_argument("--members", help="run only these members, e.g. 0-59,70 (a share of the ensemble for one job or "
                                     "session; the others wait for a later --resume)")
    p.add_argument("--mpi", action="store_true",
                   help="run the members over MPI ranks (mpi4py): start as mpiexec -n N erosim ensemble ... --mpi")


def main(args) -> int:
    if args.mpi and not args.resume:
        raise ValueError("--mpi: create the ensemble first (without --mpi), then run it with "
                         "mpiexec -n N erosim ensemble --resume DIR --mpi, so that one rank plans it")
    if args.reanalyze and (not args.resume or args.mpi or args.scheduler):
        raise ValueError("--reanalyze: give --resume DIR (an ensemble directory), without --mpi or --scheduler")
    if args.resume:
        ensemble_dir = Path(args.resume)
        if not (ensemble_dir / "plan.json").is_file():
            raise FileNotFoundError(f"{ensemble_dir}: not an ensemble directory (no plan.json)")
    else:
        if not args.scene:
            raise ValueError("give a scene file, or --resume DIR")
        scene = load_scene(args.scene)
        if scene.scene.kind == "sample_3d":      # one member per particle of the sample
            from ..workflow import sample_impacts
            from ..workflow.rundir import new_scene_run_dir

            if args.vary:
                raise ValueError("--vary: a sample_3d scene's members are its particles; vary a copy of the scene instead")
            ensemble_dir = new_scene_run_dir(args.out, args.scene, scene)
            sample_impacts.create(ensemble_dir, scene, Path(args.scene))
        else:
            base = tomllib.loads(Path(args.scene).read_text())
            ensemble_dir = ensemble.create(args.out, base, ensemble.parse_vary(args.vary))
        print(f"erosim ensemble: {ensemble_dir}")
    plan = json.loads((ensemble_dir / "plan.json").read_text())
    share = ensemble.parse_members(args.members, len(plan["members"])) if args.members else None
    if share is not None and (args.scheduler or args.reanalyze):
        raise ValueError("--members: not with --scheduler (the job array runs every member) or --reanalyze")
    if args.scheduler:
        n = len(plan["members"])
        req = JobRequest(name=ensemble_dir.name[:64].replace(" ", "_"), workdir=str(ensemble_dir.resolve()),
                         scheduler=args.scheduler, walltime=args.walltime, array=n, lmp=venv_bin("lmp"),
                         mpiexec=venv_bin("mpiexec"), erosim=venv_bin("erosim"))
        write_text_atomic(ensemble_dir / "job.sh", job_script(req))
        print(f"job array of {n} members: {ensemble_dir / 'job.sh'}")
        return 0
    if args.reanalyze:
        results = ensemble.reanalyze(ensemble_dir)
    else:
        results = ensemble.run(ensemble_dir, workers=args.workers, progress=not args.mpi,
                               executor="mpi" if args.mpi else "process", members=share)
    if args.mpi:
        from mpi4py import MPI

        if MPI.COMM_WORLD.rank != 0:
            return 0
    if plan.get("kind") == "sample_3d":
        from ..workflow import sample_impacts

        sample_impacts.finish(ensemble_dir, results)
    failed = [k for k, v in results.items() if "error" in v]
    waiting = len(plan["members"]) - len(results)
    print(f"{len(results) - len(failed)} member(s) done, {len(failed)} failed"
          f"{f', {waiting} not run' if waiting else ''}; results: {ensemble_dir / 'results.json'}")
    return 1 if failed else 0
