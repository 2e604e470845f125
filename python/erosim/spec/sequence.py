"""A sequence of rhomboid impacts on one 2D target, launched in groups (overlapping impacts)."""

from __future__ import annotations

import math

import numpy as np
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator

from .rhomboid import RhomboidImpact
from .setback import sphere_setback


class SequenceImpacts(BaseModel):
    """n_erodents identical rhomboids at random points of an impact width, group_size at a time.
    activation "after_previous": a group is activated when every erodent before it has struck
    and left (out of contact, rising, lowest vertex above the start height gap(); fix erodent
    activate after_previous, leave_height); a group waits at most group_time_s for its first
    member and then runs at most group_time_s.  "clock": group g is activated at
    (g - 1) * group_time_s whether or not the one before has left (the runs before
    after_previous existed).  The members of a group are
    activated together; each after the first starts further back along the common flight path,
    by the least distance at which its bounding circle (half the long diagonal about the
    centroid) clears those of the members before it by one spacing, so that no two start inside
    each other (fix erodent's contact between erodents would fling them apart at the first
    step)."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    single: RhomboidImpact                       # erodent, target material, physics, spacing
    n_erodents: int = Field(ge=1, le=10000)
    group_size: int = Field(1, ge=1, le=1000)
    impact_width_m: float = Field(gt=0.0, le=0.1)
    seed: int = Field(ge=0)
    group_time_s: float | None = Field(None, gt=0.0, le=1.0)
    start_gap_m: float | None = Field(None, gt=0.0, le=0.1)
    random_orientation: bool = Field(False, description="each erodent's diagonal uniformly random in [-90, 90) deg")
    activation: Literal["after_previous", "clock"] = Field(
        "after_previous", description="after_previous: a group when the erodents before have left; clock: group g "
                                      "at (g - 1) * group_time_s")

    @model_validator(mode="after")
    def _members_arrive_within_the_group_time(self):
        if self.group_time_s and self.group_size > 1:
            back = self.setbacks_m()
            k = int(np.argmax(back))
            vn = self.single.speed_mps * math.sin(math.radians(self.single.alpha_deg))
            arrival = self.gap() / vn + back[k] / self.single.speed_mps
            if self.group_time_s <= arrival:
                raise ValueError(f"the group time (sequence.group_time_us = {1e6 * self.group_time_s:g} us): erodent "
                                 f"{k + 1} only reaches the target after {1e6 * arrival:.4g} us (it starts "
                                 f"{1e3 * back[k]:.4g} mm back along its path, clear of the members of its group before "
                                 f"it); give a longer group time (its contact lasts tens of us more), leave it out for "
                                 f"the automatic one, or a smaller group_size")
        return self

    @property
    def n_groups(self) -> int:
        return math.ceil(self.n_erodents / self.group_size)

    def gap(self) -> float:
        return self.start_gap_m or 4.0 * self.single.spacing_m

    def group_time(self) -> float:
        """Time to cover the start gap and about two erodent sizes at the normal speed, plus the
        longest setback of a group member at the speed: the clock's group interval, or under
        after_previous the wait and run limit of a group."""
        return self.group_time_s or self._automatic_group_time(self.setbacks_m())

    def _automatic_group_time(self, setbacks: np.ndarray) -> float:
        vn = self.single.speed_mps * math.sin(math.radians(self.single.alpha_deg))
        return 2.0 * (self.gap() + self.single.long_diagonal_m) / vn + float(setbacks.max()) / self.single.speed_mps

    def _flight_direction(self) -> np.ndarray:
        alpha = math.radians(self.single.alpha_deg)
        return np.array([math.cos(alpha), -math.sin(alpha)])

    def _draws(self) -> list[tuple[float, float]]:
        """Each erodent's impact point x and diagonal angle theta (deg), from the seed."""
        rng = np.random.default_rng(self.seed)
        out = []
        for _ in range(self.n_erodents):
            x_hit = rng.uniform(-0.5, 0.5) * self.impact_width_m
            # orientation drawn after the impact point, so fixed-orientation sequences keep their points
            out.append((x_hit, rng.uniform(-90.0, 90.0) if self.random_orientation else self.single.theta_deg))
        return out

    def _places_m(self, draws: list[tuple[float, float]]) -> np.ndarray:
        """Centroids one by one: the lowest vertex gap() above the surface on the way to the
        impact point."""
        s = self.single
        short = s.long_diagonal_m * math.tan(math.radians(90.0 - s.angularity_deg))
        alpha = math.radians(s.alpha_deg)
        places = []
        for x_hit, theta in draws:
            phi = math.radians(theta - 90.0)
            # lowest vertex below the centroid: the larger of the two half-diagonals' projections
            low = max(abs(0.5 * s.long_diagonal_m * math.sin(phi)), abs(0.5 * short * math.cos(phi)))
            places.append((x_hit - (self.gap() / math.tan(alpha) if s.alpha_deg < 90.0 else 0.0), low + self.gap()))
        return np.array(places)

    def setbacks_m(self, places: np.ndarray | None = None) -> np.ndarray:
        """How far back along the flight path each erodent starts beyond its place: the least
        s >= 0 past which its bounding circle clears those of the earlier members of its group
        (at their starts) by one spacing, |d - s u| >= 2 R + dx; zero for each group's first.
        places: _places_m(), if the caller has them already."""
        back = np.zeros(self.n_erodents)
        if self.group_size == 1:
            return back
        places = self._places_m(self._draws()) if places is None else places
        u = self._flight_direction()
        reach = self.single.long_diagonal_m + self.single.spacing_m      # two radii of h / 2, one spacing
        for j in range(self.n_erodents):
            for i in range(j - j % self.group_size, j):
                back[j] = max(back[j], sphere_setback(places[j] - (places[i] - back[i] * u), u, reach))
        return back

    def target_size(self) -> tuple[float, float]:
        width, depth = self.single.target_size()
        dx = self.single.spacing_m
        width = width + self.impact_width_m
        return 2.0 * dx * math.ceil(0.5 * width / dx - 1e-9), depth

    def erodent_file(self) -> str:
        """The fix erodent file: positions on the way to random impact points; activation after
        the previous group has left (the first group at 0), each group's later members with its
        first, or on the clock."""
        s = self.single
        alpha = math.radians(s.alpha_deg)
        vx, vy = s.speed_mps * math.cos(alpha), -s.speed_mps * math.sin(alpha)
        lines = [f"# erosim sequence: {self.n_erodents} erodents in groups of {self.group_size}, seed {self.seed}"
                 + (", random orientations" if self.random_orientation else "")]
        draws = self._draws()
        places = self._places_m(draws)
        back = self.setbacks_m(places)
        starts = places - back[:, None] * self._flight_direction()
        t_group = self.group_time_s or self._automatic_group_time(back)
        for j, ((_, theta), (x0, y0)) in enumerate(zip(draws, starts)):
            group = j // self.group_size
            phi = math.radians(theta - 90.0)
            x0, y0 = float(x0), float(y0)       # plain reprs in the file, not numpy's
            lines += [f"erodent {j + 1}", f"  # theta {theta!r} deg", f"  density {s.erodent_density!r}", f"  position {x0!r} {y0!r} 0.0",
                      f"  velocity {vx!r} {vy!r} 0.0",
                      f"  quaternion {math.cos(0.5 * phi)!r} 0 0 {math.sin(0.5 * phi)!r}",
                      f"  activate {self._activation(j, group * t_group)}",
                      f"  shape rhomboid {s.angularity_deg!r} {s.long_diagonal_m!r} 1.0", "end"]
        return "\n".join(lines) + "\n"

    def _activation(self, j: int, clock_s: float) -> str:
        """Erodent j's (from 0) fix erodent activate word."""
        if self.activation == "clock" or j == 0:
            return repr(clock_s)
        return "with_previous" if j % self.group_size else "after_previous"

    def template_values(self, resume: int = 0) -> dict:
        values = self.single.template_values()
        for key in ("A", "H", "V", "ALPHA", "THETA", "TMAX", "RHO_E", "CHECKPOINT", "PART", "RESTART"):
            values.pop(key)
        width, depth = self.target_size()
        values.update({"LX": width, "LY": depth, "NGROUPS": self.n_groups, "TGROUP": self.group_time(),
                       "GSIZE": self.group_size, "NPART": self.n_erodents, "LEAVE": self.gap(),
                       "EARLY_END": int(self.activation == "after_previous"), "RESUME": int(resume), "E0REF": 0.0})
        return values
