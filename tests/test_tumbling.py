"""Tumbling sense from an erodent trajectory (analysis.tumbling), on hand-made histories whose
angular impulse can be read off: the spin ramps linearly while a constant force loads the body."""

import numpy as np
import pytest

from erosim.analysis.tumbling import contact_episodes, tumbling

T = np.linspace(0.0, 10e-6, 1001)          # 10 us in 10 ns steps
HALF = 2e-3


def _ramp(t0, t1, w0, w1):
    """Spin going linearly from w0 at t0 to w1 at t1, held before and after."""
    return np.interp(T, [t0, t1], [w0, w1])


def _loaded(t0, t1, force=1e5):
    return np.where((T >= t0) & (T <= t1), force, 0.0)


def test_a_backward_cut_then_a_trailing_vertex_strike_is_backward():
    # cut 1-5 us spins the body up to +1000 rad/s; free flight; a strike at 6-7 us reverses it to -500
    spin = np.where(T < 6e-6, _ramp(1e-6, 5e-6, 0.0, 1000.0), _ramp(6e-6, 7e-6, 1000.0, -500.0))
    force = _loaded(1e-6, 5e-6) + _loaded(6e-6, 7e-6)
    r = tumbling(T, spin, force, velocity_x0=10.0, speed=40.0, half_size=HALF)
    assert r["tumbling"] == "backward" and r["rebound_tumbling"] == "forward"
    assert r["contact_episodes"] == 2
    assert r["primary_spin_change_rad_per_s"] == pytest.approx(1000.0, rel=1e-9)
    assert r["primary_contact_s"] == pytest.approx([1e-6, 5e-6], abs=1e-12)
    # angle turned while loaded: 0.5 * 1000 * 4 us in the cut + (1000 - 500) / 2 * 1 us in the strike
    assert r["rotation_deg"] == pytest.approx(np.degrees(2e-3 + 0.25e-3), rel=0.01)


def test_a_backward_turn_reversed_within_one_contact_is_forward():
    # the row 6 history: up to +1000 rad/s by 3 us, then the front wall spins it to -200 by 6 us;
    # the angle turned while loaded is backward, the net angular impulse forward
    spin = np.where(T < 3e-6, _ramp(1e-6, 3e-6, 0.0, 1000.0), _ramp(3e-6, 6e-6, 1000.0, -200.0))
    r = tumbling(T, spin, _loaded(1e-6, 6e-6), velocity_x0=10.0, speed=40.0, half_size=HALF)
    assert r["rotation_deg"] > 0.0
    assert r["tumbling"] == "forward" and r["primary_spin_change_rad_per_s"] == pytest.approx(-200.0, rel=1e-9)


def test_a_dip_in_the_force_does_not_end_the_contact():
    # row 6 at 40 um: the force dips below 2 % of its peak at 5 us and the front wall, springing
    # back with 5 % of the peak (1 % of the impulse), goes on spinning the body forward
    spin = np.where(T < 3e-6, _ramp(1e-6, 3e-6, 0.0, 1000.0), _ramp(3e-6, 6e-6, 1000.0, -300.0))
    force = _loaded(1e-6, 5e-6) + _loaded(5.2e-6, 6e-6, force=5e3) + _loaded(5.01e-6, 5.19e-6, force=1e3)
    r = tumbling(T, spin, force, velocity_x0=10.0, speed=40.0, half_size=HALF)
    assert r["contact_episodes"] == 1 and r["primary_contact_s"] == pytest.approx([1e-6, 6e-6], abs=1e-12)
    assert r["tumbling"] == "forward" and r["primary_spin_change_rad_per_s"] == pytest.approx(-300.0, rel=1e-9)


def test_a_chip_carried_between_cut_and_strike_does_not_join_them():
    # row 8 at 20 um: one chip particle pushes with 1 % of the peak from the end of the cut until
    # the trailing vertex strikes
    spin = np.where(T < 6e-6, _ramp(1e-6, 5e-6, 0.0, 1000.0), _ramp(6e-6, 7e-6, 1000.0, -500.0))
    force = _loaded(1e-6, 5e-6) + _loaded(5.01e-6, 5.99e-6, force=1e3) + _loaded(6e-6, 7e-6)
    r = tumbling(T, spin, force, velocity_x0=10.0, speed=40.0, half_size=HALF)
    assert r["contact_episodes"] == 2 and r["tumbling"] == "backward"
    assert r["primary_spin_change_rad_per_s"] == pytest.approx(1000.0, rel=1e-9)


def test_travel_along_minus_x_swaps_the_sense():
    spin = _ramp(1e-6, 5e-6, 0.0, 1000.0)
    r = tumbling(T, spin, _loaded(1e-6, 5e-6), velocity_x0=-10.0, speed=40.0, half_size=HALF)
    assert r["tumbling"] == "forward" and r["primary_spin_change_rad_per_s"] == pytest.approx(-1000.0)


def test_debris_pushing_below_two_percent_of_the_peak_does_not_count():
    # after release a carried fragment pushes with 1 % of the peak while the body spins forward
    spin = np.where(T < 6e-6, _ramp(1e-6, 5e-6, 0.0, 1000.0), _ramp(6e-6, 9e-6, 1000.0, -5000.0))
    force = _loaded(1e-6, 5e-6) + _loaded(6e-6, 9e-6, force=1e3)
    r = tumbling(T, spin, force, velocity_x0=10.0, speed=40.0, half_size=HALF)
    assert r["contact_episodes"] == 1 and r["tumbling"] == "backward"
    assert r["rotation_deg"] == pytest.approx(np.degrees(2e-3), rel=0.01)


def test_a_touch_with_under_five_percent_of_the_impulse_is_contact_noise():
    # a lattice particle touched and released at 0.5 us (0.1 us, 2.5 % of the impulse), then the impact
    spin = _ramp(1e-6, 5e-6, 0.0, -800.0)
    force = _loaded(0.5e-6, 0.6e-6) + _loaded(1e-6, 5e-6)
    episodes = contact_episodes(T, force)
    assert len(episodes) == 2 and episodes[0]["impulse"] / sum(e["impulse"] for e in episodes) < 0.05
    r = tumbling(T, spin, force, velocity_x0=10.0, speed=40.0, half_size=HALF)
    assert r["contact_episodes"] == 1 and r["tumbling"] == "forward"
    assert r["primary_spin_change_rad_per_s"] == pytest.approx(-800.0)


def test_a_symmetric_impact_does_not_tumble():
    # 1e-3 rad/s swings a 4 mm body's vertex at 4 um/s, far below 1e-3 of 40 m/s
    spin = _ramp(1e-6, 5e-6, 0.0, 1e-3)
    r = tumbling(T, spin, _loaded(1e-6, 5e-6), velocity_x0=0.0, speed=40.0, half_size=HALF)
    assert r["tumbling"] == "none" and r["rebound_tumbling"] == "none"


def test_no_contact_is_no_tumbling():
    r = tumbling(T, np.zeros_like(T), np.zeros_like(T), velocity_x0=10.0, speed=40.0, half_size=HALF)
    assert r["tumbling"] == "none" and r["contact_episodes"] == 0 and r["primary_contact_s"] is None


def test_unequal_series_are_refused():
    with pytest.raises(ValueError, match="equal-length"):
        tumbling(T, T[:-1], T, 1.0, 1.0, 1.0)
