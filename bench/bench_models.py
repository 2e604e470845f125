"""Cost and resolution of the cheap rungs (erosim.models): the rigid-plastic model on the 8
rows of data/rhomboid_impacts_al6061.csv at 50-400 columns per crater scale (depth, rebound,
spin, CPU s), and the analytic models' time per E(angle) curve.  Prints the figures and writes
bench/models_results.json (or -o PATH).  A benchmark, not a test: times depend on the machine."""

from __future__ import annotations

import json
import math
import sys
import time
from pathlib import Path

import numpy as np

from erosim.cli.validate import read_cases
from erosim.models import analytic
from erosim.models.rhomboid_rung import spec_for_case
from erosim.models.rigid_plastic import simulate
from erosim.workflow.rundir import versions, write_json_atomic

HERE = Path(__file__).resolve().parent
CASES = HERE.parent / "data" / "rhomboid_impacts_al6061.csv"


def main(resolutions=(50, 100, 200, 400), output: Path = HERE / "models_results.json") -> int:
    rows = []
    for case in read_cases(CASES):
        spec, _ = spec_for_case(case)
        for n in resolutions:
            out = simulate(spec.model_copy(update={"cells_per_scale": n}))
            rows.append({"point": int(case["point"]), "cells_per_scale": n, "depth_um": 1e6 * out["depth_m"],
                         "crater_area_um2": 1e12 * out["crater_area_m2"], "rebound_speed_mps": out["rebound_speed_mps"],
                         "spin_rad_per_s": out["final_spin_rad_per_s"], "tumbling": out["tumbling"],
                         "cut": out["cut"], "steps": out["steps"], "cpu_s": out["cpu_s"]})
            r = rows[-1]
            print(f"point {r['point']} cells {n:4d}: depth {r['depth_um']:7.2f} um, rebound {r['rebound_speed_mps']:6.2f} m/s, "
                  f"spin {r['spin_rad_per_s']:8.0f} rad/s ({r['tumbling']}), {r['steps']} steps, {r['cpu_s']:.2f} CPU s", flush=True)
    a = np.radians(np.linspace(0.0, 90.0, 91))
    t0, reps = time.process_time(), 2000
    for _ in range(reps):
        analytic.finnie_erosion_ratio(a, 117.0, 2800.0, 4e8)
        analytic.oka_erosion_ratio(a, 117.0, 1.157, 150e-6, 2800.0)
        analytic.dnv_erosion_ratio(a, 117.0, 5.8e-9, 2.3)
    analytic_s = (time.process_time() - t0) / reps
    print(f"analytic: three 91-angle curves in {1e6 * analytic_s:.0f} CPU us")
    per_res = {n: sum(r["cpu_s"] for r in rows if r["cells_per_scale"] == n) for n in resolutions}
    for n, s in per_res.items():
        print(f"rigid-plastic, {n} cells per scale: {s:.2f} CPU s for the 8 rows")
    write_json_atomic(output, {"rigid_plastic": rows, "rigid_plastic_cpu_s_8_rows": per_res,
                               "analytic_cpu_s_three_curves": analytic_s, "versions": versions()})
    print(f"results {output}")
    return 0


if __name__ == "__main__":
    import argparse

    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--resolutions", default="50,100,200,400",
                        help="rigid-plastic cells per crater scale, comma-separated")
    parser.add_argument("-o", "--output", type=Path, default=HERE / "models_results.json",
                        help="JSON results (default bench/models_results.json; make speed-accuracy: docs/)")
    args = parser.parse_args()
    sys.exit(main(tuple(int(n) for n in args.resolutions.split(",")), args.output))
