"""One isolated 3D impact of a sample particle (an alumina flake, a sphere, a polyhedron) on a
small local target sized from the particle and its kinetic energy.

Isolated impacts do not interact, so each runs alone in the smallest target that does not change
its crater (``target_size``); a sample of N particles is N such runs (an ensemble).  The target
surface is the plane z = 0, the erodent flies in the x-z plane along +x, down onto the surface.
"""

from __future__ import annotations

import math
from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

from ..samples.geometry import quat_matrix
from .graded import (ABSORBING_ROWS_BELOW, HELD_ROWS_BELOW, GradedTarget, check_band_needs_grading,
                     fine_band_depth)
from .target_physics import TargetPhysics

# depth of a graded target's fine band, in crater scales: half the automatic target's depth
# (docs/scenes.md, graded targets)
ISOLATED_FINE_DEPTH_SCALES = 3.0
# the automatic target's depth, in crater scales (target_size): the deepest band there is
ISOLATED_MAX_DEPTH_SCALES = 6.0


class Piece(BaseModel):
    """A convex piece: vertices in micrometres (the particle's own frame), faces counter-clockwise
    seen from outside (0-based indices)."""

    model_config = ConfigDict(frozen=True, extra="forbid")
    vertices_um: list[tuple[float, float, float]] = Field(min_length=4, max_length=4096)
    faces: list[list[int]] = Field(min_length=4, max_length=8192)

    @field_validator("vertices_um")
    @classmethod
    def _finite(cls, v):
        if not np.all(np.isfinite(np.asarray(v, dtype=float))):
            raise ValueError("vertex coordinates must be finite numbers")
        return v

    @field_validator("faces")
    @classmethod
    def _faces(cls, f, info):
        n = len(info.data.get("vertices_um") or [])
        for k, face in enumerate(f):
            if len(face) < 3 or any(not (0 <= i < n) for i in face):
                raise ValueError(f"face {k} needs at least 3 vertex indices in [0, {n - 1}]")
        return f


def pieces_centroid(pieces: list[Piece]) -> tuple[np.ndarray, float]:
    """Volume centroid (um) and volume (um^3) of the union of the pieces (divergence theorem,
    each face fanned into triangles, each triangle with the origin a signed tetrahedron)."""
    total, moment = 0.0, np.zeros(3)
    for p in pieces:
        v = np.asarray(p.vertices_um, dtype=float)
        fans = np.array([(f[0], f[k], f[k + 1]) for f in p.faces for k in range(1, len(f) - 1)])
        a, b, c = v[fans[:, 0]], v[fans[:, 1]], v[fans[:, 2]]
        vol = np.einsum("ij,ij->i", a, np.cross(b, c)) / 6.0      # all the fan's tetrahedra at once
        total += float(vol.sum())
        moment += (vol[:, None] * (a + b + c)).sum(axis=0) / 4.0
    if not total > 0.0:
        raise ValueError("the particle's pieces enclose no volume (inside-out or degenerate faces)")
    return moment / total, total


def check_lengths(values, name: str, count: str):
    """Lengths of a local target or impact area (None passes): each finite, in (0, 0.2] m."""
    if values is not None and not all(0.0 < c <= 0.2 and math.isfinite(c) for c in values):
        raise ValueError(f"{name}: {count} lengths in (0, 0.2] m")
    return values


class IsolatedImpact(GradedTarget, TargetPhysics):
    """An isolated 3D impact; SI units in the field names except the particle geometry (um)."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    particle_id: int = Field(1, ge=0, le=10**9)
    pieces: list[Piece] = Field(min_length=1, max_length=64)
    orientation_quaternion: tuple[float, float, float, float] = (1.0, 0.0, 0.0, 0.0)
    erodent_density: float = Field(3800.0, gt=0.0, le=30000.0)
    speed_mps: float = Field(gt=0.0, le=1000.0)
    alpha_deg: float = Field(90.0, gt=0.0, le=90.0, description="impact angle from the surface")
    target_material: str = Field("al6061_t6", pattern=r"^[A-Za-z0-9_]{1,64}$")
    spacing_m: float = Field(5e-6, gt=0.0, le=1e-3)
    target_size_m: tuple[float, float, float] | None = Field(None, description="None: sized automatically")
    coarse_factor: Literal[1, 2] = Field(
        1, description="1: one spacing throughout; 2: a graded target, a band of spacing_m at the surface "
                       "(fine_depth_scales crater scales deep, the whole width) above particles twice as far apart "
                       "(docs/scenes.md, graded targets)")
    fine_depth_scales: float = Field(ISOLATED_FINE_DEPTH_SCALES, ge=1.0, le=ISOLATED_MAX_DEPTH_SCALES,
                                     description="graded target: depth of its fine band in crater scales")
    boundary: Literal["absorbing", "held"] = Field(
        "absorbing", description="sides and bottom: non-reflecting viscous-spring boundary, or a held (rigid) base")
    max_time_s: float = Field(2e-6, gt=0.0, le=1.0)
    rest_fraction: float = Field(0.01, gt=0.0, lt=1.0,
                                 description="the impact is over once the particle, in contact, keeps less than this "
                                             "fraction of its launch kinetic energy for rest_time_s() (embedded)")
    dump_every: int = Field(500, ge=1, le=10**9)
    energy_tolerance: float = Field(0.02, gt=0.0, lt=1.0, description="stop when the total energy drifts more")

    @field_validator("orientation_quaternion")
    @classmethod
    def _unit(cls, q):
        norm = math.sqrt(sum(c * c for c in q))
        if not math.isfinite(norm) or abs(norm - 1.0) > 1e-6:
            raise ValueError(f"orientation_quaternion must have unit length (got |q| = {norm:.6g})")
        return q

    @field_validator("target_size_m")
    @classmethod
    def _size(cls, s):
        return check_lengths(s, "target_size_m", "three")

    @model_validator(mode="after")
    def _band_needs_grading(self):
        check_band_needs_grading(self.fine_depth_scales, ISOLATED_FINE_DEPTH_SCALES, self.coarse_factor)
        return self

    # -- geometry -----------------------------------------------------------------------------
    def lab_vertices_m(self) -> list[np.ndarray]:
        """Each piece's vertices in metres, rotated into the lab frame, relative to the centroid."""
        centroid, _ = pieces_centroid(self.pieces)
        rot = quat_matrix(np.asarray(self.orientation_quaternion, dtype=float))
        return [1e-6 * (np.asarray(p.vertices_um, dtype=float) - centroid) @ rot.T for p in self.pieces]

    def mass_kg(self) -> float:
        return self.erodent_density * 1e-18 * pieces_centroid(self.pieces)[1]

    def size_m(self) -> float:
        """Largest extent of the particle."""
        v = np.vstack(self.lab_vertices_m())
        return float(np.ptp(v, axis=0).max())

    def crater_scale(self) -> float:
        """Length of a crater that a dynamic hardness of three times the flow stress at 10 %
        strain (Tabor) would make with the kinetic energy: l = (KE / H)^(1/3).  A sizing estimate."""
        from .materials import target_material

        hardness = target_material(self.target_material).sizing_hardness()
        return (0.5 * self.mass_kg() * self.speed_mps ** 2 / hardness) ** (1.0 / 3.0)

    def rest_time_s(self) -> float:
        """How long the particle must stay at rest in contact to count as embedded (fix erodent
        at_rest): two crater scales at the normal speed, as RhomboidImpact.rest_time_s; at most
        max_time_s."""
        vn = self.speed_mps * math.sin(math.radians(self.alpha_deg))
        return min(self.max_time_s, 2.0 * self.crater_scale() / vn)

    def target_size(self) -> tuple[float, float, float]:
        """Lengths along x (flight), y, z (documented in docs/scenes.md): across, the larger of
        the particle's size (a tumbling particle can strike with a second vertex) and twelve
        crater scales (the plastic zone), plus along x the sweep over the surface (two crater
        scales of travel per unit cot(alpha)); depth six crater scales plus three spacings (a
        graded target: at least its fine band and three coarse layers).  Whole, even numbers of
        spacings across so the lattice is symmetric about the impact point; a graded target's
        sizes are whole numbers of its coarse spacing, so both lattices are."""
        dx = self.coarse_spacing_m
        if self.target_size_m is not None:
            sx, sy, sz = self.target_size_m
        else:
            ell, size = self.crater_scale(), self.size_m()
            cot = 1.0 / math.tan(math.radians(self.alpha_deg))
            across = max(size, 12.0 * ell)
            sx = across + 2.0 * ell * cot
            sy = across
            sz = ISOLATED_MAX_DEPTH_SCALES * ell + 3.0 * self.spacing_m
            if self.graded:
                # deep enough for the band and the coarse rows below it (a small particle's band
                # of four coarse spacings can outgrow six crater scales)
                band = fine_band_depth(self.fine_depth_scales, ell, dx, math.inf)
                sz = max(sz, band + ABSORBING_ROWS_BELOW * dx)

        def even(length):
            return 2.0 * dx * math.ceil(0.5 * length / dx - 1e-9)

        return even(sx), even(sy), dx * math.ceil(sz / dx - 1e-9)

    def fine_depth(self) -> float:
        """Depth of the fine band of a graded target (the whole depth when uniform):
        fine_depth_scales crater scales in whole coarse spacings (spec.graded.fine_band_depth)."""
        depth = self.target_size()[2]
        if not self.graded:
            return depth
        rows_below = ABSORBING_ROWS_BELOW if self.boundary == "absorbing" else HELD_ROWS_BELOW
        return fine_band_depth(self.fine_depth_scales, self.crater_scale(), self.coarse_spacing_m, depth,
                               "target_size_m", rows_below)

    def lowest_vertex_m(self) -> np.ndarray:
        """The lowest vertex at launch, in the lab frame relative to the centroid: where the
        particle first touches the target."""
        v = np.vstack(self.lab_vertices_m())
        return v[np.argmin(v[:, 2])]

    def start_position_m(self) -> np.ndarray:
        """Centroid at launch: the lowest vertex one spacing above the surface, placed so that
        it would reach the surface at the origin."""
        low = self.lowest_vertex_m()
        gap = self.spacing_m
        cot = 1.0 / math.tan(math.radians(self.alpha_deg))
        return np.array([-low[0] - gap * cot, -low[1], gap - low[2]])

    def velocity_mps(self) -> np.ndarray:
        a = math.radians(self.alpha_deg)
        return np.array([self.speed_mps * math.cos(a), 0.0, -self.speed_mps * math.sin(a)])

    def erodent_file_text(self) -> str:
        """The particle in fix erodent's file format (vertices already turned into the lab frame
        about the centroid); every value is a number formatted here."""
        from ..samples.erodent_file import erodent_block

        pieces = [(verts, p.faces) for p, verts in zip(self.pieces, self.lab_vertices_m())]
        lines = ["# written by erosim (spec.isolated); SI units",
                 *erodent_block(self.particle_id, self.erodent_density, self.start_position_m(),
                                self.velocity_mps(), pieces)]
        return "\n".join(lines) + "\n"

    def template_values(self) -> dict:
        """Values for input_templates/isolated_3d.lmp.j2 (the renderer formats them)."""
        from .materials import target_material

        target = target_material(self.target_material)
        material = target.template_values(self.rate_model, self.thermal_softening, self.damage)
        lx, ly, lz = self.target_size()
        vp, vs = target.wave_speeds()
        return {**material, "MATERIAL": self.target_material, "BOUNDARY": self.boundary, "VP": vp, "VS": vs,
                "DX": self.spacing_m, "DXC": self.coarse_spacing_m, "ZF": self.fine_depth(),
                "LX": lx, "LY": ly, "LZ": lz, "HMAX": self.start_position_m()[2] + self.size_m(),
                "MU": self.friction, "SURFACE": self.contact_surface,
                "AV_ALPHA": self.viscosity_alpha, "AV_BETA": self.viscosity_beta, "TMAX": self.max_time_s,
                "REST": self.rest_fraction, "TREST": self.rest_time_s(),
                "NDUMP": self.dump_every, "CFL": self.cfl, "ETOL": self.energy_tolerance}
