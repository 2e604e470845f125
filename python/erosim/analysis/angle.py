"""Erosion rate against impact angle across scenes, and the angle of the maximum.

Each run directory gives one point (impact angle alpha from the surface, erosion rate as
removed target mass per erodent mass, dimensionless):

* a ``sequence_2d`` or ``overlapping_3d`` run with a dose curve (``dose.json``) of at least four groups that reaches
  a steady state (:func:`erosim.analysis.dose.steady_state_rate` with r^2 >= ``r2_min``,
  0.995 by default: with the looser 0.98 an incubation stretch of two groups in eight still
  passes as linear and biases the slope by 8 %): the steady-state slope;
* otherwise the cumulative ratio, removed mass over launched erodent mass (also for a single
  ``rhomboid_2d`` impact: removed particles x particle mass over the erodent mass).

The source of each rate is recorded.  Runs at the same angle are averaged (their spread is
reported).  Through the mean rates a curve is drawn by one of:

* ``spline``: a natural cubic spline through the points (at least three angles), evaluated
  only between the smallest and largest angle (no extrapolation);
* ``oka``: a least-squares fit of Oka's angle function (Oka, Okamura & Yoshida, Wear 259
  (2005) 95) ``E = E90 sin(a)^n1 (1 + H (1 - sin a))^n2`` with H the target's Vickers hardness
  in GPa (given; 1.0 for Al6061-T6) and E90, n1, n2 fitted (at least four angles).

The angle of the maximum is that of the curve's highest point on a 0.01 deg grid.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from .dose import steady_state_rate


def run_point(run_dir: str | Path, r2_min: float = 0.995) -> dict:
    """Impact angle and erosion rate of one finished run directory."""
    run_dir = Path(run_dir)
    scene_path = run_dir / "scene.json"
    if not scene_path.is_file():
        raise FileNotFoundError(f"{run_dir}: not an erosim run directory (no scene.json)")
    scene = json.loads(scene_path.read_text())
    kind = scene.get("kind")
    if kind in ("sequence_2d", "overlapping_3d"):
        dose_path = run_dir / "dose.json"
        if not dose_path.is_file():
            raise FileNotFoundError(f"{run_dir}: no dose.json; finish the run (erosim run --resume {run_dir})")
        groups = json.loads(dose_path.read_text())["groups"]
        if not groups:
            raise ValueError(f"{run_dir}: dose.json has no completed group")
        dose = np.array([0.0] + [g["erodent_mass_kg"] for g in groups])
        removed = np.array([0.0] + [g["removed_mass_kg"] for g in groups])
        point = {"run_dir": str(run_dir), "kind": kind, "alpha_deg": float((scene.get("single") or scene)["alpha_deg"]),
                 "erodent_mass_kg": float(dose[-1]), "removed_mass_kg": float(removed[-1])}
        if removed[-1] == 0.0:
            point.update({"erosion_rate": 0.0, "rate_source": "no material removed"})
            return point
        try:
            fit = steady_state_rate(dose, removed, r2_min=r2_min) if len(dose) >= 5 else None
        except ValueError:
            fit = None
        if fit is not None:
            point.update({"erosion_rate": fit["rate"], "rate_source": "steady-state slope",
                          "steady_state_r2": fit["r2"], "r2_min": r2_min, "onset_dose_kg": fit["onset_dose"]})
        else:
            point.update({"erosion_rate": float(removed[-1] / dose[-1]), "rate_source": "cumulative ratio"})
        return point
    if kind == "rhomboid_2d":
        summary_path = run_dir / "summary.json"
        if not summary_path.is_file():
            raise FileNotFoundError(f"{run_dir}: no summary.json; analyse it first (erosim analyze {run_dir})")
        from ..spec.materials import material_file, target_material

        summary = json.loads(summary_path.read_text())
        short = scene["long_diagonal_m"] * math.tan(math.radians(90.0 - scene["angularity_deg"]))
        m_erodent = scene["erodent_density"] * 0.5 * scene["long_diagonal_m"] * short * scene["thickness_m"]
        material = target_material(scene["target_material"],
                                   material_file(scene["target_material"], scene.get("materials_file")))
        m_particle = material.density * scene["spacing_m"] ** 2 * scene["thickness_m"]
        removed = summary["removed_particles"] * m_particle
        return {"run_dir": str(run_dir), "kind": kind, "alpha_deg": float(scene["alpha_deg"]),
                "erodent_mass_kg": m_erodent, "removed_mass_kg": removed,
                "erosion_rate": removed / m_erodent, "rate_source": "cumulative ratio"}
    raise ValueError(f"{run_dir}: scene kind {kind!r} has no erosion rate; allowed: sequence_2d, overlapping_3d, rhomboid_2d")


def oka_function(alpha_deg, e90, n1, n2, hardness_gpa):
    s = np.sin(np.radians(alpha_deg))
    return e90 * s ** n1 * (1.0 + hardness_gpa * (1.0 - s)) ** n2


def fit_angle_curve(alpha_deg, rate, method: str = "spline", hardness_gpa: float = 1.0) -> dict:
    """Mean rate per angle, the fitted curve on a grid and the angle of its maximum."""
    alpha, rate = np.asarray(alpha_deg, float), np.asarray(rate, float)
    if np.any((alpha <= 0.0) | (alpha > 90.0)):
        raise ValueError(f"impact angles must be in (0, 90] deg; got {sorted(set(alpha.tolist()))}")
    angles = np.unique(alpha)
    mean = np.array([rate[alpha == a].mean() for a in angles])
    spread = np.array([rate[alpha == a].std(ddof=1) if (alpha == a).sum() > 1 else 0.0 for a in angles])
    grid = np.arange(angles[0], angles[-1] + 1e-9, 0.01)
    out = {"angles_deg": angles.tolist(), "mean_rate": mean.tolist(), "std_rate": spread.tolist(),
           "runs_per_angle": [int((alpha == a).sum()) for a in angles], "method": method}
    if method == "spline":
        from scipy.interpolate import CubicSpline

        if len(angles) < 3:
            raise ValueError(f"a spline through the erosion rates needs at least 3 impact angles, got {len(angles)}")
        curve = CubicSpline(angles, mean, bc_type="natural")(grid)
    elif method == "oka":
        from scipy.optimize import curve_fit

        if len(angles) < 4:
            raise ValueError(f"Oka's angle function has 3 parameters: it needs at least 4 impact angles, got {len(angles)}")
        if not hardness_gpa > 0:
            raise ValueError(f"hardness {hardness_gpa} GPa must be > 0")

        def f(a, e90, n1, n2):
            return oka_function(a, e90, n1, n2, hardness_gpa)

        e0 = float(mean[np.argmin(np.abs(angles - 90.0))]) or float(mean.max()) or 1.0
        params, _ = curve_fit(f, angles, mean, p0=[e0, 0.7, 2.0], maxfev=20000)
        curve = f(grid, *params)
        residual = mean - f(angles, *params)
        out.update({"e90": float(params[0]), "n1": float(params[1]), "n2": float(params[2]),
                    "hardness_gpa": hardness_gpa, "rms_residual": float(np.sqrt(np.mean(residual ** 2)))})
    else:
        raise ValueError(f"angle curve method {method!r} unknown; allowed: spline, oka")
    k = int(np.argmax(curve))
    out.update({"grid_deg": grid[::100].tolist(), "curve": curve[::100].tolist(),
                "angle_of_maximum_deg": float(grid[k]), "maximum_rate": float(curve[k]),
                "maximum_at_range_end": bool(k in (0, len(grid) - 1)),
                "data_angle_of_maximum_deg": float(angles[int(np.argmax(mean))])})
    return out


def sweep(run_dirs, method: str = "spline", hardness_gpa: float = 1.0, r2_min: float = 0.995) -> dict:
    """Points of several run directories and the fitted curve."""
    if not 0.0 < r2_min <= 1.0:
        raise ValueError(f"r2_min {r2_min} must be in (0, 1]")
    points = [run_point(d, r2_min) for d in run_dirs]
    fit = fit_angle_curve([p["alpha_deg"] for p in points], [p["erosion_rate"] for p in points], method, hardness_gpa)
    return {"points": points, "fit": fit}
