"""How well the means of a sample of impacts are known: the standard error of a mean, and how far
apart the means of several independent samples of the same size would fall, by drawing samples
from the members done (bootstrap).  A wide spread of craters (a few deep ones among many
scratches) makes a mean uncertain however well each impact is resolved; these figures say how
many members a sample needs before two samples can be told apart from chance."""

from __future__ import annotations

import math

import numpy as np

TRIALS = 20_000
CHUNK = 1_000   # trials drawn at once: memory of CHUNK x samples x size indices


def standard_error_percent(values) -> float | None:
    """Standard error of the mean as a percentage of the mean; None below two values or at a zero mean."""
    v = np.asarray(values, dtype=float)
    if len(v) < 2 or v.mean() == 0:
        return None
    return float(100.0 * v.std(ddof=1) / math.sqrt(len(v)) / abs(v.mean()))


def spread_of_sample_means(values, samples: int = 3, size: int | None = None, tolerance: float = 0.06,
                           trials: int = TRIALS, seed: int = 0, auxiliary=None) -> dict:
    """Draw ``samples`` samples of ``size`` members (default: as many as given) with replacement,
    ``trials`` times, and take the spread of their means, largest over smallest less one.  Returns
    the median spread, the fraction of trials within ``tolerance`` and the sample size at which the
    median spread would be ``tolerance`` (the spread falls as one over the root of the size).

    With ``auxiliary`` (each member's value of a quantity of known population mean, such as its
    particle's mass), each sample's estimate is the ratio estimate (:func:`ratio_estimate`) in
    place of its plain mean; the known mean scales every estimate alike, so the spread needs only
    the ratios."""
    v = _values(values, "spread_of_sample_means")
    x = None if auxiliary is None else _auxiliary(auxiliary, len(v), "spread_of_sample_means")
    if samples < 2:
        raise ValueError(f"spread_of_sample_means: samples = {samples}, must be 2 or more")
    if not 0 < tolerance < 1:
        raise ValueError(f"spread_of_sample_means: tolerance = {tolerance}, must be in (0, 1)")
    size = int(size or len(v))
    rng = np.random.default_rng(seed)
    spreads = []
    for start in range(0, trials, CHUNK):
        k = min(CHUNK, trials - start)
        pick = rng.integers(0, len(v), size=(k, samples, size))
        means = v[pick].mean(axis=2) if x is None else v[pick].sum(axis=2) / x[pick].sum(axis=2)
        low, high = means.min(axis=1), means.max(axis=1)
        with np.errstate(divide="ignore", invalid="ignore"):
            spreads.append(np.where(low > 0, high / low - 1.0, np.where(high > 0, np.inf, 0.0)))
    spread = np.concatenate(spreads)
    median = float(np.median(spread))
    return {"samples": samples, "size": size, "trials": trials, "seed": seed,
            "estimate": "mean" if x is None else "ratio",
            "median_spread_percent": 100.0 * median, "tolerance_percent": 100.0 * tolerance,
            "fraction_within_tolerance": float(np.mean(spread <= tolerance)),
            "size_for_median_within_tolerance": (max(1, math.ceil(size * (median / tolerance) ** 2))
                                                 if math.isfinite(median) else None)}


def _values(values, caller: str) -> np.ndarray:
    """The values as a 1D array of at least two finite, non-negative numbers, or a ValueError naming the caller."""
    v = np.asarray(values, dtype=float)
    if v.ndim != 1 or len(v) < 2:
        raise ValueError(f"{caller}: needs at least two values, got {v.size}")
    if not np.all(np.isfinite(v)) or np.any(v < 0):
        raise ValueError(f"{caller}: values must be finite and not negative (volumes, depths)")
    return v


def _auxiliary(auxiliary, n: int, caller: str) -> np.ndarray:
    """The auxiliary values as an array of n finite positive numbers, or a ValueError naming the caller."""
    x = np.asarray(auxiliary, dtype=float)
    if x.shape != (n,):
        raise ValueError(f"{caller}: auxiliary has {x.size} values for {n} values")
    if not np.all(np.isfinite(x)) or np.any(x <= 0):
        raise ValueError(f"{caller}: auxiliary values must be finite and positive (particle masses)")
    return x


def ratio_estimate(values, auxiliary, auxiliary_mean: float) -> dict:
    """The population mean of ``values`` estimated through a second quantity of each member whose
    population mean is known: (sum of values / sum of auxiliary) times ``auxiliary_mean`` (the
    ratio estimator, Cochran, Sampling Techniques, ch. 6).  Where a value grows in proportion to
    the auxiliary one (a crater's volume with its particle's mass), it takes out what the
    sample's own auxiliary mean says about its luck of the draw: a sample that drew heavy
    particles no longer reads as one of deep craters.  Its standard error is the large-sample
    one, from the residuals about the ratio, sqrt(sum (v - R x)^2 / (n (n - 1))); with values in
    exact proportion it is zero."""
    v = _values(values, "ratio_estimate")
    x = _auxiliary(auxiliary, len(v), "ratio_estimate")
    if not (math.isfinite(auxiliary_mean) and auxiliary_mean > 0):
        raise ValueError(f"ratio_estimate: auxiliary_mean = {auxiliary_mean}, must be finite and positive")
    n = len(v)
    ratio = float(v.sum() / x.sum())
    mean = ratio * auxiliary_mean
    se = math.sqrt(float(np.sum((v - ratio * x) ** 2)) / (n * (n - 1.0)))
    return {"mean": mean, "ratio": ratio, "n": n, "se_percent": 100.0 * se / mean if mean > 0 else None,
            "auxiliary_sample_mean": float(x.mean()), "auxiliary_mean": float(auxiliary_mean)}


def means_differ_p(means, sds, sizes) -> float | None:
    """P-value of Welch's one-way ANOVA: how likely means at least this far apart would be if the
    samples came from one population, their variances allowed to differ (crater volumes of two
    samples need not spread alike).  From each sample's mean, standard deviation and size, so it
    works on records without their members; for two samples it is Welch's t-test.  None where it
    is undefined (fewer than two samples, a sample under two members, or a zero spread)."""
    m, s, n = (np.asarray(x, dtype=float) for x in (means, sds, sizes))
    k = len(m)
    if k < 2 or len(s) != k or len(n) != k or np.any(n < 2) or np.any(s <= 0):
        return None
    from scipy.stats import f as f_dist

    w = n / s ** 2
    mean_w = float(np.sum(w * m) / np.sum(w))
    between = float(np.sum(w * (m - mean_w) ** 2)) / (k - 1)
    lam = float(np.sum((1.0 - w / np.sum(w)) ** 2 / (n - 1)))
    statistic = between / (1.0 + 2.0 * (k - 2) / (k ** 2 - 1) * lam)
    df2 = (k ** 2 - 1) / (3.0 * lam)
    return float(f_dist.sf(statistic, k - 1, df2))


def pooled_mean(means, sds, sizes) -> dict | None:
    """Mean, sd and standard error (percent of the mean) of the samples taken together, from each
    sample's mean, standard deviation (ddof 1) and size: what all their members give as one
    sample, the best estimate once the samples are judged draws of one population.  None
    without a member."""
    m, s, n = (np.asarray(x, dtype=float) for x in (means, sds, sizes))
    total = float(np.sum(n))
    if len(m) == 0 or total < 1:
        return None
    mean = float(np.sum(n * m) / total)
    # within-sample sums of squares plus the spread of the sample means about the pooled mean
    squares = float(np.sum((n - 1.0) * s ** 2) + np.sum(n * (m - mean) ** 2))
    sd = math.sqrt(squares / (total - 1.0)) if total > 1 else 0.0
    se = 100.0 * sd / math.sqrt(total) / mean if mean > 0 else None
    return {"mean": mean, "sd": sd, "n": int(total), "se_percent": se}
