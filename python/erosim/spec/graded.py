"""The fine band of a graded target (coarse_factor 2): its depth, shared by the 2D rhomboid
and the isolated 3D scenes (docs/scenes.md, graded targets)."""

from __future__ import annotations

import math

# a band of at least four coarse spacings, so that the removal's anchors (the band's two lowest
# rows) sit several fine rows below anything a crater disturbs
MIN_BAND_COARSE_SPACINGS = 4
# below the band, at least the held base's two coarse rows; an absorbing boundary's coarse part
# must span more than two layers (fix sph/solid/absorbing), so three
HELD_ROWS_BELOW = 2
ABSORBING_ROWS_BELOW = 3


def fine_band_depth(scales: float, crater_scale: float, coarse_spacing: float, target_depth: float,
                    depth_setting: str = "target_depth_m", rows_below: int = HELD_ROWS_BELOW) -> float:
    """Depth of the fine band: ``scales`` crater scales in whole coarse spacings, at least four of
    them, leaving at least ``rows_below`` coarse spacings of the target's depth below it; else a
    ValueError naming the band and the target's depth (and ``depth_setting``, the setting that
    deepens the target)."""
    fine = coarse_spacing * max(MIN_BAND_COARSE_SPACINGS, math.ceil(scales * crater_scale / coarse_spacing - 1e-9))
    if fine > target_depth - rows_below * coarse_spacing + 1e-12:
        raise ValueError(f"fine_depth_scales = {scales}: a fine band {fine:.6g} m deep leaves less than "
                         f"{rows_below} coarse spacings of the target's depth {target_depth:.6g} m; make it "
                         f"smaller or the target deeper ({depth_setting})")
    return fine


def check_band_needs_grading(fine_depth_scales: float, default: float, coarse_factor: int) -> None:
    """A band depth other than the default is a setting of a graded target only."""
    if fine_depth_scales != default and coarse_factor == 1:
        raise ValueError(f"fine_depth_scales = {fine_depth_scales} applies to a graded target only (coarse_factor 2)")


class GradedTarget:
    """What a spec with the fields ``coarse_factor`` and ``spacing_m`` knows of its grading."""

    @property
    def graded(self) -> bool:
        """A graded target: the fine band at the surface, coarser particles below it."""
        return self.coarse_factor != 1

    @property
    def coarse_spacing_m(self) -> float:
        return self.coarse_factor * self.spacing_m
