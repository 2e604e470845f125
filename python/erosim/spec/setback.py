"""How far back along a flight path one particle must start for its bounding sphere (circle in
2D) to clear another's: the launch-group setbacks of spec.sequence and spec.overlapping."""

from __future__ import annotations

import math

import numpy as np


def sphere_setback(offset: np.ndarray, direction: np.ndarray, reach: float) -> float:
    """Least s >= 0 with |offset - s' direction| >= reach for every s' >= s: the larger root of
    that quadratic in s, or 0 when the line misses the ball or passes it before s = 0.  offset:
    the centre behind less the centre ahead, before the move; direction: unit; reach: the sum of
    the two radii and the wanted gap."""
    du = float(offset @ direction)
    disc = du * du - float(offset @ offset) + reach * reach
    return max(0.0, du + math.sqrt(disc)) if disc > 0.0 else 0.0
