"""The plastic strain rate field of an impact, and the flow-stress factor each rate law draws from it.

A rate law scales the flow stress by a factor R(epdot).  Which rates matter is set by where the
plastic strain is accrued, so every statistic here weights a particle's rate at a dump frame by
the plastic strain it accrues around that frame, ``epdot_i(t_k) * dt_k`` (``dt_k`` the trapezoid
weight of frame k on the frames' times).  Lattice particles of a target have one mass, so
particles are not weighted further.  Reported:

* the weighted percentiles of the rate (p50: half the plastic strain is accrued faster);
* for each law (the rate factors of :mod:`erosim.models.flow`), the weighted mean factor: the
  rate hardening the impact's plastic work sees;
* the sampling check: the strain the frames integrate, ``sum_i sum_k epdot_i(t_k) dt_k``,
  against the strain accrued between the first and last frame, ``sum_i (ep_i(end) - ep_i(0))``.
  Near 1, the frames are dense enough for the statistics; far below, the dump interval misses
  the short loading (dump more often).

A particle not flowing at a frame carries no weight there, so a frame is kept as its flowing
rates alone (:func:`flowing`): the memory goes as the plastic zone times the frames, not as the
whole target times the frames (a 3D target of millions of particles flows in a small part).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Mapping, Sequence

import numpy as np

PERCENTILES = (10, 50, 90, 99)


def trapezoid_weights(times: Sequence[float]) -> np.ndarray:
    """Weights w_k with sum_k w_k f(t_k) the trapezoid integral of f over [t_0, t_last]."""
    t = np.asarray(times, dtype=float)
    if t.ndim != 1 or len(t) < 2:
        raise ValueError(f"rate field: needs at least two frames, got {t.size}")
    dt = np.diff(t)
    if np.any(dt <= 0.0):
        raise ValueError("rate field: frame times must increase")
    w = np.zeros_like(t)
    w[:-1] += 0.5 * dt
    w[1:] += 0.5 * dt
    return w


def flowing(rates: np.ndarray, where: str = "a frame") -> np.ndarray:
    """The positive rates of one frame (the particles accruing plastic strain there), once every
    rate of the frame is checked to be finite (a NaN is refused, not dropped as not flowing)."""
    r = np.asarray(rates, dtype=float).ravel()
    if not np.all(np.isfinite(r)):
        raise ValueError(f"rate field: a plastic strain rate in {where} is not finite")
    return r[r > 0.0]


def weighted_percentile(values: np.ndarray, weights: np.ndarray, q: float) -> float:
    """The value below which a fraction q/100 of the weight lies (linear between sorted points)."""
    order = np.argsort(values)
    v, w = values[order], weights[order]
    cum = np.cumsum(w)
    if cum[-1] <= 0.0:
        return math.nan
    return float(np.interp(q / 100.0 * cum[-1], cum - 0.5 * w, v))


@dataclass(frozen=True)
class RateField:
    frames: int
    time_span_s: float
    strain_sampled: float
    strain_accrued: float
    rate_percentiles: dict[str, float]
    factors: dict[str, float]

    @property
    def sampling_ratio(self) -> float:
        return self.strain_sampled / self.strain_accrued if self.strain_accrued > 0.0 else math.nan

    def as_dict(self) -> dict:
        return {"frames": self.frames, "time_span_us": 1e6 * self.time_span_s,
                "strain_sampled": self.strain_sampled, "strain_accrued": self.strain_accrued,
                "sampling_ratio": self.sampling_ratio,
                "rate_percentiles_per_s": self.rate_percentiles, "mean_factors": self.factors}


def rate_field(times: Sequence[float], rates: Sequence[np.ndarray], ep_first: np.ndarray, ep_last: np.ndarray,
               laws: Mapping[str, Callable[[np.ndarray], np.ndarray]]) -> RateField:
    """Statistics of the plastic strain rate over frames: each frame the rates of its particles,
    all of them or only the flowing ones (:func:`flowing`; the others weigh nothing)."""
    if len(rates) != len(times):
        raise ValueError(f"rate field: {len(times)} frame times but {len(rates)} rate frames")
    w_t = trapezoid_weights(times)
    kept = [flowing(x, f"frame {k}") for k, x in enumerate(rates)]
    flat_r = np.concatenate(kept)
    flat_w = flat_r * np.repeat(w_t, [len(x) for x in kept])
    total = float(flat_w.sum())
    pct = {f"p{q}": (weighted_percentile(flat_r, flat_w, q) if total > 0.0 else math.nan) for q in PERCENTILES}
    factors = {name: (float((law(flat_r) * flat_w).sum() / total) if total > 0.0 else math.nan)
               for name, law in laws.items()}
    accrued = float(np.sum(np.asarray(ep_last, dtype=float) - np.asarray(ep_first, dtype=float)))
    return RateField(frames=len(times), time_span_s=float(times[-1] - times[0]), strain_sampled=total,
                     strain_accrued=accrued, rate_percentiles=pct, factors=factors)
