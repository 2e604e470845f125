"""The plastic strain rate statistics (erosim.analysis.rate_field) on hand-built frames whose
answers can be worked out by hand."""

import math

import numpy as np
import pytest

from erosim.analysis.rate_field import flowing, rate_field, trapezoid_weights, weighted_percentile
from erosim.models.flow import cowper_symonds_factor, johnson_cook_factor

CS = {"cowper_symonds": lambda r: cowper_symonds_factor(r, D=6500.0, P=4.0)}


def test_trapezoid_weights_by_hand():
    # intervals 1 and 2: each end frame takes half of its interval, the middle one half of both
    assert trapezoid_weights([0.0, 1.0, 3.0]) == pytest.approx([0.5, 1.5, 1.0])


def test_the_laws_by_hand():
    # (1e5 / 6500)^(1/4) = 15.3846^0.25 = 1.980485; 0.012 ln(1e5) = 0.138155
    assert cowper_symonds_factor(np.array([1e5]), 6500.0, 4.0)[0] == pytest.approx(2.980485, abs=1e-6)
    assert johnson_cook_factor(np.array([1e5]), 0.012, 1.0)[0] == pytest.approx(1.138155, abs=1e-6)
    # below the reference rate the JC term neither softens nor goes negative
    assert johnson_cook_factor(np.array([0.1, 0.0]), 0.012, 1.0) == pytest.approx([1.0, 1.0])


def test_a_uniform_field_gives_its_rate_everywhere_and_samples_all_the_strain():
    # 4 particles at 2e4 1/s for 5 us: each accrues 0.1, so 0.4 in all
    times = np.linspace(0.0, 5e-6, 6)
    rates = [np.full(4, 2e4) for _ in times]
    field = rate_field(times, rates, np.zeros(4), np.full(4, 0.1), CS)
    assert field.strain_sampled == pytest.approx(0.4)
    assert field.sampling_ratio == pytest.approx(1.0)
    for value in field.rate_percentiles.values():
        assert value == pytest.approx(2e4)
    # 1 + (2e4 / 6500)^0.25 = 1 + 3.07692^0.25 = 2.324430
    assert field.factors["cowper_symonds"] == pytest.approx(2.324430, abs=1e-6)


def test_the_fast_particle_dominates_as_its_strain_does():
    # one particle at 1e3 1/s, one at 1e5 1/s for the same time: the second accrues 100 times the
    # strain, so it holds 100/101 of the weight: the median is its rate, the mean factor
    # (1 * 1.626284 + 100 * 2.980485) / 101 = 2.967078
    times = [0.0, 1e-6, 2e-6]
    rates = [np.array([1e3, 1e5])] * 3
    field = rate_field(times, rates, np.zeros(2), np.array([2e-3, 0.2]), CS)
    assert field.rate_percentiles["p50"] == pytest.approx(1e5)
    assert field.factors["cowper_symonds"] == pytest.approx(2.967078, abs=1e-6)


def test_weighted_percentile_interpolates_between_equal_weights():
    # equal weights on 1, 2, 3, 4: the midpoints of their weight intervals are 1/8, 3/8, 5/8, 7/8
    values, weights = np.array([4.0, 1.0, 3.0, 2.0]), np.ones(4)
    assert weighted_percentile(values, weights, 50) == pytest.approx(2.5)
    assert weighted_percentile(values, weights, 12.5) == pytest.approx(1.0)


def test_frames_that_miss_the_loading_show_in_the_sampling_ratio():
    # the frames see no plastic flow, but 0.05 of strain was accrued between them
    times = [0.0, 1e-6]
    field = rate_field(times, [np.zeros(3), np.zeros(3)], np.zeros(3), np.array([0.05, 0.0, 0.0]), CS)
    assert field.sampling_ratio == 0.0
    assert math.isnan(field.rate_percentiles["p50"]) and math.isnan(field.factors["cowper_symonds"])


def test_frames_kept_as_their_flowing_rates_give_the_same_field():
    # 2 of 5 particles flow in the first frame, 1 in the second: dropping the three and four at
    # rest (no weight) changes nothing, and each frame keeps only what flows
    times = [0.0, 1e-6]
    full = [np.array([0.0, 3e4, 0.0, 1e5, 0.0]), np.array([0.0, 0.0, 0.0, 2e5, 0.0])]
    kept = [flowing(x) for x in full]
    assert [len(x) for x in kept] == [2, 1]
    a = rate_field(times, full, np.zeros(5), np.zeros(5), CS)
    b = rate_field(times, kept, np.zeros(5), np.zeros(5), CS)
    assert a == b
    # weights 0.5e-6 * (3e4, 1e5, 2e5) = (0.015, 0.05, 0.1): 0.165 sampled
    assert b.strain_sampled == pytest.approx(0.165)


def test_a_nan_rate_is_refused_not_dropped_as_not_flowing():
    with pytest.raises(ValueError, match="in frame 3 is not finite"):
        flowing(np.array([1e4, np.nan, 0.0]), "frame 3")


@pytest.mark.parametrize("times, rates, message", [
    ([0.0], [np.zeros(2)], "at least two frames"),
    ([0.0, 0.0], [np.zeros(2)] * 2, "must increase"),
    ([0.0, 1.0], [np.zeros(2)], "2 frame times but 1 rate frames"),
    ([0.0, 1.0], [np.zeros(2), np.array([1.0, np.nan])], "not finite"),
])
def test_bad_frames_are_refused_with_the_reason(times, rates, message):
    with pytest.raises(ValueError, match=message):
        rate_field(times, rates, np.zeros(2), np.zeros(2), CS)


def test_a_run_without_rate_frames_is_refused_with_the_reason(tmp_path):
    """A run made before the templates dumped d_sph_epdot: its frames have no rate column."""
    from erosim.workflow.rate_field import analyze_rate_field

    (tmp_path / "scene.json").write_text('{"kind": "rhomboid_2d", "target_material": "al6061_t6"}')
    for step in (0, 100):
        (tmp_path / f"target.{step}.dump").write_text(
            f"ITEM: TIMESTEP\n{step}\nITEM: NUMBER OF ATOMS\n1\nITEM: BOX BOUNDS ff ff pp\n0 1\n0 1\n-0.5 0.5\n"
            "ITEM: ATOMS id type x y d_sph_ep\n1 1 0.5 0.5 0\n")
    with pytest.raises(FileNotFoundError, match="found 0.*made before the templates dumped it"):
        analyze_rate_field(tmp_path)


def test_the_rate_field_of_a_sequence_is_refused_before_anything_is_measured(tmp_path, capsys):
    from erosim.cli import main as cli

    (tmp_path / "scene.json").write_text('{"kind": "sequence_2d"}')
    assert cli(["analyze", str(tmp_path), "--rate-field"]) != 0
    assert "--rate-field is for single impacts" in capsys.readouterr().err
    assert not (tmp_path / "analysis.json").exists()
