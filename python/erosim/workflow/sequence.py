"""Launch groups of a sequence scene, with a restart after each and resume from the last one."""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..analysis.dumps import dump_is_complete, read_dump
from ..analysis.removal import detached, held_base_ids, initial_bonds
from ..atomic import write_text_atomic
from ..inputs.render import render_to
from ..spec.sequence import SequenceImpacts
from . import single_impact
from .rundir import versions, write_json_atomic

TEMPLATE = "sequence_2d.lmp.j2"


def prepare(spec: SequenceImpacts, run_dir: Path) -> Path:
    write_json_atomic(run_dir / "scene.json", {"kind": "sequence_2d", **spec.model_dump()})
    write_json_atomic(run_dir / "versions.json", versions())
    write_text_atomic(run_dir / "erodents.txt", spec.erodent_file())
    return render_to(TEMPLATE, spec.template_values(0), run_dir / "in.lammps")


def load_spec(run_dir: Path) -> SequenceImpacts:
    """The specification prepare() wrote to scene.json; one written before the activation
    setting existed ran on the clock."""
    data = json.loads((Path(run_dir) / "scene.json").read_text())
    data.setdefault("activation", "clock")
    return SequenceImpacts(**{k: v for k, v in data.items() if k != "kind"})


def completed_groups(run_dir: Path) -> int:
    """The last group listed in groups_done.txt whose restart exists and whose dump is complete
    (0: none); a torn dump of the last group falls back to the one before."""
    done = run_dir / "groups_done.txt"
    if not done.is_file():
        return 0
    listed = sorted({int(w) for w in done.read_text().split() if w.isdigit()}, reverse=True)
    for g in listed:
        if (run_dir / f"group_{g}.restart").is_file() and dump_is_complete(run_dir / f"target_group_{g}.dump"):
            return g
    return 0


@dataclass(frozen=True)
class GroupEnd:
    """How a complete launch group ended: the simulated time, and (runs written since the
    counts were recorded) how many erodents had been activated and had left by then."""

    time_s: float
    activated: int | None = None
    left: int | None = None


def _group_lines(path: Path) -> dict[int, GroupEnd]:
    """Lines "<g> <time> [<activated> <left>]" of group_times.txt or held_back.txt, by group."""
    out = {}
    if path.is_file():
        for line in path.read_text().splitlines():
            words = line.split()
            if len(words) in (2, 4) and words[0].isdigit():
                counts = [int(float(w)) for w in words[2:]] or [None, None]
                out[int(words[0])] = GroupEnd(float(words[1]), *counts)
    return out


def group_ends(run_dir: Path) -> dict[int, GroupEnd]:
    """group_times.txt: one line per complete group (older 3D runs wrote only "<g> <time>");
    empty where the file is missing (older 2D runs)."""
    return _group_lines(Path(run_dir) / "group_times.txt")


def short_of_members(end: GroupEnd, members: int) -> bool:
    """A group ended at its time limit: fewer of the erodents launched by then had left than
    its `members` (erodents up to the end of the group); unknown (no counts) is not short."""
    return end.left is not None and end.left < members


def group_windows(run_dir: Path, spec: SequenceImpacts, groups: int) -> list[tuple[float, float]]:
    """The time window of each of the first `groups` groups: from the end of the one before to
    its own end (group_times.txt), or the clock's (g - 1, g) * group_time where not recorded."""
    ends = group_ends(run_dir)
    windows, start = [], 0.0
    for g in range(1, groups + 1):
        end = ends[g].time_s if g in ends else g * spec.group_time()
        windows.append((start, end))
        start = end
    return windows


def planned_erodents(spec: SequenceImpacts, groups: int) -> int:
    """Erodents launched by the end of the first `groups` complete groups: every member of each
    (a group runs only once its first erodent is activated, and its others go with it)."""
    return min(groups * spec.group_size, spec.n_erodents)


def cut_at_time_limit(run_dir: Path, spec: SequenceImpacts, ends: dict[int, GroupEnd] | None = None) -> list[int]:
    """The complete groups that ended at their time limit rather than when every erodent
    launched by then had left (under activation after_previous, the one still there then holds
    back the next group); ends: group_ends(run_dir) where the caller has read it already."""
    # a group's line is written after its dump and restart
    if spec.activation != "after_previous":
        return []
    ends = group_ends(run_dir) if ends is None else ends
    return [g for g, end in sorted(ends.items()) if short_of_members(end, planned_erodents(spec, g))]


@dataclass(frozen=True)
class HeldBack:
    """The group that could not start, the time, and the erodents activated and left by then."""

    group: int
    time_s: float
    activated: int
    left: int


def held_back(run_dir: Path) -> HeldBack | None:
    """Where an after_previous sequence stopped because a group's first erodent could not be
    activated within the wait limit (held_back.txt: "<g> <time> <activated> <left>"), with the
    group number as `group`; None if it did not."""
    for g, end in _group_lines(Path(run_dir) / "held_back.txt").items():
        if end.left is not None:
            return HeldBack(g, end.time_s, end.activated, end.left)
    return None


def run(run_dir: Path, nprocs: int = 1, progress: bool = False) -> float:
    """Run the groups not yet complete: from scratch, or from the last group's restart."""
    return run_groups(run_dir, load_spec(run_dir), TEMPLATE, nprocs, progress)


def initial_total_energy(run_dir: Path) -> float:
    """The total energy at the start of the whole run, which the energy guard of a resumed part
    compares with: energy_reference.txt (the guard's own, in full precision), else for runs
    written before it the first v_etot of energy.0.txt (six digits)."""
    from ..analysis.lammps_output import read_ave_time

    run_dir = Path(run_dir)
    ref = run_dir / "energy_reference.txt"
    words = ref.read_text().split() if ref.is_file() else []
    if words:
        value = float(words[0])
    else:
        path = run_dir / "energy.0.txt"
        total = read_ave_time(path).get("v_etot") if path.is_file() else None
        value = float(total[0]) if total is not None and len(total) else math.nan
    if not math.isfinite(value) or value == 0.0:
        raise RuntimeError(f"{run_dir}: cannot resume: neither energy_reference.txt nor energy.0.txt holds the initial "
                           f"total energy, which the energy guard of the resumed part needs; run it again from the start")
    return value


def run_groups(run_dir: Path, spec, template: str, nprocs: int = 1, progress: bool = False) -> float:
    """Run the launch groups of any group template not yet complete: in.lammps from scratch, or
    in.resume_<k>.lammps (rendered with spec.template_values(k)) from group k's restart."""
    run_dir = Path(run_dir)
    k = completed_groups(run_dir)
    if k >= spec.n_groups:
        return 0.0
    script = "in.lammps" if k == 0 else f"in.resume_{k}.lammps"
    if k > 0:
        render_to(template, {**spec.template_values(k), "E0REF": initial_total_energy(run_dir)}, run_dir / script)
    return single_impact.run(run_dir, nprocs=nprocs, progress=progress, script=script)


def dose_curve(run_dir: Path) -> dict:
    """Removed (detached) target mass after each group against the erodent mass launched."""
    spec = load_spec(run_dir)
    s = spec.single
    dx = s.spacing_m
    initial = read_dump(run_dir / "target_initial.dump")
    base_ids = held_base_ids(initial[:, 0].astype(int), initial[:, 3], dx)
    bonds = initial_bonds(initial[:, 0], initial[:, 2:4], dx)
    short = s.long_diagonal_m * np.tan(np.radians(90.0 - s.angularity_deg))
    erodent_mass = s.erodent_density * 0.5 * s.long_diagonal_m * short * s.thickness_m
    particle_mass = s.material().density * dx * dx * s.thickness_m
    ends = group_ends(run_dir)
    cut = cut_at_time_limit(run_dir, spec, ends)
    rows = []
    for g in range(1, completed_groups(run_dir) + 1):
        d = read_dump(run_dir / f"target_group_{g}.dump")
        anchors = np.isin(d[:, 0].astype(int), base_ids)
        removed, labels = detached(d[:, 2:4], d[:, 8], anchors, dx, ids=d[:, 0], bonds=bonds)
        count = planned_erodents(spec, g)
        end = ends.get(g)
        rows.append({"group": g, "erodents": count, "erodent_mass_kg": erodent_mass * count,
                     "removed_particles": int(removed.sum()),
                     "removed_mass_kg": float(removed.sum()) * particle_mass,
                     "fragments": int(len(set(labels[removed]))),
                     "end_time_s": None if end is None else end.time_s,
                     # cut off by its time limit with an erodent of the group not yet clear of the target
                     "ended_at_time_limit": g in cut})
    return {"groups": rows}
