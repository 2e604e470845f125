"""Analysis of a finished (or partly finished) sequence_2d run directory: per-impact rebound,
fragments attributed to the impact that removed them, dose curve with its steady state,
surface profile and roughness after the last group, energy balance; summary JSON, results.h5
and plots."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..analysis import plots
from ..analysis.attribution import Stage, attribute, totals
from ..analysis.dose import steady_state_rate
from ..analysis.dumps import read_frame
from ..analysis.energy import drift, energy_histories
from ..analysis.impact_craters import impact_crater
from ..analysis.erodents import COL, impact_states, read_trajectories, run_erodent_shapes, trajectory_files
from ..analysis.removal import detached, held_base_ids, initial_bonds
from ..analysis.roughness import profile_roughness
from ..analysis.store import write_results
from ..analysis.surface import (bridge_slits, crater_metrics_2d, far_field_level, scan_limits, top_face_edges,
                                top_face_profile)
from ..spec.materials import target_material
from . import sequence
from .rundir import write_json_atomic

COLUMNS = ("id", "x", "y", "d_sph_D")
COL_TIME, COL_CONTACTS = COL["time"], COL["contacts"]


def stages(run_dir: Path, spec, trajectories: dict | None = None) -> list[Stage]:
    """One Stage per completed launch group, from the group dumps, over the group's time window.
    Its erodents: the group's members, and any other that touched the target within the window
    (from ``trajectories``, where given): under after_previous a member held back by an erodent
    that had not left strikes in a later group's window."""
    first = read_frame(run_dir / "target_initial.dump", ["id", "x", "y"])
    previous = first.stack("x", "y")
    ids = first["id"].astype(int)
    out = []
    groups = sequence.completed_groups(run_dir)
    windows = sequence.group_windows(run_dir, spec, groups)
    for g in range(1, groups + 1):
        f = read_frame(run_dir / f"target_group_{g}.dump", list(COLUMNS))
        if not np.array_equal(f["id"].astype(int), ids):
            raise ValueError(f"{run_dir}: target_group_{g}.dump holds other particle ids than target_initial.dump "
                             f"({f.natoms} against {len(ids)} particles): atoms were lost")
        members = set(range((g - 1) * spec.group_size + 1, min(g * spec.group_size, spec.n_erodents) + 1))
        members |= _touching(trajectories or {}, *windows[g - 1])
        members = tuple(sorted(members))
        after = f.stack("x", "y")
        out.append(Stage(g, ids, previous, after, f["d_sph_D"], members, *windows[g - 1]))
        previous = after
    return out


def _touching(trajectories: dict, t_start: float, t_end: float) -> set[int]:
    """Erodents in contact with the target at some trajectory row within [t_start, t_end]."""
    out = set()
    for eid, rows in trajectories.items():
        t = rows[:, COL_TIME]
        if np.any((t >= t_start) & (t <= t_end) & (rows[:, COL_CONTACTS] > 0)):
            out.add(int(eid))
    return out


MECHANISM_NAMES = {"chip": "chip separation", "pry-out": "tunnelling pry-out", "lip": "lip knock-off",
                   "other": "other removal"}


def dominant_mechanism(fragments: list[dict]) -> str:
    """'pile-up' when an impact removed nothing, else the mechanism that removed the most mass."""
    if not fragments:
        return "pile-up"
    mass: dict[str, float] = {}
    for f in fragments:
        mass[f["mechanism"]] = mass.get(f["mechanism"], 0.0) + f["mass_kg"]
    return MECHANISM_NAMES[max(mass, key=mass.get)]


def group_craters(st: list[Stage], anchor_ids, top_edges, dx: float, half_width: float, thickness: float,
                  bonds: np.ndarray | None = None) -> list[dict]:
    """Per launch group: the crater it added to the surface (erosim.analysis.impact_craters),
    both profiles without detached material, on the cells of the top face that both frames
    cover (``top_edges`` from :func:`erosim.analysis.surface.top_face_edges`)."""
    out = []
    attached_before = np.ones(len(st[0].ids), bool)
    for stage in st:
        anchors = np.isin(stage.ids, anchor_ids)
        gone, _ = detached(stage.after, stage.damage_after, anchors, dx, ids=stage.ids, bonds=bonds)
        [(lo_b, hi_b)] = scan_limits(top_edges, stage.ids[attached_before], stage.before[attached_before], dx,
                                     [(-half_width, half_width)])
        [(lo_a, hi_a)] = scan_limits(top_edges, stage.ids[~gone], stage.after[~gone], dx,
                                     [(-half_width, half_width)])
        m = impact_crater(stage.before[attached_before], stage.after[~gone], dx, max(lo_b, lo_a), min(hi_b, hi_a))
        out.append({"group_crater_depth_um": 1e6 * m["depth"], "group_lip_um": 1e6 * m["lip_height"],
                    "group_crater_volume_mm3": 1e9 * m["crater_area"] * thickness,
                    "group_pileup_volume_mm3": 1e9 * m["pileup_area"] * thickness,
                    "group_crater_x_mm": 1e3 * m["x_deepest"]})
        attached_before = ~gone
    return out


def analyze(run_dir: Path, make_plots: bool = True) -> dict:
    run_dir = Path(run_dir)
    spec = sequence.load_spec(run_dir)
    s = spec.single
    dx = s.spacing_m
    material = target_material(s.target_material)
    particle_mass = material.density * dx * dx * s.thickness_m
    initial = read_frame(run_dir / "target_initial.dump", ["id", "x", "y"])
    y_init = initial["y"]
    original = float(y_init.max() + 0.5 * dx)
    anchor_ids = held_base_ids(initial["id"], y_init, dx).astype(int)
    top_edges = top_face_edges(initial["id"].astype(int), initial.stack("x", "y"), dx)
    trajectories = read_trajectories(trajectory_files(run_dir))
    shapes = run_erodent_shapes(run_dir)
    st = stages(run_dir, spec, trajectories)
    if not st:
        raise RuntimeError(f"{run_dir}: no launch group is complete yet (see lammps.out)")
    # 2D trajectories are per unit thickness; fragments per unit thickness too, then x thickness
    bonds = initial_bonds(initial["id"], initial.stack("x", "y"), dx)
    fragments = attribute(st, trajectories, shapes, anchor_ids, dx, original, particle_mass, bonds=bonds)
    craters = group_craters(st, anchor_ids, top_edges, dx, 0.5 * spec.target_size()[0], s.thickness_m, bonds)
    impacts = []
    not_launched = []
    stopped = sequence.held_back(run_dir)
    for eid, rows in trajectories.items():
        state = impact_states(rows)
        group = (eid - 1) // spec.group_size + 1
        if not state["active"] and (group <= len(st) or stopped is not None):
            # held back: an erodent before it had not left when the run ended
            not_launched.append(eid)
        if group > len(st) or not state["active"]:
            continue
        mine = [f for f in fragments if f["erodent"] == eid]
        impacts.append({"erodent": eid, "group": group, **state,
                        "fragments": len(mine), "removed_mass_kg": float(sum(f["mass_kg"] for f in mine)),
                        "mechanisms": sorted({f["mechanism"] for f in mine}),
                        "mechanism": dominant_mechanism(mine),
                        # the crater its group added (all erodents of the group together)
                        **craters[group - 1]})
    # dose curve from the attributed fragments (each particle counted once)
    short = s.long_diagonal_m * math.tan(math.radians(90.0 - s.angularity_deg))
    erodent_mass = s.erodent_density * 0.5 * s.long_diagonal_m * short * s.thickness_m
    counts = [sequence.planned_erodents(spec, g.group) for g in st]
    dose = np.array([0.0] + [erodent_mass * n for n in counts])
    per_group = totals(fragments)["removed_mass_by_group_kg"]
    removed = np.cumsum([0.0] + [per_group.get(str(g.group), 0.0) for g in st])
    try:
        fit = steady_state_rate(dose, removed, r2_min=0.995) if len(dose) >= 5 else None
    except ValueError:
        fit = None
    # surface after the last group, without detached material
    last = read_frame(run_dir / f"target_group_{st[-1].group}.dump", list(COLUMNS))
    gone, _ = detached(last.stack("x", "y"), last["d_sph_D"], np.isin(last["id"].astype(int), anchor_ids), dx,
                       ids=last["id"], bonds=bonds)
    half = 0.5 * spec.target_size()[0]
    centres, profile = top_face_profile(top_edges, last["id"][~gone].astype(int), last.stack("x", "y")[~gone], dx,
                                        -half, half)
    profile, slits = bridge_slits(profile, dx)
    level = far_field_level(centres, profile)
    metrics = crater_metrics_2d(centres, profile, level, tolerance=0.02 * dx)
    # roughness over the impact width (where the erodents were aimed), length stated
    inside = np.abs(centres) <= 0.5 * spec.impact_width_m
    rough = profile_roughness(centres[inside], profile[inside]) if inside.sum() >= 10 else None
    summary = {
        "groups_completed": len(st), "erodents_launched": int(counts[-1]),
        "erodents_not_launched": sorted(not_launched),
        "groups_ended_at_time_limit": sequence.cut_at_time_limit(run_dir, spec),
        # the sequence stopped before this group: an erodent before it did not leave in time
        "held_back_group": None if stopped is None else stopped.group,
        "activation": spec.activation,
        "erodent_mass_kg": float(dose[-1]), "removed_mass_kg": float(removed[-1]),
        "removed_volume_mm3": 1e9 * float(removed[-1]) / material.density,
        "erosion_rate_cumulative": float(removed[-1] / dose[-1]),
        "erosion_rate_steady_state": None if fit is None else fit["rate"],
        "fragments": len(fragments), "removal_by_mechanism": totals(fragments)["by_mechanism"],
        "depth_um": 1e6 * metrics["depth"], "lip_um": 1e6 * metrics["lip_height"],
        "crater_volume_mm3": 1e9 * metrics["crater_area"] * s.thickness_m,
        "pileup_volume_mm3": 1e9 * metrics["pileup_area"] * s.thickness_m,
        "far_field_offset_um": 1e6 * (level - original), "slits_bridged": slits,
        "roughness": None if rough is None else {"Ra_um": 1e6 * rough["Ra"], "Rq_um": 1e6 * rough["Rq"],
                                                 "Rz_um": 1e6 * rough["Rz"],
                                                 "evaluation_length_mm": 1e3 * rough["evaluation_length"],
                                                 "sampling_lengths": rough["sampling_lengths"]},
        "spacing_um": 1e6 * dx, "particles": int(last.natoms), "seed": spec.seed,
    }
    energy = energy_histories(run_dir)
    if energy:
        summary.update({f"energy_{k}": v for k, v in drift(energy).items()})
    result = {"summary": summary, "impacts": impacts, "fragments": fragments,
              "dose": {"erodent_mass_kg": dose.tolist(), "removed_mass_kg": removed.tolist(), "steady_state": fit}}
    write_json_atomic(run_dir / "analysis.json", result)
    flat = {k: v for k, v in summary.items() if isinstance(v, (int, float, str)) and not isinstance(v, bool)}
    flat.update({f"removed_{m.replace('-', '_')}_kg": v["mass_kg"] for m, v in summary["removal_by_mechanism"].items()})
    if rough is not None:
        flat.update({f"roughness_{k}": v for k, v in summary["roughness"].items()})
    write_results(run_dir / "results.h5", "sequence_2d", flat, (centres, profile), level,
                  np.vstack(list(trajectories.values())) if trajectories else None,
                  energy, fragments=fragments, impacts=impacts, dose=result["dose"])
    if make_plots:
        plots.dose_curve(dose, removed, run_dir / "dose.png", fit)
        plots.surface_profile(centres, profile, level, run_dir / "profile.png",
                              f"after {len(st)} group(s): {1e6 * removed[-1]:.3g} mg removed")
        if energy:
            plots.energy_balance(energy, run_dir / "energy.png")
    return result

