"""Overlapping 3D impacts (spec.overlapping): prepare a run directory, run its launch groups with a
restart after each (resuming from the last complete one), and measure it: the dose curve
(removed mass after each group against the erodent mass launched) with its steady-state
erosion rate, each particle's rebound and tumbling, and the eroded surface after the last group.

The run directory holds scene.json, versions.json, erodents.in (every particle in fix erodent's
file format, with its activation time), in.lammps and, after the run, the group dumps and
restarts, groups_done.txt, the trajectories erodent.<k>.txt (k: the group a launch resumed
from), energy.<k>.txt, and from the analysis dose.json, analysis.json, results.h5, dose.png.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from ..analysis import plots
from ..analysis.dose import steady_state_rate
from ..analysis.dumps import read_frame
from ..analysis.energy import drift, energy_histories
from ..analysis.erodents import COL, read_trajectories, trajectory_files
from ..analysis.removal import detached, held_base_ids, initial_bonds
from ..analysis.store import write_results
from ..analysis.surface3d import analyze_frame
from ..analysis.tumbling import tumbling
from ..atomic import write_text_atomic
from ..inputs.render import render_to
from ..spec.materials import target_material
from ..spec.overlapping import OverlappingImpacts
from .rundir import versions, write_json_atomic
from .sequence import completed_groups, group_ends, held_back, run_groups, short_of_members

TEMPLATE = "sequence_3d.lmp.j2"
KIND = "overlapping_3d"
DUMP_COLUMNS = ["id", "x", "y", "z", "d_sph_D"]
INITIAL_COLUMNS = ["id", "x", "y", "z"]


def prepare(spec: OverlappingImpacts, run_dir: Path) -> Path:
    """Write scene.json, versions.json, erodents.in and the rendered in.lammps into run_dir."""
    run_dir = Path(run_dir)
    write_json_atomic(run_dir / "scene.json", {"kind": KIND, **spec.model_dump()})
    write_json_atomic(run_dir / "versions.json", versions())
    write_text_atomic(run_dir / "erodents.in", spec.erodent_file_text())
    return render_to(TEMPLATE, spec.template_values(0), run_dir / "in.lammps")


def load_spec(run_dir: Path) -> OverlappingImpacts:
    data = json.loads((Path(run_dir) / "scene.json").read_text())
    if data.pop("kind", None) != KIND:
        raise ValueError(f"{run_dir}: not an {KIND} run directory")
    return OverlappingImpacts(**data)


def run(run_dir: Path, nprocs: int = 1, progress: bool = False) -> float:
    """Run the groups not yet complete: from scratch, or from the last complete group's restart."""
    return run_groups(run_dir, load_spec(run_dir), TEMPLATE, nprocs, progress)


def dose_curve(run_dir: Path, spec: OverlappingImpacts | None = None, initial=None, bonds=None) -> dict:
    """Removed (detached) target mass after each complete group against the erodent mass launched
    (``initial``: the frame of target_initial.dump, and ``bonds`` its initial_bonds, found here
    when not given)."""
    run_dir = Path(run_dir)
    spec = spec or load_spec(run_dir)
    dx = spec.spacing_m
    initial = initial if initial is not None else read_frame(run_dir / "target_initial.dump", INITIAL_COLUMNS)
    base_ids = held_base_ids(initial["id"], initial["z"], dx)
    if bonds is None:
        bonds = initial_bonds(initial["id"], initial.stack("x", "y", "z"), dx)
    particle_mass = target_material(spec.target_material).density * dx ** 3
    records = group_ends(run_dir)
    ends = {g: r.time_s for g, r in records.items()}
    rows = []
    for g in range(1, completed_groups(run_dir) + 1):
        f = read_frame(run_dir / f"target_group_{g}.dump", DUMP_COLUMNS)
        removed, labels = detached(f.stack("x", "y", "z"), f["d_sph_D"], np.isin(f["id"], base_ids), dx,
                                   ids=f["id"], bonds=bonds)
        rows.append({"group": g, "erodents": min(g * spec.group_size, spec.n_particles),
                     "erodent_mass_kg": spec.launched_mass_kg(g), "removed_particles": int(removed.sum()),
                     "removed_mass_kg": float(removed.sum()) * particle_mass,
                     "fragments": int(len(set(labels[removed].tolist()))),
                     "end_time_s": ends.get(g),
                     # cut off by the time limit with a particle of the group not yet clear of the target
                     "ended_at_time_limit": g in records and short_of_members(
                         records[g], min(g * spec.group_size, spec.n_particles))})
    return {"groups": rows}


def impacts(trajectories: dict, spec: OverlappingImpacts, groups: int) -> list[dict]:
    """Per particle of the complete groups: impact and rebound speed and angle, tumbling sense
    (erosim.analysis.tumbling, spin about y with forward negative as in 2D), first and last
    contact; ``trajectories`` as erosim.analysis.erodents.read_trajectories gives them."""
    moving = {pid: rows[rows[:, COL["active"]] > 0.5] for pid, rows in trajectories.items()}
    activated = {pid: float(rows[0, COL["time"]]) for pid, rows in moving.items() if len(rows)}
    ids = [p.particle_id for p in spec.particles]
    out = []
    for k, particle in enumerate(spec.particles[: min(groups * spec.group_size, spec.n_particles)]):
        active = moving.get(particle.particle_id)
        if active is None or not len(active):
            continue
        v_in, v_out = active[0, [COL["vx"], COL["vy"], COL["vz"]]], active[-1, [COL["vx"], COL["vy"], COL["vz"]]]
        force = np.linalg.norm(active[:, [COL["fx"], COL["fy"], COL["fz"]]], axis=1)
        turn = tumbling(active[:, COL["time"]], -active[:, COL["wy"]], force, v_in[0], particle.speed_mps,
                        0.5 * spec.single(k).size_m())
        rebound = float(np.linalg.norm(v_out))
        touched = active[active[:, COL["contacts"]] > 0]
        # the particle launched next: the next one, or together the first of the next group
        following = k + 1 if spec.launch == "one_by_one" else (k // spec.group_size + 1) * spec.group_size
        # struck in flight (by another erodent of its group): its velocity changed by more than
        # 1 % of its speed before its first contact with the target (or it never touched it)
        flown = active[active[:, COL["time"]] < touched[0, COL["time"]]] if len(touched) else active
        v_flown = flown[-1, [COL["vx"], COL["vy"], COL["vz"]]] if len(flown) else v_in
        out.append({"particle_id": particle.particle_id, "group": k // spec.group_size + 1,
                    "impact_speed_mps": float(np.linalg.norm(v_in)),
                    "rebound_speed_mps": rebound,
                    "rebound_angle_deg": float(math.degrees(math.atan2(v_out[2], math.hypot(v_out[0], v_out[1]))))
                    if rebound > 0 else None,
                    "tumbling": turn["tumbling"],
                    "primary_spin_change_rad_per_s": turn["primary_spin_change_rad_per_s"],
                    "first_contact_time_s": float(touched[0, COL["time"]]) if len(touched) else None,
                    "last_contact_time_s": float(touched[-1, COL["time"]]) if len(touched) else None,
                    "struck_in_flight": bool(np.linalg.norm(v_flown - v_in) > 0.01 * np.linalg.norm(v_in)),
                    # struck again after the next launch was activated (a tumbling second strike)
                    "in_contact_when_next_activated": bool(len(touched) and following < len(ids)
                                                           and ids[following] in activated
                                                           and touched[-1, COL["time"]] > activated[ids[following]])})
    return out


def analyze(run_dir: Path, make_plots: bool = True) -> dict:
    """dose.json, analysis.json (summary, impacts, dose with its steady state), results.h5, dose.png."""
    run_dir = Path(run_dir)
    spec = load_spec(run_dir)
    initial = read_frame(run_dir / "target_initial.dump", INITIAL_COLUMNS)
    # the material's bonds, found once for the dose curve and the final surface
    bonds = initial_bonds(initial["id"], initial.stack("x", "y", "z"), spec.spacing_m)
    dose = dose_curve(run_dir, spec, initial, bonds)
    write_json_atomic(run_dir / "dose.json", dose)
    groups = dose["groups"]
    if not groups:
        raise RuntimeError(f"{run_dir}: no launch group is complete yet (see lammps.out)")
    launched = np.array([0.0] + [g["erodent_mass_kg"] for g in groups])
    removed = np.array([0.0] + [g["removed_mass_kg"] for g in groups])
    try:
        fit = steady_state_rate(launched, removed, r2_min=0.995) if len(launched) >= 5 else None
    except ValueError:
        fit = None
    last = read_frame(run_dir / f"target_group_{groups[-1]['group']}.dump", DUMP_COLUMNS)
    surface = analyze_frame(last, spec.spacing_m, initial, bonds=bonds)
    xc, yc, zmap = surface.pop("map")
    traj = read_trajectories(trajectory_files(run_dir))
    hits = impacts(traj, spec, len(groups))
    senses = [h["tumbling"] for h in hits]
    density = target_material(spec.target_material).density
    summary = {
        "groups_completed": len(groups), "particles_launched": groups[-1]["erodents"],
        "erodent_mass_kg": float(launched[-1]), "removed_mass_kg": float(removed[-1]),
        "removed_volume_mm3": 1e9 * float(removed[-1]) / density,
        "erosion_rate_cumulative": float(removed[-1] / launched[-1]),
        "erosion_rate_steady_state": None if fit is None else fit["rate"],
        # the reference study's unit: volume removed per erodent mass
        "erosion_rate_mm3_per_g": 1e6 * float(removed[-1]) / density / float(launched[-1]),
        "fraction_tumbling_forward": senses.count("forward") / len(senses) if senses else None,
        "impacts_in_contact_when_next_activated": sum(h["in_contact_when_next_activated"] for h in hits),
        "impacts_struck_in_flight": sum(h["struck_in_flight"] for h in hits),
        "launch": spec.launch,
        "groups_ended_at_time_limit": sum(bool(g["ended_at_time_limit"]) for g in groups),
        # the sequence stopped before this group: a particle before it did not leave in time
        "held_back_group": None if (hb := held_back(run_dir)) is None else hb.group,
        "simulated_time_s": groups[-1]["end_time_s"],
        **surface, "seed": spec.seed, "particles": int(last.natoms),
    }
    energy = energy_histories(run_dir)
    if energy:
        summary.update({f"energy_{k}": v for k, v in drift(energy).items()})
    result = {"summary": summary, "impacts": hits,
              "dose": {"erodent_mass_kg": launched.tolist(), "removed_mass_kg": removed.tolist(), "steady_state": fit}}
    write_json_atomic(run_dir / "analysis.json", result)
    flat = {k: v for k, v in summary.items() if isinstance(v, (int, float, str)) and not isinstance(v, bool)}
    write_results(run_dir / "results.h5", KIND, flat, None, summary["original_surface_m"],
                  np.vstack(list(traj.values())) if traj else None, energy, (xc, yc, zmap), dose=result["dose"])
    if make_plots:
        plots.dose_curve(launched, removed, run_dir / "dose.png", fit)
    return result
