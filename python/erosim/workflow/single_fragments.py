"""Fragments of a single rhomboid_2d impact (one stage: initial -> final dump), attributed and
classified like a sequence's (erosim.analysis.attribution): fragments.json and summary entries."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..analysis.attribution import Stage, attribute, totals
from ..analysis.dumps import read_frame
from ..analysis.erodents import COL, read_trajectories, run_erodent_shapes, trajectory_files
from ..analysis.removal import anchor_ids, initial_bonds
from .rundir import write_json_atomic

COLUMNS = ("id", "x", "y", "d_sph_D")


def single_impact_fragments(run_dir: Path, spec) -> dict:
    """Fragments of a rhomboid_2d run (one stage: initial -> final dump), attributed and
    classified like a sequence's; summary entries plus fragments.json."""
    run_dir = Path(run_dir)
    dx = spec.spacing_m
    # full 3D: removal links particles in space; the rules read x, y (erosim.analysis.attribution)
    space = ("z",) if getattr(spec, "whole_thickness", False) else ()
    initial = read_frame(run_dir / "target_initial.dump", ["id", "x", "y", *space])
    final = read_frame(run_dir / "target_final.dump", [*COLUMNS, *space])
    ids = initial["id"].astype(int)
    if not np.array_equal(final["id"].astype(int), ids):
        raise ValueError(f"{run_dir}: target_final.dump holds other particle ids than target_initial.dump")
    trajectories = read_trajectories(trajectory_files(run_dir))
    t_end = float(max(rows[-1, COL["time"]] for rows in trajectories.values()))
    stage = Stage(1, ids, initial.stack("x", "y", *space), final.stack("x", "y", *space), final["d_sph_D"], (1,),
                  0.0, t_end)
    mass = spec.represented_particle_mass_kg()
    anchors = anchor_ids(ids, initial["y"], dx, spec.fine_depth() if getattr(spec, "graded", False) else None)
    fragments = attribute([stage], trajectories, run_erodent_shapes(run_dir), anchors, dx,
                          float(initial["y"].max() + 0.5 * dx), mass,
                          bonds=initial_bonds(ids, stage.before, dx))
    write_json_atomic(run_dir / "fragments.json", {"fragments": fragments})
    from .sequence_analysis import dominant_mechanism

    by = totals(fragments)["by_mechanism"]
    return {"removed_mass_mg": 1e6 * sum(f["mass_kg"] for f in fragments),
            "removal_mechanism": dominant_mechanism(fragments),
            **{f"removed_{m.replace('-', '_')}_mg": 1e6 * v["mass_kg"] for m, v in by.items()}}
