"""``erosim analyze DIR --rate-field``: the plastic strain rate field of a single impact, read from
its dump series (``d_sph_epdot``, written since the templates dump it), and the flow-stress factor
of each rate law of the run's material at those rates (:mod:`erosim.analysis.rate_field`).

Dump often enough to resolve the loading (``run.dump_every``, a few tens of steps at 40 um); the
result's ``sampling_ratio`` says whether the frames did."""

from __future__ import annotations

import json
from functools import partial
from pathlib import Path

import numpy as np

from ..analysis import pictures
from ..analysis.dumps import dump_series, read_frame, read_header
from ..analysis.erodents import read_trajectories, trajectory_files
from ..analysis.rate_field import flowing, rate_field
from ..models.flow import cowper_symonds_factor, johnson_cook_factor
from ..spec.materials import material_file, target_material
from .rundir import write_json_atomic

COLUMN = "d_sph_epdot"


def _series(run_dir: Path) -> list[tuple[int, Path]]:
    files = [(s, p) for s, p in dump_series(run_dir / "target.*.dump") if COLUMN in read_header(p)[2]]
    if len(files) < 2:
        raise FileNotFoundError(f"{run_dir}: the rate field needs at least two target.*.dump frames with "
                                f"{COLUMN}, found {len(files)} (runs made before the templates dumped it have none; "
                                f"set run.dump_every to a few tens of steps)")
    return files


def laws_of(scene: dict) -> tuple[dict, dict]:
    """The rate laws of the run's material: {name: factor(rate)} and {name: constants}."""
    name = scene["target_material"]
    material = target_material(name, material_file(name, scene.get("materials_file")))
    laws, constants = {}, {}
    if material.cowper_symonds is not None:
        cs = material.cowper_symonds
        laws["cowper_symonds"] = partial(cowper_symonds_factor, D=cs.D, P=cs.P)
        constants["cowper_symonds"] = {"D": cs.D, "P": cs.P}
    jc = material.johnson_cook
    if jc.C > 0.0:
        laws["johnson_cook"] = partial(johnson_cook_factor, C=jc.C, rate0=jc.reference_strain_rate)
        constants["johnson_cook"] = {"C": jc.C, "reference_strain_rate": jc.reference_strain_rate}
    return laws, constants


def analyze_rate_field(run_dir: str | Path) -> dict:
    """The rate statistics of a run directory; also written to ``rate_field.json`` in it."""
    run_dir = Path(run_dir)
    scene = json.loads((run_dir / "scene.json").read_text())
    files = _series(run_dir)
    traj = read_trajectories(trajectory_files(run_dir))
    times, rates, ids = [], [], None
    for k, (step, path) in enumerate(files):
        # the plastic strain is needed at the first and last frame only (the strain accrued)
        columns = ["id", COLUMN] + (["d_sph_ep"] if k in (0, len(files) - 1) else [])
        frame = read_frame(path, columns)
        order = np.argsort(frame["id"])
        frame_ids = frame["id"][order]
        if ids is None:
            ids = frame_ids
            ep_first = frame["d_sph_ep"][order]
        elif not np.array_equal(ids, frame_ids):
            raise ValueError(f"{path}: its particles differ from those of the first frame")
        times.append(pictures.step_time(traj, step))
        rates.append(flowing(frame[COLUMN], str(path)))    # the flowing particles only: memory
    ep_last = frame["d_sph_ep"][order]
    laws, constants = laws_of(scene)
    result = rate_field(times, rates, ep_first, ep_last, laws).as_dict()
    result.update({"rate_model": scene.get("rate_model"), "laws": constants,
                   "first_step": files[0][0], "last_step": files[-1][0]})
    write_json_atomic(run_dir / "rate_field.json", result)
    return result
