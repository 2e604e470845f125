"""One isolated 3D impact (spec.isolated): prepare a run directory, run it, measure the crater.

The run directory holds scene.json, versions.json, erodent.in (the particle in fix erodent's
file format), the rendered in.lammps and, after the run, the dumps, the erodent trajectory,
summary.json and results.h5.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from ..analysis.dumps import read_dump, read_table
from ..analysis.energy import max_drift_percent
from ..analysis.lammps_output import erodents_at_rest, read_ave_time
from ..analysis.mechanism import crater_mechanism, cutting_fraction
from ..analysis.removal import anchor_ids, detached, initial_bonds
from ..analysis.store import write_results
from ..analysis.surface import height_map, isolated_crater_metrics_3d, scan_limits, top_face_edges
from ..analysis.tumbling import tumbling
from ..atomic import write_text_atomic
from ..inputs.render import render_to
from ..spec.isolated import IsolatedImpact
from ..spec.materials import target_material
from . import single_impact
from .rundir import versions, write_json_atomic
from .single_impact import run  # noqa: F401  (the same launcher runs every single-run scene)

TEMPLATE = "isolated_3d.lmp.j2"
KIND = "isolated_3d"


def single_impact_analyzers() -> dict:
    """The analysis of each scene kind with one erodent and one crater, by scene.json's kind."""
    return {single_impact.KIND: single_impact.analyze, KIND: analyze}


def prepare(spec: IsolatedImpact, run_dir: Path) -> Path:
    """Write scene.json, versions.json, erodent.in and the rendered in.lammps into run_dir."""
    run_dir = Path(run_dir)
    write_json_atomic(run_dir / "scene.json", {"kind": KIND, **spec.model_dump()})
    write_json_atomic(run_dir / "versions.json", versions())
    write_text_atomic(run_dir / "erodent.in", spec.erodent_file_text())
    return render_to(TEMPLATE, spec.template_values(), run_dir / "in.lammps")


def load_spec(run_dir: Path) -> IsolatedImpact:
    data = json.loads((Path(run_dir) / "scene.json").read_text())
    if data.pop("kind", None) != KIND:
        raise ValueError(f"{run_dir}: not an {KIND} run directory")
    return IsolatedImpact(**data)


def _cut_chip(initial: np.ndarray, final: np.ndarray, removed: np.ndarray, traj: np.ndarray, spec) -> bool:
    """Whether the removed particles were cut off ahead of the particle (erosim.analysis.cutting),
    with their positions before the impact."""
    from ..analysis.cutting import chip_cut

    if not removed.any():
        return False
    where = {int(i): k for k, i in enumerate(initial[:, 0].astype(int))}
    before = initial[[where[int(i)] for i in final[removed, 0]], 2:5]
    return chip_cut(before, traj, np.vstack(spec.lab_vertices_m()), spec.spacing_m)


def analyze(run_dir: Path) -> dict:
    """Crater (depth, volume, pile-up), removal, rebound and tumbling; writes summary.json and results.h5."""
    run_dir = Path(run_dir)
    spec = load_spec(run_dir)
    dx = spec.spacing_m
    initial = read_dump(run_dir / "target_initial.dump")     # complete, or TornDump naming the file
    final = read_dump(run_dir / "target_final.dump")
    traj = read_table(run_dir / "erodent.txt")
    # the held or absorbing base, and in a graded target everything below its fine band's two
    # lowest layers (the removal's links are sized by the fine spacing)
    base_ids = anchor_ids(initial[:, 0].astype(int), initial[:, 4], dx, spec.fine_depth() if spec.graded else None)
    removed, labels = detached(final[:, 2:5], final[:, 10], np.isin(final[:, 0].astype(int), base_ids), dx,
                               ids=final[:, 0], bonds=initial_bonds(initial[:, 0], initial[:, 2:5], dx))
    original = float(initial[:, 4].max() + 0.5 * dx)
    lx, ly, _ = spec.target_size()
    kept = final[~removed]
    # the map covers the top face as it stands at the end (its free sides may have drawn in)
    edges = top_face_edges(initial[:, 0].astype(int), initial[:, 2:5], dx)
    (x0, x1), (y0, y1) = scan_limits(edges, kept[:, 0].astype(int), kept[:, 2:5], dx,
                                     [(-0.5 * lx, 0.5 * lx), (-0.5 * ly, 0.5 * ly)])
    xc, yc, zmap = height_map(kept[:, 2], kept[:, 3], kept[:, 4], dx, (x0, x1, y0, y1))
    m = isolated_crater_metrics_3d(zmap, original, dx, tolerance=0.02 * dx)
    v_in, v_out = traj[0][6:9], traj[-1][6:9]
    # spin about y, the axis normal to the flight plane x-z; with z up, +y spin rolls forward
    # along +x: negate so that tumbling() sees the 2D convention (negative = forward)
    size = spec.size_m()
    turn = tumbling(traj[:, 1], -traj[:, 10], np.linalg.norm(traj[:, 16:19], axis=1), v_in[0], spec.speed_mps,
                    0.5 * size)
    rebound = float(np.linalg.norm(v_out))
    density = target_material(spec.target_material).density
    mass_target = density * dx ** 3
    summary = {
        "particle_id": spec.particle_id,
        "depth_um": 1e6 * m["depth"],
        "lip_um": 1e6 * m["lip_height"],
        "crater_volume_um3": 1e18 * m["crater_volume"],
        "pileup_volume_um3": 1e18 * m["pileup_volume"],
        "crater_area_um2": 1e12 * m["crater_area"],
        "rebound_speed_mps": rebound,
        "rebound_angle_deg": float(math.degrees(math.atan2(v_out[2], math.hypot(v_out[0], v_out[1]))))
        if rebound > 0 else None,
        "tumbling": turn["tumbling"],
        "rotation_during_impact_deg": turn["rotation_deg"],
        "primary_spin_change_rad_per_s": turn["primary_spin_change_rad_per_s"],
        "contact_episodes": turn["contact_episodes"],
        "rebound_tumbling": turn["rebound_tumbling"],
        "removed_particles": int(removed.sum()),
        "removed_mass_kg": mass_target * int(removed.sum()),
        "erodent_mass_kg": spec.mass_kg(),
        "erosion_ratio": mass_target * int(removed.sum()) / spec.mass_kg(),
        "fragments": int(labels.max() + 1) if removed.any() else 0,
        "failed_particles": int((final[:, 10] >= 1.0).sum()),
        "particles": int(len(final)),
        "spacing_um": 1e6 * dx,
        "coarse_factor": spec.coarse_factor,
        "target_size_um": [1e6 * s for s in spec.target_size()],
        # embedded: the run ended with the particle in contact and almost still (fix erodent at_rest)
        "erodent_at_rest": bool(erodents_at_rest(run_dir / "log.lammps")),
    }
    chip = summary["removed_mass_kg"] if _cut_chip(initial, final, removed, traj, spec) else 0.0
    summary["cutting_fraction"] = cutting_fraction(chip, density * m["crater_volume"])
    summary["mechanism"] = crater_mechanism("chip separation" if chip else "pile-up", summary["cutting_fraction"])
    energy = read_ave_time(run_dir / "energy.txt") if (run_dir / "energy.txt").is_file() else {}
    if energy:
        summary["energy_drift_percent"] = max_drift_percent(energy["v_etot"])
    write_results(run_dir / "results.h5", KIND, summary, None, original, traj, energy, (xc, yc, zmap))
    # last: a summary.json means the whole analysis is done (erosim run --resume relies on it)
    write_json_atomic(run_dir / "summary.json", summary)
    return summary
