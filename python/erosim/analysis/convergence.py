"""Convergence of outputs against a setting: change against a reference run, Richardson
extrapolation where the convergence is regular, cost, the settings within a tolerance.

Two kinds of setting (:func:`is_ladder`):

* a numeric ladder (``target.spacing_um``, ``run.cfl``): every value is a number and a smaller
  value is finer (a particle spacing, a time-step factor).  The reference is the finest (the
  smallest) value, the best estimate the Richardson extrapolation of the three finest runs where
  their convergence is regular, else the finest run.
* a categorical setting (``physics.kernel = wendland, cubic``; anything with a word or a
  boolean): no value is finer than another, so there is no finest run and no Richardson
  estimate.  The reference is the first value listed, and the best estimate is its run.
"""

from __future__ import annotations

import math
import numbers

import numpy as np


def richardson(h: np.ndarray, f: np.ndarray) -> dict | None:
    """From the three finest settings h1 < h2 < h3 (ratios may differ) with values f1, f2, f3:
    the observed order p (solving (f3 - f2)/(f2 - f1) = (h3^p - h2^p)/(h2^p - h1^p)) and the
    extrapolated value f0 = f1 - (f2 - f1) h1^p / (h2^p - h1^p).  None when the convergence is
    not monotone (the differences change sign) or p falls outside [0.25, 8]."""
    order = np.argsort(h)
    h, f = np.asarray(h, float)[order][:3], np.asarray(f, float)[order][:3]
    if len(h) < 3:
        return None
    d21, d32 = f[1] - f[0], f[2] - f[1]
    if d21 == 0.0 or d32 == 0.0 or np.sign(d21) != np.sign(d32):
        return None
    target = d32 / d21

    def g(p):
        return (h[2] ** p - h[1] ** p) / (h[1] ** p - h[0] ** p) - target

    lo, hi = 0.25, 8.0
    if g(lo) * g(hi) > 0:
        return None
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if g(lo) * g(mid) <= 0:
            hi = mid
        else:
            lo = mid
    p = 0.5 * (lo + hi)
    f0 = f[0] - d21 * h[0] ** p / (h[1] ** p - h[0] ** p)
    return {"order": float(p), "extrapolated": float(f0)}


def is_ladder(settings: list) -> bool:
    """True when every setting is a number (booleans are not): a refinement ladder, smaller finer."""
    return all(isinstance(s, numbers.Real) and not isinstance(s, bool) for s in settings)


def reference_index(settings: list) -> int:
    """The run the others are compared with: the smallest value of a numeric ladder, the first
    value listed of a categorical setting."""
    return int(np.argmin(np.asarray(settings, float))) if is_ladder(settings) else 0


def relative_change(value: float, reference: float) -> float | None:
    """value / reference - 1; 0 when both are 0 (an output that stays zero, such as the removed
    mass of a pile-up crater, has not changed); None when it is undefined (a non-finite value,
    or a zero reference with a non-zero value: the absolute difference says how far)."""
    if not (math.isfinite(value) and math.isfinite(reference)):
        return None
    if reference == 0.0:
        return 0.0 if value == 0.0 else None
    return float(value / reference - 1.0)


def _finite_or_none(x: float) -> float | None:
    return float(x) if math.isfinite(x) else None


def study(settings: list, values: dict[str, list[float]], costs: list[float], tolerance: float) -> dict:
    """Per output: values, relative change and absolute difference against the reference run,
    Richardson estimate (numeric ladders only), the relative error against the best estimate,
    the settings within `tolerance` of it and the cheapest of them.  Non-finite values (an
    output a run did not give) become None."""
    ladder = is_ladder(settings)
    ref = reference_index(settings)
    out = {}
    for name, vals in values.items():
        v = np.asarray(vals, float)
        rich = richardson(np.asarray(settings, float), v) if ladder and np.all(np.isfinite(v)) else None
        best = rich["extrapolated"] if rich else v[ref]
        error = [None if e is None else abs(e) for e in (relative_change(x, best) for x in v)]
        within = [i for i, e in enumerate(error) if e is not None and e <= tolerance]
        cheapest = min(within, key=lambda i: costs[i]) if within else None
        out[name] = {
            "values": [_finite_or_none(x) for x in v],
            "change_vs_reference": [relative_change(x, v[ref]) for x in v],
            "difference_vs_reference": [_finite_or_none(x - v[ref]) for x in v],
            "richardson": rich, "best_estimate": _finite_or_none(best), "error_vs_best": error,
            "within_tolerance": [settings[i] for i in within],
            "cheapest_within_tolerance": None if cheapest is None else _setting(settings[cheapest], ladder)}
    return out


def _setting(value, ladder: bool):
    return float(value) if ladder else value


def overall(settings: list, outputs: dict, costs: list[float], tolerance: float) -> dict:
    """The settings within the tolerance for every output at once (outputs no run gave are left
    out), and the cheapest of them: the setting to use when every output matters."""
    considered = [name for name, r in outputs.items() if any(x is not None for x in r["values"])]

    def agrees(i):
        return all(outputs[name]["error_vs_best"][i] is not None and outputs[name]["error_vs_best"][i] <= tolerance
                   for name in considered)

    agree = [i for i in range(len(settings)) if agrees(i)]
    cheapest = min(agree, key=lambda i: costs[i]) if agree else None
    return {"outputs_considered": considered, "within_tolerance": [settings[i] for i in agree],
            "cheapest_within_tolerance": None if cheapest is None else _setting(settings[cheapest],
                                                                                 is_ladder(settings))}
