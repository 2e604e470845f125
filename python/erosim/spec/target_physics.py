"""The target model's settings that every impact specification shares (SI units)."""

from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, ConfigDict, Field

# the SPH kernels pair sph/solid offers (docs/pair_sph_solid.md), both with support 2h
Kernel = Literal["wendland", "cubic"]
DEFAULT_KERNEL = "wendland"


class TargetPhysics(BaseModel):
    """Contact friction, rate model, thermal softening, damage, artificial viscosity, time step."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    friction: float = Field(0.1, ge=0.0, le=2.0)
    rate_model: Literal["cowper_symonds", "johnson_cook", "none"] = "cowper_symonds"
    thermal_softening: bool = True
    damage: bool = True
    viscosity_alpha: float = Field(1.0, ge=0.0, le=10.0)
    viscosity_beta: float = Field(2.0, ge=0.0, le=20.0)
    cfl: float = Field(0.3, gt=0.0, le=1.0)
