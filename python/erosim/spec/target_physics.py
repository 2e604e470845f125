"""The target model's settings that every impact specification shares (SI units)."""

from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, ConfigDict, Field

# the SPH kernels pair sph/solid offers (docs/pair_sph_solid.md), both with support 2h
Kernel = Literal["wendland", "cubic"]
DEFAULT_KERNEL = "wendland"
# how fix erodent measures a target particle's distance outside the erodent (docs/fix_erodent.md)
ContactSurface = Literal["exact", "planes"]
DEFAULT_CONTACT_SURFACE = "exact"


class TargetPhysics(BaseModel):
    """Contact friction and surface, rate model, thermal softening, damage, artificial viscosity, time step."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    friction: float = Field(0.1, ge=0.0, le=2.0)
    contact_surface: ContactSurface = Field(
        DEFAULT_CONTACT_SURFACE,
        description="fix erodent surface: exact (Euclidean distance to the erodent's faces, edges and corners) or "
                    "planes (the largest face-plane distance, the earlier rule: it reaches r_c / sin(a/2) beyond "
                    "an edge of angle a)")
    rate_model: Literal["cowper_symonds", "johnson_cook", "none"] = "cowper_symonds"
    thermal_softening: bool = True
    damage: bool = True
    viscosity_alpha: float = Field(1.0, ge=0.0, le=10.0)
    viscosity_beta: float = Field(2.0, ge=0.0, le=20.0)
    cfl: float = Field(0.3, gt=0.0, le=1.0)
