"""`erosim.analysis.sampling`: the uncertainty of a sample's means, on values whose spread is known
by hand."""

import math

import numpy as np
import pytest

from erosim.analysis.sampling import (means_differ_p, pooled_mean, ratio_estimate, spread_of_sample_means,
                                     standard_error_percent)

# Half zeros, half twos: mean 1, population sd 1.  A mean of 400 such members has a standard
# error of 1 / sqrt(400) = 0.05.
HALVES = [0.0, 2.0] * 200


def _median_range_of_normals(n: int) -> float:
    """Median of the range of n standard normal draws (the spread of n means, in standard errors),
    from the range's distribution P(R <= r) = n * int phi(x) (Phi(x + r) - Phi(x))^(n - 1) dx."""
    from scipy import integrate, optimize, stats

    def cdf(r):
        return n * integrate.quad(lambda x: stats.norm.pdf(x) * (stats.norm.cdf(x + r) - stats.norm.cdf(x)) ** (n - 1),
                                  -np.inf, np.inf)[0]
    return optimize.brentq(lambda r: cdf(r) - 0.5, 0.1, 10.0)


def test_standard_error_is_sd_over_root_n_of_the_mean():
    # sd with ddof 1 over 400 values of 0 and 2: sqrt(400 / 399)
    assert standard_error_percent(HALVES) == pytest.approx(100 * math.sqrt(400 / 399) / 20, rel=1e-12)
    assert standard_error_percent([3.0, 3.0, 3.0]) == 0.0
    assert standard_error_percent([1.0]) is None and standard_error_percent([0.0, 0.0]) is None


def test_three_means_spread_as_the_range_of_three_normals():
    """Three means of 400 halves each fall apart by the median range of three normals, 1.588
    standard errors (0.0794), to first order in the standard error (the second-order term is
    0.05 of it); the 20 000 bootstrap draws fix the median to about 1 %."""
    s = spread_of_sample_means(HALVES, samples=3, tolerance=0.05)
    assert s["size"] == 400 and s["samples"] == 3 and s["seed"] == 0
    assert s["median_spread_percent"] == pytest.approx(100 * _median_range_of_normals(3) * 0.05, rel=0.06)
    # the spread falls as one over the root of the size: half the median spread asks for four times
    # the members
    half = spread_of_sample_means(HALVES, tolerance=s["median_spread_percent"] / 200)
    assert half["size_for_median_within_tolerance"] == pytest.approx(4 * 400, rel=0.01)
    # a tolerance at the median spread holds in half the draws
    at_median = spread_of_sample_means(HALVES, tolerance=s["median_spread_percent"] / 100)
    assert at_median["fraction_within_tolerance"] == pytest.approx(0.5, abs=0.01)


def test_equal_values_have_no_spread_and_draws_repeat_with_the_seed():
    s = spread_of_sample_means([7.0] * 10)
    assert s["median_spread_percent"] == 0.0 and s["fraction_within_tolerance"] == 1.0
    assert s["size_for_median_within_tolerance"] == 1
    values = np.random.default_rng(3).lognormal(size=50)
    assert spread_of_sample_means(values, seed=4) == spread_of_sample_means(values, seed=4)
    assert spread_of_sample_means(values, seed=4) != spread_of_sample_means(values, seed=5)


def test_all_zero_draws_count_as_no_spread_and_a_zero_beside_a_mean_as_infinite():
    assert spread_of_sample_means([0.0, 0.0, 0.0])["median_spread_percent"] == 0.0
    # single-member samples of a thousand values, one not zero: now and then a draw holds it beside
    # zero means (an infinite spread), so not every draw is within the tolerance
    s = spread_of_sample_means([0.0] * 999 + [1.0], size=1, trials=2000)
    assert s["median_spread_percent"] == 0.0 and s["fraction_within_tolerance"] < 1.0


@pytest.mark.parametrize("values, kwargs, expected", [
    ([1.0], {}, "at least two values"),
    ([1.0, -2.0], {}, "not negative"),
    ([1.0, float("nan")], {}, "finite"),
    ([1.0, 2.0], {"samples": 1}, "samples = 1, must be 2 or more"),
    ([1.0, 2.0], {"tolerance": 0.0}, "tolerance = 0.0, must be in (0, 1)"),
])
def test_bad_arguments_are_named(values, kwargs, expected):
    with pytest.raises(ValueError, match=expected.replace("(", r"\(").replace(")", r"\)")):
        spread_of_sample_means(values, **kwargs)


def test_two_means_differ_as_welchs_t_test_says():
    from scipy.stats import ttest_ind_from_stats

    expected = ttest_ind_from_stats(4741.0, 5160.0, 124, 3970.0, 4100.0, 47, equal_var=False).pvalue
    assert means_differ_p([4741.0, 3970.0], [5160.0, 4100.0], [124, 47]) == pytest.approx(expected, rel=1e-9)
    assert means_differ_p([5.0, 5.0, 5.0], [1.0, 2.0, 3.0], [10, 20, 30]) == pytest.approx(1.0)


def test_samples_of_one_population_are_told_apart_at_the_stated_rate():
    """Three samples of unequal size and spread from normal populations of one mean: P < 0.05 in
    5 % of 4000 draws (binomial sd 0.34 %; allowed 1.5 %, 4.4 sd)."""
    rng = np.random.default_rng(7)
    sizes, sds = (12, 30, 124), (1.0, 3.0, 2.0)
    hits = 0
    for _ in range(4000):
        draws = [rng.normal(10.0, s, n) for s, n in zip(sds, sizes)]
        p = means_differ_p([d.mean() for d in draws], [d.std(ddof=1) for d in draws], sizes)
        hits += p < 0.05
    assert hits / 4000 == pytest.approx(0.05, abs=0.015)


def test_means_differ_is_undefined_without_two_spread_samples():
    assert means_differ_p([1.0], [1.0], [10]) is None
    assert means_differ_p([1.0, 2.0], [1.0, 0.0], [10, 10]) is None
    assert means_differ_p([1.0, 2.0], [1.0, 1.0], [10, 1]) is None


def test_the_pooled_mean_is_that_of_all_members_taken_together():
    """Samples [1, 3], [2, 4, 6] and [10]: together 26 / 6 over six members, the sd and standard
    error of the six values; a sample of one member has no sd of its own (0 given)."""
    samples = [[1.0, 3.0], [2.0, 4.0, 6.0], [10.0]]
    together = np.concatenate(samples)
    p = pooled_mean([np.mean(x) for x in samples], [np.std(x, ddof=1) if len(x) > 1 else 0.0 for x in samples],
                    [len(x) for x in samples])
    assert p["mean"] == pytest.approx(26.0 / 6.0) and p["n"] == 6
    assert p["sd"] == pytest.approx(np.std(together, ddof=1))
    assert p["se_percent"] == pytest.approx(100.0 * np.std(together, ddof=1) / math.sqrt(6) / (26.0 / 6.0))
    assert pooled_mean([], [], []) is None


def test_the_ratio_estimate_by_hand():
    """Values 2, 4, 9 against auxiliary 1, 2, 3 of known mean 2.5: ratio 15 / 6 = 2.5, estimate
    6.25; residuals -0.5, -1, 1.5 (squares 3.5), se sqrt(3.5 / (3 x 2)) = 0.764, 12.2 % of 6.25."""
    r = ratio_estimate([2.0, 4.0, 9.0], [1.0, 2.0, 3.0], 2.5)
    assert r["ratio"] == pytest.approx(2.5) and r["mean"] == pytest.approx(6.25) and r["n"] == 3
    assert r["se_percent"] == pytest.approx(100 * math.sqrt(3.5 / 6.0) / 6.25, rel=1e-12)
    assert r["auxiliary_sample_mean"] == pytest.approx(2.0) and r["auxiliary_mean"] == 2.5


def test_values_in_proportion_to_the_auxiliary_leave_the_ratio_estimate_no_spread():
    """Volumes of exactly three times the mass: every sample's ratio estimate is three times the
    known mean, however its masses fell, while the plain means spread with the masses drawn."""
    masses = np.random.default_rng(2).lognormal(0.0, 0.6, 60)
    r = ratio_estimate(3.0 * masses, masses, 1.2)
    assert r["mean"] == pytest.approx(3.6, rel=1e-12) and r["se_percent"] == pytest.approx(0.0, abs=1e-9)
    ratio = spread_of_sample_means(3.0 * masses, auxiliary=masses)
    plain = spread_of_sample_means(3.0 * masses)
    assert ratio["estimate"] == "ratio" and plain["estimate"] == "mean"
    assert ratio["median_spread_percent"] == pytest.approx(0.0, abs=1e-9) and ratio["fraction_within_tolerance"] == 1.0
    assert plain["median_spread_percent"] > 5.0


def test_the_ratio_estimates_standard_error_is_the_spread_of_its_estimates():
    """Masses lognormal (sigma 0.6, mean exp(0.18)), values the mass times 1 + 0.3 N(0, 1): over
    3000 samples of 124, the estimates centre on the true mean exp(0.18) within 3 of their
    standard errors, their sd is the mean of the formula's standard error within 8 % (the
    formula is first order in 1/n; the sd of 3000 draws is known to 1.3 %), and it is about half
    the sd of the plain means (residual variance 0.09 E[x^2] against the values' 0.57 mu^2)."""
    rng = np.random.default_rng(11)
    truth = math.exp(0.18)
    estimates, ses, plain = [], [], []
    for _ in range(3000):
        x = rng.lognormal(0.0, 0.6, 124)
        # |.| for the one draw in 2500 below zero, which moves the mean by about 1e-5
        v = np.abs(x * (1.0 + 0.3 * rng.standard_normal(124)))
        r = ratio_estimate(v, x, truth)
        estimates.append(r["mean"])
        ses.append(r["se_percent"] * r["mean"] / 100.0)
        plain.append(v.mean())
    sd = np.std(estimates, ddof=1)
    assert np.mean(estimates) == pytest.approx(truth, abs=3 * sd / math.sqrt(3000))
    assert sd == pytest.approx(np.mean(ses), rel=0.08)
    assert sd < 0.6 * np.std(plain, ddof=1)


@pytest.mark.parametrize("values, auxiliary, mean, expected", [
    ([1.0, 2.0], [1.0], 1.0, "auxiliary has 1 values for 2 values"),
    ([1.0, 2.0], [1.0, 0.0], 1.0, "auxiliary values must be finite and positive"),
    ([1.0, 2.0], [1.0, float("nan")], 1.0, "auxiliary values must be finite and positive"),
    ([1.0, 2.0], [1.0, 2.0], 0.0, "auxiliary_mean = 0.0, must be finite and positive"),
    ([1.0], [1.0], 1.0, "needs at least two values"),
    ([1.0, -1.0], [1.0, 1.0], 1.0, "not negative"),
])
def test_bad_ratio_arguments_are_named(values, auxiliary, mean, expected):
    with pytest.raises(ValueError, match=expected):
        ratio_estimate(values, auxiliary, mean)
    if len(values) == len(auxiliary) and mean > 0 and len(values) > 1 and min(values) >= 0:
        with pytest.raises(ValueError, match=expected):
            spread_of_sample_means(values, auxiliary=auxiliary)
