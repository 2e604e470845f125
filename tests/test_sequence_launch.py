"""Where the members of a 2D launch group start (spec.sequence): one by one as before, together
each clear of those before it, and a group time too short for the last to arrive refused."""

import math

import numpy as np
import pytest
from pydantic import ValidationError

from erosim.spec.rhomboid import RhomboidImpact
from erosim.spec.sequence import SequenceImpacts


def _single(alpha=30.0):
    return RhomboidImpact(speed_mps=45.0, alpha_deg=alpha, theta_deg=10.0, spacing_m=60e-6)


def _starts(spec):
    out = []
    for line in spec.erodent_file().splitlines():
        if line.strip().startswith("position"):
            out.append([float(v) for v in line.split()[1:3]])
    return np.array(out)


def test_single_erodent_groups_start_at_their_places():
    spec = SequenceImpacts(single=_single(), n_erodents=5, group_size=1, impact_width_m=3e-3, seed=7)
    assert not spec.setbacks_m().any()
    # the lowest vertex gap() above the surface: the square's half diagonal projected, at theta 10
    low = 0.5 * spec.single.long_diagonal_m * abs(math.sin(math.radians(10.0 - 90.0)))
    assert _starts(spec)[:, 1] == pytest.approx(low + spec.gap(), rel=1e-12)


@pytest.mark.parametrize("alpha", [90.0, 30.0])
def test_members_launched_together_start_clear_of_each_other(alpha):
    """Three 4.75 mm squares at once over a 3 mm impact width would start inside each other: each
    later member goes back along the flight path until its bounding circle (radius h / 2)
    clears the earlier members' by one spacing, and no further (0.1 um nearer and one would
    not); they still fly onto their impact points, and the automatic group time covers the
    longest setback."""
    spec = SequenceImpacts(single=_single(alpha), n_erodents=6, group_size=3, impact_width_m=3e-3, seed=7)
    starts, back = _starts(spec), spec.setbacks_m()
    h, dx = spec.single.long_diagonal_m, spec.single.spacing_m
    u = np.array([math.cos(math.radians(alpha)), -math.sin(math.radians(alpha))])
    for group in ([0, 1, 2], [3, 4, 5]):
        assert back[group[0]] == 0.0
        for j in group[1:]:
            assert back[j] > 0.0
            gaps = [np.linalg.norm(starts[j] - starts[i]) - h for i in group if i < j]
            assert min(gaps) >= dx * (1 - 1e-9)
            nearer = starts[j] + 0.1e-6 * u
            assert min(np.linalg.norm(nearer - starts[i]) - h for i in group if i < j) < dx
    # each start is its place (the one-by-one start) moved back along u
    alone = _starts(SequenceImpacts(single=_single(alpha), n_erodents=6, group_size=1, impact_width_m=3e-3, seed=7))
    assert starts == pytest.approx(alone - back[:, None] * u, abs=1e-12)
    vn = spec.single.speed_mps * math.sin(math.radians(alpha))
    assert spec.group_time() == pytest.approx(2 * (spec.gap() + h) / vn + back.max() / spec.single.speed_mps)


def test_a_group_time_too_short_for_the_last_member_is_refused():
    with pytest.raises(ValidationError, match=r"sequence.group_time_us = 30 us\): erodent \d+ only reaches the target after 1\d\d\.?\d* us"):
        SequenceImpacts(single=_single(90.0), n_erodents=6, group_size=2, impact_width_m=3e-3, seed=7,
                        group_time_s=30e-6)
    SequenceImpacts(single=_single(90.0), n_erodents=6, group_size=2, impact_width_m=3e-3, seed=7,
                    group_time_s=150e-6)
