"""Forward models for calibration: a trial target material in, the predicted crater of every
row out, the rows of one parameter set run in parallel (a process pool: the rows are
independent impacts, an ensemble).

Two rungs of the fidelity ladder (docs/fidelity_ladder.md):
- ``RigidPlasticForward``: erosim.models.rigid_plastic, in process, 0.1-1 CPU s a row at the
  calibration resolution; crater depth and rebound, no lip, no damage.
- ``SphForward``: the 2D plane-strain SPH workflow (erosim validate's runner), 1-4 CPU min a
  row; depth, lip, rebound, mechanism.  Each parameter set gets its own directory eval-NNNN
  holding the trial material (materials.toml) and one run directory per row.
"""

from __future__ import annotations

import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from ..spec.materials import TargetMaterial
from .toml_out import write_toml_atomic

# The spacing the speed-accuracy study of the reference (physics brief, scene 1) found adequate:
# pile-up impacts changed depth 1 % and lip 7 % between 20 and 60 um, chip-separation impacts
# changed depth > 40 % between 20 and 60 um but 5 % between 10 and 20 um.
SPACING_UM = {"pile-up": 60.0, "chip separation": 20.0}
# Columns per crater scale of the rigid-plastic rung during calibration: 50 -> 400 columns moved
# the depth < 1 % (bench/models_results.json), 100 -> 200 by 0.3 % on rows 1-5, at half the cost.
CALIBRATION_CELLS_PER_SCALE = 100


def _rigid_plastic_row(case: dict, material: TargetMaterial, cells: int) -> dict:
    from ..models import rhomboid_rung

    row = rhomboid_rung.run_case(case, None, material=material, cells_per_scale=cells)
    return {"point": row["point"], "depth_um": row["depth_um"], "lip_um": None,
            "rebound_mps": row["rebound_speed_mps"], "mechanism": row["mechanism"],
            "hardness_gpa": row["hardness_gpa"], "strain_rate_per_s": row["strain_rate_per_s"], "cpu_s": row["cpu_s"]}


class _Pooled:
    """Counts evaluations and CPU seconds; owns the process pool (closed with the object)."""

    fidelity = "?"
    quantities: frozenset = frozenset()

    def __init__(self, workers: int):
        self.workers = max(1, int(workers))
        self._pool = None
        self.evaluations = 0
        self.runs = 0
        self.cpu_s = 0.0
        self.wall_s = 0.0

    def pool(self):
        if self._pool is None and self.workers > 1:
            self._pool = ProcessPoolExecutor(max_workers=self.workers)
        return self._pool

    def close(self):
        if self._pool is not None:
            self._pool.shutdown()
            self._pool = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def _map(self, fn, arglists):
        t0 = time.perf_counter()
        pool = self.pool()
        if pool is None:
            rows = [fn(*a) for a in arglists]
        else:
            rows = [f.result() for f in [pool.submit(fn, *a) for a in arglists]]
        self.evaluations += 1
        self.runs += len(rows)
        self.cpu_s += sum(r["cpu_s"] for r in rows)
        self.wall_s += time.perf_counter() - t0
        return rows

    def cost(self) -> dict:
        return {"evaluations": self.evaluations, "runs": self.runs, "cpu_s": self.cpu_s, "wall_s": self.wall_s,
                "workers": self.workers}


class RigidPlasticForward(_Pooled):
    fidelity = "rigid-plastic"
    quantities = frozenset({"depth_um", "rebound_mps"})

    def __init__(self, cases: list[dict], workers: int = 2, cells_per_scale: int = CALIBRATION_CELLS_PER_SCALE):
        super().__init__(workers)
        self.cases = cases
        self.cells = int(cells_per_scale)

    def settings(self) -> dict:
        from ..models.rhomboid_rung import SETTINGS

        return {**SETTINGS, "cells_per_scale": self.cells}

    def predict(self, material: TargetMaterial, cases: list[dict] | None = None) -> list[dict]:
        return self._map(_rigid_plastic_row, [(c, material, self.cells) for c in (cases or self.cases)])


def _sph_row(run_dir: str, case: dict, spacing_um: float, nprocs: int) -> dict:
    from ..cli.validate import SphRung, _run_case

    row = _run_case(run_dir, case, SphRung(spacing_um), nprocs)
    return {"point": row["point"], "depth_um": row["depth_um"], "lip_um": row["lip_um"],
            "rebound_mps": row["rebound_speed_mps"], "mechanism": row["mechanism"], "cpu_s": row["cpu_s"],
            "run_dir": row["run_dir"]}


class SphForward(_Pooled):
    fidelity = "sph"
    quantities = frozenset({"depth_um", "lip_um", "rebound_mps"})

    def __init__(self, cases: list[dict], root: Path, workers: int = 1, nprocs: int = 1,
                 spacing_um: float | None = None):
        super().__init__(workers)
        self.cases = cases
        self.root = Path(root)
        self.nprocs = int(nprocs)
        self.spacing_um = spacing_um
        self.calls = 0

    def spacing_for(self, case: dict) -> float:
        """The given spacing, else the one the reference's spacing study found adequate for the
        row's measured mechanism."""
        if self.spacing_um is not None:
            return float(self.spacing_um)
        return SPACING_UM["chip separation" if case.get("measured_mechanism") == "chip separation" else "pile-up"]

    def settings(self) -> dict:
        return {"fidelity": "sph", "dimension": 2, "rate_model": "cowper_symonds", "thermal_softening": True,
                "damage": True, "friction": 0.1, "nprocs": self.nprocs,
                "spacing_um": {str(int(c["point"])): self.spacing_for(c) for c in self.cases}}

    def predict(self, material: TargetMaterial, cases: list[dict] | None = None) -> list[dict]:
        from .material_entry import material_table

        # numbered by call, not by completed evaluation: a failed evaluation keeps its directory
        self.calls += 1
        d = self.root / f"eval-{self.calls:04d}"
        d.mkdir(parents=True, exist_ok=False)
        write_toml_atomic(d / "materials.toml", {material.name: material_table(material)})
        args = []
        for case in cases or self.cases:
            run_dir = d / f"point-{int(case['point']):03d}"
            run_dir.mkdir()
            trial = dict(case, target=material.name, materials_file=str((d / "materials.toml").resolve()))
            args.append((str(run_dir), trial, self.spacing_for(case), self.nprocs))
        return self._map(_sph_row, args)
