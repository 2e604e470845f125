"""A single rhomboid impact in 2D plane strain (the scene of data/rhomboid_impacts_al6061.csv)."""

from __future__ import annotations

import csv
import math
from pathlib import Path
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator

from .graded import GradedTarget, check_band_needs_grading, fine_band_depth
from .target_physics import DEFAULT_KERNEL, Kernel, TargetPhysics
DATA = Path(__file__).resolve().parents[3] / "data"
RHOMBOID_CASES = DATA / "rhomboid_impacts_al6061.csv"
# long diagonals of the reference study's particles, by angularity (square, sharper rhombus)
DEFAULT_LONG_DIAGONAL_M = {45.0: 4.75e-3, 60.0: 5.78e-3}
# steps between checkpoints of a single impact (how to run it, not what: not a field of the
# spec); about 25 min of a 10 um row on two ranks, well under a second of writing at 60 um
CHECKPOINT_STEPS = 1000
# depth of a graded target's fine band, in crater scales (docs/scenes.md, graded targets)
FINE_DEPTH_SCALES = 8.0


class RhomboidImpact(GradedTarget, TargetPhysics):
    """Impact of a tool-steel rhombus on Al6061-T6; SI units in the field names."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    angularity_deg: float = Field(45.0, gt=0.0, lt=90.0, description="A: 45 = square")
    long_diagonal_m: float = Field(4.75e-3, gt=0.0, le=0.1)
    thickness_m: float = Field(3.2e-3, gt=0.0, le=0.1, description="out-of-plane size, for volumes")
    speed_mps: float = Field(gt=0.0, le=1000.0)
    alpha_deg: float = Field(90.0, gt=0.0, le=90.0, description="impact angle from the surface")
    theta_deg: float = Field(0.0, ge=-90.0, le=90.0, description="long diagonal from the normal")
    erodent_density: float = Field(7800.0, gt=0.0, le=30000.0)
    target_material: str = Field("al6061_t6", pattern=r"^[A-Za-z0-9_]{1,64}$")
    materials_file: str | None = Field(None, description="extra material file searched before data/materials.toml")
    spacing_m: float = Field(40e-6, gt=0.0, le=1e-3)
    target_width_m: float | None = Field(None, gt=0.0, le=0.2, description="None: sized automatically")
    target_depth_m: float | None = Field(None, gt=0.0, le=0.2, description="None: sized automatically")
    coarse_factor: Literal[1, 2] = Field(
        1, description="1: one spacing throughout; 2: a graded target, a band of spacing_m at the surface "
                       "(fine_depth_scales crater scales deep, the whole width) above particles twice as far apart: "
                       "the same depth and crater area for 0.6 of the cost; lips at 10-20 um less sure (docs/scenes.md)")
    fine_depth_scales: float = Field(FINE_DEPTH_SCALES, ge=1.0, le=16.0,
                                     description="graded target: depth of its fine band in crater scales")
    boundary: Literal["held", "absorbing"] = Field(
        "held", description="sides and bottom: a held (rigid) base, or non-reflecting viscous-spring boundaries")
    artificial_stress: float = Field(0.0, ge=0.0, le=1.0, description="Gray-Monaghan-Swift epsilon; 0: off")
    kernel: Kernel = Field(DEFAULT_KERNEL, description="SPH kernel of the target: wendland (C2) or cubic (B-spline)")
    stiffness_factor: float = Field(1.0, gt=0.0, le=100.0, description="of the automatic contact stiffness")
    energy_tolerance: float = Field(0.02, gt=0.0, lt=1.0, description="stop when the total energy drifts more")
    clump_fraction: float = Field(0.0, ge=0.0, lt=1.0,
                                  description="> 0: stop when tensile pairs come closer (x spacing); 0: off")
    fixed_step_cfl: float = Field(0.0, ge=0.0, le=10.0, description="> 0: fixed step, this multiple of h / c_L")
    cfl_limit: float = Field(1.0, gt=0.0, le=10.0, description="stop when dt (c + |v|) / h exceeds it")
    max_time_s: float = Field(200e-6, gt=0.0, le=1.0)
    rest_fraction: float = Field(0.01, gt=0.0, lt=1.0,
                                 description="the impact is over once the erodent, in contact, keeps less than this "
                                             "fraction of its launch kinetic energy for rest_time_s()")
    dump_every: int = Field(2000, ge=1, le=10**9)
    dimension: Literal[2, 3] = Field(2, description="2: plane strain; 3: a thin 3D slice, periodic along z")
    slice_layers: int = Field(4, ge=1, le=256, description="particle layers across the 3D slice")
    out_of_plane: Literal["periodic", "free"] = Field(
        "periodic", description="3D only: 'periodic', a thin slice periodic along z (plane strain); 'free', the "
                                "particle's whole thickness on a target reaching end_margin_m beyond each end face")
    end_margin_m: float | None = Field(None, gt=0.0, le=0.1,
                                       description="3D free: target beyond each end face; None: 4 crater scales")

    @model_validator(mode="after")
    def _out_of_plane_needs_3d(self):
        if self.out_of_plane == "free" and self.dimension != 3:
            raise ValueError(f"out_of_plane 'free' needs dimension 3 (got dimension {self.dimension}): a 2D "
                             "target is plane strain")
        if self.end_margin_m is not None and self.out_of_plane != "free":
            raise ValueError("end_margin_m applies to out_of_plane 'free' only (a periodic slice has no ends)")
        if self.coarse_factor != 1 and self.dimension != 2:
            raise ValueError(f"coarse_factor {self.coarse_factor} (a graded target) needs dimension 2 (got dimension "
                             f"{self.dimension}); use coarse_factor 1")
        if self.coarse_factor != 1 and self.boundary != "held":
            raise ValueError(f"coarse_factor {self.coarse_factor} (a graded target) needs boundary 'held' (got "
                             f"'{self.boundary}': the absorbing sides would cross both spacings); use coarse_factor 1")
        check_band_needs_grading(self.fine_depth_scales, FINE_DEPTH_SCALES, self.coarse_factor)
        return self

    def fine_depth(self) -> float:
        """Depth of the fine band of a graded target (the whole depth when uniform): fine_depth_scales
        crater scales in whole coarse spacings, at least four of them, and at least two coarse
        spacings less than the target's depth (the held base is coarse).  Every crater of the
        validation rows is shallower than 0.9 crater scales (docs/scenes.md, graded targets)."""
        depth = self.target_size()[1]
        if not self.graded:
            return depth
        return fine_band_depth(self.fine_depth_scales, self.crater_scale(), self.coarse_spacing_m, depth)

    @property
    def whole_thickness(self) -> bool:
        """A full 3D run: the particle's whole thickness, free end faces, on a target beyond them."""
        return self.dimension == 3 and self.out_of_plane == "free"

    def template_name(self) -> str:
        return "rhomboid_2d.lmp.j2" if self.dimension == 2 else "rhomboid_slice_3d.lmp.j2"

    def material(self):
        """The target material, from materials_file when it has it, else data/materials.toml."""
        from .materials import material_file, target_material

        return target_material(self.target_material, material_file(self.target_material, self.materials_file))

    def represented_particle_mass_kg(self) -> float:
        """Target mass one SPH particle stands for across the rhomboid's thickness: a 2D particle
        is a column dx x dx x thickness; a 3D slice shares that column among its layers."""
        if self.whole_thickness:
            return self.material().density * self.spacing_m ** 3
        layers = self.slice_layers if self.dimension == 3 else 1
        return self.material().density * self.spacing_m ** 2 * self.thickness_m / layers

    def target_length_z(self) -> float:
        """Out-of-plane length of a 3D target: the slice's layers, or (whole thickness) the
        particle's thickness plus end_margin_m (default four crater scales) beyond each end
        face, in an even number of spacings so that layers sit symmetrically about z = 0."""
        if not self.whole_thickness:
            return self.slice_layers * self.spacing_m
        margin = self.end_margin_m if self.end_margin_m is not None else 4.0 * self.crater_scale()
        dx = self.spacing_m
        return 2.0 * dx * math.ceil((0.5 * self.thickness_m + margin) / dx - 1e-9)

    def crater_scale(self) -> float:
        """Length scale of the crater from the kinetic energy: the energy a dynamic hardness of
        three times the static flow stress (Tabor) would absorb in a crater of area l^2 (2D,
        per unit thickness).  Only a sizing estimate."""
        hardness = self.material().sizing_hardness()
        s = self.long_diagonal_m * math.tan(math.radians(90.0 - self.angularity_deg))
        ke = 0.5 * self.erodent_density * (0.5 * self.long_diagonal_m * s) * self.speed_mps ** 2
        return math.sqrt(ke / hardness)

    def expected_duration_s(self) -> float:
        """Rough length of the impact, for progress bars only: two crater scales of travel at the
        normal speed, at most max_time_s.  The finished rows of the validation ran 1.6-1.9 of
        them at normal incidence and 2-3.5 oblique (a sliding contact: row 7 much longer); six,
        the factor before, left the bar at a third when the impact ended."""
        vn = self.speed_mps * math.sin(math.radians(self.alpha_deg))
        return min(self.max_time_s, 2.0 * self.crater_scale() / vn)

    def rest_time_s(self) -> float:
        """How long an erodent in contact must keep less than rest_fraction of its launch energy to
        count as at rest (lodged in its crater; fix erodent's at_rest): two crater scales of travel
        at the normal speed.  That is longer than the loading of any crater shallower than a crater
        scale (2 depth / v at a constant deceleration), and the elastic unloading is shorter, so a
        slow rebound is not cut short; at most max_time_s."""
        vn = self.speed_mps * math.sin(math.radians(self.alpha_deg))
        return min(self.max_time_s, 2.0 * self.crater_scale() / vn)

    def target_size(self) -> tuple[float, float]:
        """Width and depth of the local target (documented in docs/scenes.md): wide enough for the
        erodent's sweep plus twelve crater scales each side, deep enough for sixteen crater scales
        plus the two held layers; given values win.  (Half these sizes changed the crater depth
        of row 2 by 11 % at 40 um; 1.5 and 2 times these agreed within 1-3 %.)"""
        ell = self.crater_scale()
        sweep = self.long_diagonal_m * (1.0 + 2.0 * math.cos(math.radians(self.alpha_deg)))
        width = self.target_width_m or 2.0 * (0.5 * sweep + 12.0 * ell)
        depth = self.target_depth_m or (16.0 * ell + 4.0 * self.spacing_m)
        # whole numbers of spacings, an even number across: particle columns sit symmetrically
        # about the impact point x = 0 whatever the size, so sizes can be compared cell by cell;
        # a graded target's sizes are whole numbers of its coarse spacing, so both lattices do
        dx = self.coarse_factor * self.spacing_m
        return 2.0 * dx * math.ceil(0.5 * width / dx - 1e-9), dx * math.ceil(depth / dx - 1e-9)

    def fixed_time_step(self) -> float:
        """The fixed step fixed_step_cfl h / c_L (h = 1.2 spacing, c_L the longitudinal wave speed
        at rest, as fix sph/solid/integrate measures it); 0 when the step is CFL-controlled."""
        if self.fixed_step_cfl == 0.0:
            return 0.0
        m = self.material()
        bulk_speed2 = m.gruneisen.sound_speed ** 2 if m.gruneisen is not None else m.bulk_modulus / m.density
        c_l = math.sqrt(bulk_speed2 + 4.0 * m.shear_modulus / (3.0 * m.density))
        return self.fixed_step_cfl * 1.2 * self.spacing_m / c_l

    def template_values(self, checkpoint_steps: int = CHECKPOINT_STEPS, part: int = 0,
                        restart_file: str = "none", initial_energy: float = 0.0) -> dict:
        """Values for input_templates/rhomboid_2d.lmp.j2 (the renderer formats them).
        checkpoint_steps: steps between checkpoints (0: none); part k > 0 continues the run from
        restart_file, its energy guard comparing with initial_energy (the whole run's start)."""
        if checkpoint_steps < 0:
            raise ValueError(f"checkpoint_steps = {checkpoint_steps} must be >= 0 (0: no checkpoints)")
        if part < 0 or (part > 0 and not (math.isfinite(initial_energy) and initial_energy != 0.0)):
            raise ValueError(f"part {part}: a resumed part needs the run's initial total energy "
                             f"(got {initial_energy}); part must be >= 0")
        target = self.material()
        material = target.template_values(self.rate_model, self.thermal_softening, self.damage)
        vp, vs = target.wave_speeds()
        return {**material, "MATERIAL": self.target_material, "BOUNDARY": self.boundary, "VP": vp, "VS": vs,
            "DX": self.spacing_m, "LX": self.target_size()[0], "LY": self.target_size()[1],
            "DXC": self.coarse_spacing_m, "YF": self.fine_depth(),
            "A": self.angularity_deg, "H": self.long_diagonal_m, "V": self.speed_mps,
            "ALPHA": self.alpha_deg, "THETA": self.theta_deg, "MU": self.friction, "SURFACE": self.contact_surface,
            "AV_ALPHA": self.viscosity_alpha, "AV_BETA": self.viscosity_beta, "TMAX": self.max_time_s,
            "REST": self.rest_fraction, "TREST": self.rest_time_s(), "NDUMP": self.dump_every, "CFL": self.cfl,
            "RHO_E": self.erodent_density,
            "AS_EPS": self.artificial_stress, "KERNEL": self.kernel, "KFAC": self.stiffness_factor,
            "ETOL": self.energy_tolerance,
            "CLUMP": self.clump_fraction, "DTFIX": self.fixed_time_step(), "CFL_LIMIT": self.cfl_limit,
            **({"LZ": self.target_length_z(), "OUT_OF_PLANE": self.out_of_plane, "T": self.thickness_m}
               if self.dimension == 3 else {}),
            "CHECKPOINT": int(checkpoint_steps), "PART": int(part), "RESTART": restart_file, "E0REF": initial_energy,
        }


def measured_case(point: int, path: Path = RHOMBOID_CASES) -> dict:
    """One row of the measured single impacts, as numbers (None where empty)."""
    with open(path) as fh:
        rows = list(csv.DictReader(line for line in fh if not line.startswith("#")))
    for row in rows:
        if int(row["point"]) == point:
            return {k: (v if k == "mechanism" else (float(v) if v not in ("", None) else None)) for k, v in row.items()}
    raise KeyError(f"no point {point} in {path}")


def impact_for_case(point: int, **overrides) -> RhomboidImpact:
    row = measured_case(point)
    diagonal = DEFAULT_LONG_DIAGONAL_M.get(row["angularity_deg"])
    if diagonal is None:
        raise ValueError(f"point {point}: angularity {row['angularity_deg']} has no default long diagonal")
    return RhomboidImpact(angularity_deg=row["angularity_deg"], long_diagonal_m=diagonal, speed_mps=row["v_mps"],
                          alpha_deg=row["alpha_deg"], theta_deg=row["theta_deg"], **overrides)
