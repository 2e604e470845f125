"""``erosim run scene.toml``: run a scene locally (serial or MPI) into a new run directory."""

from __future__ import annotations

import contextlib
import sys
from pathlib import Path

from ..atomic import remove_stale_temporaries
from ..number_lists import describe_numbers
from ..partscale.spec import is_partscale_file
from ..spec.scene import load_scene
from ..workflow import ensemble, overlapping, sample_impacts, sequence, single_impact
from ..workflow.run_index import record
from ..workflow.rundir import new_scene_run_dir, write_json_atomic


def add_parser(sub):
    p = sub.add_parser("run", help="run a scene file locally")
    p.add_argument("scene", nargs="?", help="scene file (TOML); not needed with --resume")
    p.add_argument("--resume", help="run directory to complete: a sequence from its last finished launch group, "
                                    "a single impact from its newest checkpoint")
    p.add_argument("--np", type=int, default=None, help="MPI ranks (default: the scene's run.nprocs)")
    p.add_argument("--out", default="runs", help="directory that receives the run directory")
    p.add_argument("--no-progress", action="store_true")
    p.add_argument("--members", help="sample scenes: run only these members, e.g. 0-59,70 (a share of the sample; "
                                     "erosim ensemble --resume DIR runs the rest)")
    p.add_argument("--script-only", action="store_true",
                   help="with --resume, for a single impact: render the input that continues it (from its newest "
                        "checkpoint, else from the start), print its name ('finished' when LAMMPS has finished) "
                        "and run nothing (job scripts use this)")


def main(args) -> int:
    if getattr(args, "script_only", False):
        if not args.resume:
            raise ValueError("--script-only: give --resume DIR, the single impact to continue")
        return print_resume_script(Path(args.resume))
    if args.resume:
        return resume(Path(args.resume), args.np or 1, not args.no_progress, getattr(args, "members", None))
    if not args.scene:
        raise ValueError("give a scene file, or --resume DIR")
    if is_partscale_file(args.scene):          # scene.engine = "liggghts": the part-scale DEM workflow
        from . import partscale
        args.analyze, args.no_plots = None, False
        return partscale.main(args)
    scene = load_scene(args.scene)
    if scene.scene.kind == "sample_3d" and not scene.sample.isolated:
        spec = sample_impacts.overlapping_spec(scene, sample_impacts.load_sample(scene, Path(args.scene).parent))
        run_dir = new_scene_run_dir(args.out, args.scene, scene)
        size_um = " x ".join(f"{1e6 * c:.0f}" for c in spec.target_size())
        print(f"erosim run: {scene.scene.name} -> {run_dir}: {spec.n_particles} overlapping impacts in "
              f"{spec.n_groups} group(s) of {spec.group_size} on one {size_um} um target")
        with _failure_recorded(run_dir):
            overlapping.prepare(spec, run_dir)
            return _finish_overlapping(run_dir, args.np or scene.run.nprocs)
    members_text = getattr(args, "members", None)
    if members_text and scene.scene.kind != "sample_3d":
        raise ValueError(f"--members: only for sample scenes (kind sample_3d); {args.scene} is {scene.scene.kind}")
    if scene.scene.kind == "sample_3d":
        # checked before anything is created: the members are the sample's particles
        share = ensemble.parse_members(members_text, scene.sample.n_particles) if members_text else None
        run_dir = new_scene_run_dir(args.out, args.scene, scene)
        with _failure_recorded(run_dir):
            members = sample_impacts.create(run_dir, scene, Path(args.scene))
            if share is not None:      # a sample file may hold another number of particles
                share = ensemble.parse_members(members_text, len(members))
            workers = args.np or scene.sample.workers
            which = f"{len(share)} of {len(members)}" if share is not None else f"{len(members)}"
            print(f"erosim run: {scene.scene.name} -> {run_dir}: {which} isolated impacts on {workers} worker(s)")
            return _finish_sample(run_dir, workers, not args.no_progress, share)
    if scene.scene.kind == "sequence_2d":
        spec = scene.sequence_spec()
        run_dir = new_scene_run_dir(args.out, args.scene, scene)
        print(f"erosim run: {scene.scene.name} -> {run_dir}: {spec.n_erodents} erodents in {spec.n_groups} group(s)")
        with _failure_recorded(run_dir):
            sequence.prepare(spec, run_dir)
            return _finish_sequence(run_dir, args.np or scene.run.nprocs)
    nprocs = args.np or scene.run.nprocs
    if nprocs < 1:
        raise ValueError(f"--np {nprocs} must be >= 1")
    spec = scene.impact()
    run_dir = new_scene_run_dir(args.out, args.scene, scene)
    print(f"erosim run: {scene.scene.name} -> {run_dir} ({nprocs} rank(s))")
    with _failure_recorded(run_dir), _last_frame_hint(run_dir):
        single_impact.prepare(spec, run_dir, scene.run.checkpoint_steps)
        wall = single_impact.run(run_dir, nprocs=nprocs, progress=not args.no_progress, max_time_s=spec.expected_duration_s())
        summary = _analyze_single(run_dir, wall)
    print(f"crater depth {summary['depth_um']:.1f} um, lip {summary['lip_um']:.1f} um (rims: front "
          f"{summary['lip_front_um']:.1f}, rear {summary['lip_rear_um']:.1f} um), "
          f"rebound {summary['rebound_speed_mps']:.2f} m/s, {summary['tumbling']} tumbling ({wall:.0f} s)")
    return 0


@contextlib.contextmanager
def _failure_recorded(run_dir: Path):
    """Note a failed run in the output root's index (best effort: the disk may be full)."""
    try:
        yield
    except Exception as exc:
        with contextlib.suppress(Exception):
            record(run_dir.parent, run_dir, "failed", error=str(exc)[:500])
        raise


@contextlib.contextmanager
def _last_frame_hint(run_dir: Path):
    """A single impact that a guard or a fault stopped (an ERROR line, no final dump): the
    error says how to measure it as it stood."""
    try:
        yield
    except RuntimeError as exc:
        if "ERROR" not in str(exc) or (run_dir / "target_final.dump").is_file():
            raise
        raise RuntimeError(f"{exc}\n`erosim analyze {run_dir} --last-frame` measures the impact as it stood at "
                           "its last dump") from exc


def _analyze_single(run_dir: Path, wall: float) -> dict:
    summary = single_impact.analyze(run_dir)
    summary["wall_seconds"] = wall          # of the last launch; cpu_seconds covers every part
    summary["cpu_seconds"] = single_impact.cpu_seconds(run_dir)
    write_json_atomic(run_dir / "summary.json", summary)
    record(run_dir.parent, run_dir, "finished", depth_um=summary["depth_um"])
    return summary


def _held_back_warning(run_dir: Path, group_time_s: float, what: str, table: str) -> bool:
    """Say so on stderr where an after_previous sequence stopped because an erodent did not
    leave within the wait limit (its finished groups are kept); True if it did."""
    stop = sequence.held_back(run_dir)
    if stop is None:
        return False
    print(f"erosim run: the sequence stopped before launch group {stop.group} at {1e6 * stop.time_s:.4g} us: only "
          f"{stop.left} of the {stop.activated} {what} launched had left the target one group time "
          f"({1e6 * group_time_s:.4g} us) after the group before ended, so the later {what} were never launched; "
          f"the {stop.group - 1} finished group(s) are kept.  Give a longer {table}.group_time_us, or see "
          f"docs/scenes.md (launch groups)", file=sys.stderr)
    return True


def _finish_sequence(run_dir: Path, nprocs: int) -> int:
    sequence.run(run_dir, nprocs=nprocs)
    dose = sequence.dose_curve(run_dir)
    write_json_atomic(run_dir / "dose.json", dose)
    held = _held_back_warning(run_dir, sequence.load_spec(run_dir).group_time(), "erodents", "sequence")
    record(run_dir.parent, run_dir, "held_back" if held else "finished", groups=len(dose["groups"]))
    last = dose["groups"][-1]
    print(f"{last['group']} group(s) done: removed {last['removed_mass_kg']:.3g} kg after "
          f"{last['erodent_mass_kg']:.3g} kg of erodent; dose curve in {run_dir / 'dose.json'}")
    from ..workflow import sequence_analysis

    s = sequence_analysis.analyze(run_dir)["summary"]
    by = ", ".join(f"{m} {1e6 * v['mass_kg']:.3g} mg" for m, v in s["removal_by_mechanism"].items() if v["fragments"])
    print(f"{s['fragments']} fragment(s) ({by or 'none'}); analysis.json, results.h5, dose.png, profile.png, energy.png")
    return 0


def _finish_overlapping(run_dir: Path, nprocs: int) -> int:
    overlapping.run(run_dir, nprocs=nprocs)
    s = overlapping.analyze(run_dir)["summary"]
    held = _held_back_warning(run_dir, overlapping.load_spec(run_dir).group_time(), "particles", "sample")
    record(run_dir.parent, run_dir, "held_back" if held else "finished", groups=s["groups_completed"],
           removed_mass_kg=s["removed_mass_kg"])
    rate = s["erosion_rate_steady_state"]
    print(f"{s['groups_completed']} group(s) done: removed {1e6 * s['removed_mass_kg']:.3g} mg after "
          f"{1e6 * s['erodent_mass_kg']:.3g} mg of erodent (cumulative {s['erosion_rate_cumulative']:.3g} kg/kg, "
          f"steady state {'not reached' if rate is None else f'{rate:.3g} kg/kg'}); "
          f"dose.json, analysis.json, results.h5, dose.png")
    return 0


def _finish_sample(run_dir: Path, workers: int, progress: bool, share: set[int] | None = None) -> int:
    results = ensemble.run(run_dir, workers=workers, progress=progress, members=share)
    stats = sample_impacts.finish(run_dir, results)
    failed = stats["failed_members"]
    mean = stats.get("crater_volume_um3", {}).get("mean")
    record(run_dir.parent, run_dir, "finished" if not failed else "failed", members=stats["members"],
           failed_members=len(failed), mean_crater_volume_um3=mean)
    forward = stats.get("fraction_tumbling_forward")
    print(f"{stats['members']} of {stats['members_planned']} impact(s) done"
          + (f" (members {describe_numbers(stats['member_ids'])})" if stats["member_ids"] else "")
          + f", {len(failed)} failed; mean crater volume {'-' if mean is None else f'{mean:.1f}'} um^3, tumbling "
          f"forward {'-' if forward is None else f'{100 * forward:.0f} %'}; {run_dir / 'statistics.json'}")
    return 1 if failed else 0


def print_resume_script(run_dir: Path) -> int:
    """--resume DIR --script-only: the input that continues a single impact, on stdout (the
    sentence saying which on stderr), nothing run; "finished" where its LAMMPS run is complete."""
    import json

    scene = run_dir / "scene.json"
    kind = json.loads(scene.read_text()).get("kind") if scene.is_file() else None
    if kind != "rhomboid_2d":
        raise ValueError(f"--script-only: {run_dir} is {'no erosim run directory' if kind is None else f'a {kind} run'}; "
                         "only single impacts (rhomboid_2d) continue from checkpoints this way")
    if single_impact.lammps_finished(run_dir) is not None:
        print(f"erosim run --resume --script-only: {run_dir}: the LAMMPS run is complete", file=sys.stderr)
        print("finished")
        return 0
    script, how = single_impact.prepare_resume(run_dir)
    print(f"erosim run --resume --script-only: {run_dir}: {how}", file=sys.stderr)
    print(script)
    return 0


def resume(run_dir: Path, nprocs: int, progress: bool, members_text: str | None = None) -> int:
    """Continue an interrupted run: a sequence from its last complete group; a single impact
    whose LAMMPS run finished is only analysed again, one that did not continues from its newest
    complete checkpoint (or runs again from the start where it has none)."""
    import json

    plan = run_dir / "plan.json"
    if plan.is_file() and json.loads(plan.read_text()).get("kind") == "sample_3d":
        n = len(json.loads(plan.read_text())["members"])
        share = ensemble.parse_members(members_text, n) if members_text else None
        return _finish_sample(run_dir, nprocs, progress, share)
    if members_text:
        raise ValueError(f"--members: {run_dir} is not a sample ensemble (no sample_3d plan.json)")
    scene = run_dir / "scene.json"
    if not scene.is_file():
        raise FileNotFoundError(f"{run_dir}: not an erosim run directory (no scene.json)")
    for tmp in remove_stale_temporaries(run_dir):
        print(f"erosim run --resume: removed {tmp.name}, left by a killed writer")
    kind = json.loads(scene.read_text()).get("kind")
    if kind == overlapping.KIND:
        print(f"erosim run --resume: {run_dir}: {sequence.completed_groups(run_dir)} group(s) complete, continuing")
        with _failure_recorded(run_dir):
            return _finish_overlapping(run_dir, nprocs)
    if kind == "sequence_2d":
        done = sequence.completed_groups(run_dir)
        print(f"erosim run --resume: {run_dir}: {done} group(s) complete, continuing")
        with _failure_recorded(run_dir):
            return _finish_sequence(run_dir, nprocs)
    if (run_dir / "summary.json").is_file():
        print(f"erosim run --resume: {run_dir} is complete")
        return 0
    marker = single_impact.lammps_finished(run_dir)
    with _failure_recorded(run_dir):
        if marker is not None:
            print(f"erosim run --resume: {run_dir}: the LAMMPS run is complete, analysing it again")
            wall = json.loads(marker.read_text())["wall_seconds"]
        else:
            with _last_frame_hint(run_dir):
                wall, how = single_impact.resume(run_dir, nprocs=nprocs, progress=progress)
            print(f"erosim run --resume: {run_dir}: the LAMMPS run did not finish; {how}")
        _analyze_single(run_dir, wall)
    return 0
