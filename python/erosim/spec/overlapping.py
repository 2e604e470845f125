"""Overlapping 3D impacts of sample particles on one target (scene kind sample_3d with
``sample.isolated = false``): the reference study's erosion-rate scene.

The particles land at points drawn uniformly over an impact area about the origin, in launch
groups (one dose-curve point and one restart per group).  Two launches (``launch``):

* ``one_by_one`` (default): each particle starts four spacings above its impact point and is
  activated when the one before has struck and left (fix erodent ``activate after_previous``).
  The particles (a few hundred um) are larger than the impact area (100 um in the reference
  scene), so no two are near the surface together and the dose does not depend on collisions
  between them.
* ``together``: the reference study's "three at a time".  The members of a group are activated
  together when every particle before has left (``after_previous``, then ``with_previous``);
  each member after the first starts further back along the common flight path, just far enough
  that its pieces clear those of the members before it by one spacing, so they arrive one behind
  the other and a rebounding particle can strike the next (fix erodent's contact
  between erodents).

A group ends when all its particles have left; it waits at most group_time for its first to be
activated and runs at most group_time from there, limits with generous allowances.  The target surface is z = 0, the particles fly along +x and down, as in
the isolated scene (spec.isolated), whose geometry each particle reuses.
"""

from __future__ import annotations

import math
from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

from .clearance import setback_to_clear
from .isolated import IsolatedImpact, Piece, check_lengths
from .target_physics import TargetPhysics


class SampleParticle(BaseModel):
    """One particle of the sample: its convex pieces (um, own frame) and orientation."""

    model_config = ConfigDict(frozen=True, extra="forbid")
    particle_id: int = Field(ge=0, le=10**9)
    pieces: list[Piece] = Field(min_length=1, max_length=64)
    orientation_quaternion: tuple[float, float, float, float] = (1.0, 0.0, 0.0, 0.0)
    speed_mps: float = Field(gt=0.0, le=1000.0)


class OverlappingImpacts(TargetPhysics):
    """The particles in launch order; SI units in the field names except particle geometry (um)."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    particles: list[SampleParticle] = Field(min_length=1, max_length=100000)
    erodent_density: float = Field(3800.0, gt=0.0, le=30000.0)
    alpha_deg: float = Field(90.0, gt=0.0, le=90.0, description="impact angle from the surface")
    target_material: str = Field("al6061_t6", pattern=r"^[A-Za-z0-9_]{1,64}$")
    spacing_m: float = Field(5e-6, gt=0.0, le=1e-3)
    group_size: int = Field(3, ge=1, le=1000)
    launch: Literal["one_by_one", "together"] = Field(
        "one_by_one", description="one_by_one: each particle when the one before has left; together: a group's "
                                  "particles at once, one behind the other, when the group before has left")
    impact_area_m: tuple[float, float] = Field(description="impact points uniform over this x by y area")
    seed: int = Field(ge=0, le=2**63 - 1)
    target_size_m: tuple[float, float, float] | None = Field(None, description="None: sized automatically")
    boundary: Literal["absorbing", "held"] = "absorbing"
    group_time_s: float | None = Field(None, gt=0.0, le=1.0)
    dump_every: int = Field(500, ge=1, le=10**9)
    energy_tolerance: float = Field(0.02, gt=0.0, lt=1.0, description="stop when the total energy drifts more")
    rest_fraction: float = Field(0.01, gt=0.0, lt=1.0,
                                 description="a particle in contact with less than this fraction of its launch kinetic "
                                             "energy for rest_time_s() is done (lodged): the next group may come")

    @field_validator("impact_area_m")
    @classmethod
    def _area(cls, a):
        return check_lengths(a, "impact_area_m", "two")

    @field_validator("target_size_m")
    @classmethod
    def _size(cls, s):
        return check_lengths(s, "target_size_m", "three")

    @model_validator(mode="after")
    def _impacts_inside_the_target(self):
        if self.target_size_m is not None:
            lx, ly, _ = self.target_size_m
            ax, ay = self.impact_area_m
            if ax > lx or ay > ly:
                raise ValueError(f"the impact area ({1e6 * ax:g} x {1e6 * ay:g} um) must fit on the target surface "
                                 f"({1e6 * lx:g} x {1e6 * ly:g} um)")
        return self

    # -- the particles ------------------------------------------------------------------------
    def single(self, k: int) -> IsolatedImpact:
        """Particle k as an isolated impact at the origin (its geometry, mass and launch).  Not
        cached: model_copy(update=...) would carry a cache of the old particles along."""
        p = self.particles[k]
        return IsolatedImpact(particle_id=p.particle_id, pieces=p.pieces, orientation_quaternion=p.orientation_quaternion,
                              erodent_density=self.erodent_density, speed_mps=p.speed_mps, alpha_deg=self.alpha_deg,
                              target_material=self.target_material, spacing_m=self.spacing_m,
                              boundary=self.boundary, **self.physics())

    def physics(self) -> dict:
        return {k: getattr(self, k) for k in TargetPhysics.model_fields}

    @property
    def n_particles(self) -> int:
        return len(self.particles)

    @property
    def n_groups(self) -> int:
        return math.ceil(self.n_particles / self.group_size)

    def largest_size_m(self) -> float:
        return max(self.single(k).size_m() for k in range(self.n_particles))

    def gap_m(self) -> float:
        """Height of each particle's lowest vertex above the surface at its activation (as the
        2D sequence: four spacings, above the lips of earlier craters)."""
        return 4.0 * self.spacing_m

    def _flight_and_contact_s(self, k: int, setback_m: float) -> tuple[float, float]:
        """Particle k's flight from its activation to the surface (setback_m: how far back along
        its path it starts, setbacks_m()), and a generous time for its contact and for its
        rebound to lift it clear: ten crater scales at its normal speed (a rigid-plastic
        indentation to about one crater scale lasts about two), plus its size and the start
        height at a fifth of its speed.  Only a time limit: the next particle (or group) comes
        when this one has left."""
        one = self.single(k)
        sin_a = math.sin(math.radians(self.alpha_deg))
        vn = one.speed_mps * sin_a
        flight = (self.gap_m() + setback_m * sin_a) / vn
        return flight, 10.0 * one.crater_scale() / vn + (one.size_m() + self.gap_m()) / (0.2 * one.speed_mps)

    def _schedule_s(self) -> tuple[list[float], list[float]]:
        """Each particle's latest activation after the start of its group (one by one, the one
        before has had its flight, contact allowance and rebound; together, at once) and its
        own flight plus allowance.  The setbacks are computed once here, not per particle."""
        setbacks = self.setbacks_m()
        offsets, spans, t = [], [], 0.0
        for k in range(self.n_particles):
            if k % self.group_size == 0:
                t = 0.0
            span = sum(self._flight_and_contact_s(k, float(setbacks[k])))
            offsets.append(t)
            spans.append(span)
            if self.launch == "one_by_one":
                t += span
        return offsets, spans

    def rest_time_s(self) -> float:
        """How long a particle must stay at rest in contact to count as done (fix erodent at_rest):
        two crater scales at the normal speed, the longest over the particles (one time for all,
        as the fix takes it), as RhomboidImpact.rest_time_s; at most the group time."""
        sin_a = math.sin(math.radians(self.alpha_deg))
        longest = max(2.0 * self.single(k).crater_scale() / (p.speed_mps * sin_a) for k, p in enumerate(self.particles))
        return min(longest, self.group_time())

    def group_time(self) -> float:
        """The time limit of a group: the longest of its members' activation offset, flight and
        allowance, over every group.  A group waits at most this long for its first member to
        be activated (else the sequence stops: held_back.txt) and then runs at most this long."""
        if self.group_time_s:
            return self.group_time_s
        offsets, spans = self._schedule_s()
        return max(off + span for off, span in zip(offsets, spans))

    def activation_times_s(self) -> np.ndarray:
        """Each particle's activation on the planned schedule, group g starting at (g - 1) x
        group_time (the actual one comes when every particle before has left, fix erodent
        activate after_previous; together, the members of a group with its first,
        with_previous)."""
        t_group = self.group_time()
        offsets, _ = self._schedule_s()
        return np.array([(k // self.group_size) * t_group + off for k, off in enumerate(offsets)])

    def bounding_radius_m(self, k: int) -> float:
        """Particle k's largest vertex distance from its centroid."""
        return max(float(np.linalg.norm(v, axis=1).max()) for v in self.single(k).lab_vertices_m())

    def _group_setbacks_m(self, members: range, places: np.ndarray) -> np.ndarray:
        """How far back along the flight path each of the members (one group) starts beyond its
        own place (places: every particle's, _places_m()).  Member j goes back by the least
        s >= 0 beyond which its pieces clear those of every earlier member (at its start) by one
        spacing (spec.clearance: the line through the Minkowski difference of the two).  All fly
        the same way, so a clear start stays clear until one is turned by an impact (or a faster
        one gains on a slower)."""
        back = np.zeros(len(members))
        u = self._flight_direction()
        shapes = [self.single(k).lab_vertices_m() for k in members]
        for j, kj in enumerate(members):
            for i, ki in enumerate(members[:j]):
                start_i = places[ki] - back[i] * u
                back[j] = max(back[j], setback_to_clear(shapes[j], shapes[i], places[kj] - start_i, u,
                                                        self.spacing_m))
        return back

    def setbacks_m(self, places: np.ndarray | None = None) -> np.ndarray:
        """Every particle's setback along its flight path: zeros one by one; together, each
        group's members behind one another (_group_setbacks_m).  places: _places_m(), if the
        caller has them already."""
        if self.launch == "one_by_one":
            return np.zeros(self.n_particles)
        places = self._places_m() if places is None else places
        return np.concatenate([self._group_setbacks_m(range(g * self.group_size,
                                                            min((g + 1) * self.group_size, self.n_particles)), places)
                               for g in range(self.n_groups)])

    def _flight_direction(self) -> np.ndarray:
        a = math.radians(self.alpha_deg)
        return np.array([math.cos(a), 0.0, -math.sin(a)])

    def impact_points_m(self) -> np.ndarray:
        """Where each particle's lowest vertex reaches the surface (x, y), from the seed."""
        rng = np.random.default_rng([self.seed, 105])
        ax, ay = self.impact_area_m
        return rng.uniform(-0.5, 0.5, (self.n_particles, 2)) * np.array([ax, ay])

    def _places_m(self) -> np.ndarray:
        """Every particle's centroid one by one: placed as in its isolated impact (lowest vertex
        one spacing up), moved to its impact point and back along its flight path until its
        lowest vertex is gap_m() above the surface.  The impact points are drawn once."""
        cot = 1.0 / math.tan(math.radians(self.alpha_deg))
        lift = self.gap_m() - self.spacing_m
        points = self.impact_points_m()
        return np.array([self.single(k).start_position_m() + np.array([x - lift * cot, y, lift])
                         for k, (x, y) in enumerate(points)])

    def start_positions_m(self) -> np.ndarray:
        """Centroids at activation: each particle's place moved back along the flight path by its
        setback (together: behind the members of its group before it)."""
        places = self._places_m()
        return places - self.setbacks_m(places)[:, None] * self._flight_direction()

    def crater_scale(self) -> float:
        return max(self.single(k).crater_scale() for k in range(self.n_particles))

    def target_size(self) -> tuple[float, float, float]:
        """Lengths along x, y, z: across, the impact area plus the larger of the largest particle
        and twelve crater scales (its plastic zone), plus along x the sweep of two crater scales
        per unit cot(alpha); depth six crater scales plus three spacings (as the isolated scene,
        docs/scenes.md).  Whole, even numbers of spacings across."""
        dx = self.spacing_m
        if self.target_size_m is not None:
            sx, sy, sz = self.target_size_m
        else:
            ell = self.crater_scale()
            cot = 1.0 / math.tan(math.radians(self.alpha_deg))
            across = max(self.largest_size_m(), 12.0 * ell)
            sx = self.impact_area_m[0] + across + 2.0 * ell * cot
            sy = self.impact_area_m[1] + across
            sz = 6.0 * ell + 3.0 * dx

        def even(length):
            return 2.0 * dx * math.ceil(0.5 * length / dx - 1e-9)

        return even(sx), even(sy), dx * math.ceil(sz / dx - 1e-9)

    def masses_kg(self) -> np.ndarray:
        return np.array([self.single(k).mass_kg() for k in range(self.n_particles)])

    def launched_mass_kg(self, groups: int) -> float:
        """Erodent mass launched with the first `groups` groups."""
        return float(self.masses_kg()[: min(groups * self.group_size, self.n_particles)].sum())

    def erodent_file_text(self) -> str:
        """Every particle in fix erodent's file format with its activation time; numbers only."""
        from ..samples.erodent_file import erodent_block

        lines = [f"# written by erosim (spec.overlapping): {self.n_particles} particles in groups of "
                 f"{self.group_size} launched {self.launch}, seed {self.seed}; SI units"]
        starts = self.start_positions_m()
        for k in range(self.n_particles):
            one = self.single(k)
            pieces = [(verts, piece.faces) for piece, verts in zip(one.pieces, one.lab_vertices_m())]
            with_previous = self.launch == "together" and k % self.group_size != 0
            lines += erodent_block(one.particle_id, self.erodent_density, starts[k], one.velocity_mps(), pieces,
                                   activate_s=0.0, after_previous=k > 0 and not with_previous,
                                   with_previous=with_previous)
        return "\n".join(lines) + "\n"

    def top_m(self) -> float:
        """Highest point any particle starts at (the top of the box)."""
        return float(max(self.start_positions_m()[:, 2]) + self.largest_size_m())

    def template_values(self, resume: int = 0) -> dict:
        """Values for input_templates/sequence_3d.lmp.j2 (the renderer formats them)."""
        from .materials import target_material

        target = target_material(self.target_material)
        material = target.template_values(self.rate_model, self.thermal_softening, self.damage)
        lx, ly, lz = self.target_size()
        vp, vs = target.wave_speeds()
        return {**material, "MATERIAL": self.target_material, "BOUNDARY": self.boundary, "VP": vp, "VS": vs,
                "DX": self.spacing_m, "LX": lx, "LY": ly, "LZ": lz, "HMAX": self.top_m(), "MU": self.friction,
                "SURFACE": self.contact_surface,
                "AV_ALPHA": self.viscosity_alpha, "AV_BETA": self.viscosity_beta, "NDUMP": self.dump_every,
                "CFL": self.cfl, "ETOL": self.energy_tolerance, "NGROUPS": self.n_groups, "GSIZE": self.group_size,
                "NPART": self.n_particles, "TGROUP": self.group_time(), "LEAVE": self.gap_m(), "RESUME": int(resume),
                "REST": self.rest_fraction, "TREST": self.rest_time_s(), "E0REF": 0.0}
