"""Ensembles of independent runs (parameter sweeps, isolated impacts): plan, run over a local
process pool or over MPI ranks (mpi4py), resume.  Each member is an ordinary run directory member-NNNN inside the ensemble
directory; plan.json says what every member varies, results.json collects the summaries as
they finish (written atomically after each), so an interrupted ensemble loses nothing finished
and `resume` runs only what is missing; `reanalyze` runs nothing and analyses the finished
members again (after a change to the analysis)."""

from __future__ import annotations

import copy
import itertools
import json
import tomllib
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path

from ..atomic import remove_stale_temporaries
from ..number_lists import parse_number_list
from ..spec.scene import Scene, SceneError
from . import isolated, single_impact
from .rundir import new_run_dir, versions, write_json_atomic


def parse_vary(items: list[str]) -> list[tuple[str, list]]:
    """'table.key=v1,v2' -> (path, [values]); values are TOML literals (numbers, true/false, "text")."""
    out = []
    for item in items:
        if "=" not in item:
            raise ValueError(f"--vary {item!r}: expected table.key=value1,value2")
        path, values = item.split("=", 1)
        parsed = []
        for v in (w.strip() for w in values.split(",")):
            try:
                parsed.append(tomllib.loads(f"x = {v}")["x"])
            except tomllib.TOMLDecodeError:
                if not v.isidentifier():
                    raise ValueError(f"--vary {item!r}: {v!r} is not a number, true/false or a plain word") from None
                parsed.append(v)
        if path.count(".") != 1:
            raise ValueError(f"--vary {item!r}: the key must be table.key, e.g. erodent.speed_mps")
        out.append((path, parsed))
    return out


def plan(base: dict, vary: list[tuple[str, list]]) -> list[dict]:
    """Every combination of the variations, validated; raises naming the member that fails."""
    names = [p for p, _ in vary]
    combos = itertools.product(*[v for _, v in vary]) if vary else [()]
    return plan_variants(base, [dict(zip(names, combo)) for combo in combos])


def plan_variants(base: dict, variants: list[dict]) -> list[dict]:
    """Members from explicit variations, one dict {table.key: value} each (one-at-a-time
    studies such as the physics switches, where a full product would be wasted)."""
    members = []
    for k, changes in enumerate(variants):
        d = copy.deepcopy(base)
        for path, value in changes.items():
            table, key = path.split(".")
            d.setdefault(table, {})[key] = value
        try:
            scene = Scene(**d)
            scene.impact().template_values()
        except (ValueError, SceneError) as exc:
            raise ValueError(f"ensemble member {k} ({changes}): {exc}") from None
        members.append({"member": k, "variations": dict(changes), "scene": scene.model_dump()})
    return members


def _run_member(ensemble_dir: str, entry: dict) -> dict:
    run_dir = Path(ensemble_dir) / f"member-{entry['member']:04d}"
    if entry.get("kind") == isolated.KIND:      # prepared when the ensemble was created
        wall = isolated.run(run_dir, nprocs=1, progress=False)
        summary = isolated.analyze(run_dir)
        summary["wall_seconds"] = wall
        write_json_atomic(run_dir / "summary.json", summary)
        return summary
    run_dir.mkdir(exist_ok=True)
    remove_stale_temporaries(run_dir)
    marker = single_impact.finished_marker(run_dir)
    if marker.is_file():            # LAMMPS finished in an interrupted session: analyse only
        wall = json.loads(marker.read_text())["wall_seconds"]
    else:
        scene = Scene(**entry["scene"])
        write_json_atomic(run_dir / "scene.resolved.json", entry["scene"])
        single_impact.prepare(scene.impact(), run_dir, scene.run.checkpoint_steps)
        wall = single_impact.run(run_dir, nprocs=1, progress=False)
    summary = single_impact.analyze(run_dir)
    summary["wall_seconds"] = wall
    summary["cpu_seconds"] = single_impact.cpu_seconds(run_dir)
    write_json_atomic(run_dir / "summary.json", summary)
    return summary


def _analyze_member(run_dir: Path, kind: str | None) -> dict:
    return isolated.analyze(run_dir) if kind == isolated.KIND else single_impact.analyze(run_dir)


def reanalyze(ensemble_dir: str | Path, progress: bool = True) -> dict:
    """Every member whose LAMMPS run finished, analysed again with this version; nothing is run.
    A member keeps the wall and CPU seconds of its launch and is marked ``reanalysed_with`` this
    version.  Members that have not finished keep what results.json held for them (an error, or
    nothing).  Writes and returns results.json's content."""
    ensemble_dir = Path(ensemble_dir)
    members = json.loads((ensemble_dir / "plan.json").read_text())["members"]
    results_path = ensemble_dir / "results.json"
    results = json.loads(results_path.read_text()) if results_path.exists() else {}
    finished = [m for m in members
                if single_impact.finished_marker(ensemble_dir / f"member-{m['member']:04d}").is_file()]
    bar = None
    if progress:
        from tqdm import tqdm
        bar = tqdm(total=len(finished), desc="reanalyse", unit="member")
    now = versions()
    for m in finished:
        run_dir = ensemble_dir / f"member-{m['member']:04d}"
        marker = json.loads(single_impact.finished_marker(run_dir).read_text())
        old_path = run_dir / "summary.json"
        old = json.loads(old_path.read_text()) if old_path.is_file() else {}
        try:
            summary = _analyze_member(run_dir, m.get("kind"))
        except Exception as exc:     # one member's torn dump does not stop the others
            results[str(m["member"])] = {"variations": m["variations"], "error": f"reanalysis: {exc}"}
        else:
            summary["wall_seconds"] = old.get("wall_seconds", marker.get("wall_seconds"))
            if "cpu_seconds" in old:
                summary["cpu_seconds"] = old["cpu_seconds"]
            summary["reanalysed_with"] = now
            write_json_atomic(old_path, summary)
            results[str(m["member"])] = {"variations": m["variations"], "summary": summary}
        if bar:
            bar.update(1)
    if bar:
        bar.close()
    write_json_atomic(results_path, results)
    return results


def create(out: str | Path, base: dict, vary: list[tuple[str, list]], members: list[dict] | None = None,
           extra: dict | None = None) -> Path:
    """A new ensemble directory with every member prepared; members (from plan_variants) replace
    the product of vary when given; extra entries (what a caller needs to resume it) go into
    plan.json beside the plan."""
    members = plan(base, vary) if members is None else members
    name = Scene(**base).scene.name
    ensemble_dir = new_run_dir(out, f"{name}-ensemble")
    write_json_atomic(ensemble_dir / "plan.json", {**(extra or {}), "base": base, "vary": vary, "members": members})
    for m in members:
        d = ensemble_dir / f"member-{m['member']:04d}"
        d.mkdir()
        write_json_atomic(d / "scene.resolved.json", m["scene"])
        member = Scene(**m["scene"])
        single_impact.prepare(member.impact(), d, member.run.checkpoint_steps)
    return ensemble_dir


def parse_members(text: str, n: int) -> set[int]:
    """Members "0-59,70,80-89" of an ensemble of n (0-based, ranges inclusive); a clear error
    names the part out of 0..n-1 or not a number."""
    return set(parse_number_list(text, "--members", range(n), "members"))


def run(ensemble_dir: str | Path, workers: int = 1, progress: bool = True, executor: str = "process",
        members: set[int] | None = None) -> dict:
    """Run every member without a summary.json (only those of ``members`` if given: a share of
    the ensemble, for one of several jobs or sessions); returns {member: summary or error}.

    executor "process": a local pool of ``workers`` processes.  "mpi": the ranks of
    MPI.COMM_WORLD (start as ``mpiexec -n N erosim ensemble ... --mpi``): rank 0 keeps the books
    and hands members to the N - 1 others (to itself when N = 1); every other rank returns {}."""
    if executor == "mpi":
        from mpi4py import MPI
        from mpi4py.futures import MPICommExecutor

        with MPICommExecutor(MPI.COMM_WORLD, root=0) as pool:
            if pool is None:
                return {}
            return _run_with(pool, Path(ensemble_dir), progress, members)
    if executor != "process":
        raise ValueError(f"executor {executor!r}: allowed are process, mpi")
    with ProcessPoolExecutor(max_workers=max(1, workers)) as pool:
        return _run_with(pool, Path(ensemble_dir), progress, members)


def _run_with(pool, ensemble_dir: Path, progress: bool, share: set[int] | None = None) -> dict:
    members = json.loads((ensemble_dir / "plan.json").read_text())["members"]
    if share is not None:
        members = [m for m in members if int(m["member"]) in share]
    results_path = ensemble_dir / "results.json"
    results = json.loads(results_path.read_text()) if results_path.exists() else {}
    todo = [m for m in members
            if not (ensemble_dir / f"member-{m['member']:04d}" / "summary.json").is_file()]
    bar = None
    if progress:
        from tqdm import tqdm
        bar = tqdm(total=len(members), initial=len(members) - len(todo), desc="ensemble", unit="run")
    futures = {pool.submit(_run_member, str(ensemble_dir), m): m for m in todo}
    for fut in as_completed(futures):
        m = futures[fut]
        try:
            results[str(m["member"])] = {"variations": m["variations"], "summary": fut.result()}
        except Exception as exc:     # a failed member is recorded, the others go on
            results[str(m["member"])] = {"variations": m["variations"], "error": str(exc)}
        write_json_atomic(results_path, results)
        if bar:
            bar.update(1)
    if bar:
        bar.close()
    for m in members:    # members finished in an earlier, interrupted session
        key = str(m["member"])
        summary = ensemble_dir / f"member-{m['member']:04d}" / "summary.json"
        if key not in results and summary.is_file():
            results[key] = {"variations": m["variations"], "summary": json.loads(summary.read_text())}
    write_json_atomic(results_path, results)
    return results
