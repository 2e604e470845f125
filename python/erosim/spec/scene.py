"""Scene files (TOML): what to simulate, validated with clear messages, frozen.

A scene never becomes LAMMPS code: names are checked against allowed characters and numbers
are formatted by the renderer (:mod:`erosim.inputs.values`).  Units are in the key names.
"""

from __future__ import annotations

import tomllib
from pathlib import Path
from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError

from ..inputs.textfile import read_user_text
from .isolated import ISOLATED_FINE_DEPTH_SCALES, ISOLATED_MAX_DEPTH_SCALES
from .rhomboid import FINE_DEPTH_SCALES, RhomboidImpact
from .target_physics import DEFAULT_CONTACT_SURFACE, DEFAULT_KERNEL, ContactSurface, Kernel

NAME = r"^[A-Za-z0-9_.-]{1,64}$"
Length_um = Annotated[float, Field(gt=0.0, le=1.0e5)]


class SceneError(ValueError):
    """A scene file that cannot be used, with every problem and where it is."""


class _Section(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")


class SceneInfo(_Section):
    name: str = Field(pattern=NAME)
    kind: Literal["rhomboid_2d", "sequence_2d", "sample_3d"] = "rhomboid_2d"
    description: str = Field("", max_length=2000)


class Target(_Section):
    material: str = Field("al6061_t6", pattern=r"^[A-Za-z0-9_]{1,64}$")
    materials_file: str | None = Field(None, max_length=4096,
                                       description="extra material file (e.g. erosim calibrate's fit.toml), "
                                                   "searched before data/materials.toml")
    width_um: float | None = Field(None, gt=0.0, le=2.0e5, description="None: sized from the impact energy")
    depth_um: float | None = Field(None, gt=0.0, le=2.0e5, description="None: sized from the impact energy")
    spacing_um: float = Field(40.0, gt=0.1, le=1000.0)
    dimension: Literal[2, 3] = 2
    boundary: Literal["held", "absorbing"] | None = Field(
        None, description="sides and bottom: held (rigid base) or absorbing (non-reflecting viscous-spring); "
                          "default held for rhomboid_2d, absorbing for sample_3d")
    coarse_factor: Literal[1, 2] = Field(1, description="2: a graded target (rhomboid_2d, or sample_3d's isolated "
                                                        "impacts), the spacing in a band at the surface and twice it "
                                                        "below (docs/scenes.md)")
    fine_depth_scales: float | None = Field(None, ge=1.0, le=16.0,
                                            description="graded target: the fine band's depth in crater scales; "
                                                        f"None: {FINE_DEPTH_SCALES:g} (rhomboid_2d), "
                                                        f"{ISOLATED_FINE_DEPTH_SCALES:g} (sample_3d)")

    def band(self) -> dict:
        """The graded target's settings for a spec (its own default band when none is given)."""
        return {"coarse_factor": self.coarse_factor,
                **({} if self.fine_depth_scales is None else {"fine_depth_scales": self.fine_depth_scales})}


class Physics(_Section):
    rate_model: Literal["cowper_symonds", "johnson_cook", "none"] = "cowper_symonds"
    thermal_softening: bool = True
    damage: bool = True
    viscosity_alpha: float = Field(1.0, ge=0.0, le=10.0)
    viscosity_beta: float = Field(2.0, ge=0.0, le=20.0)
    artificial_stress: float = Field(0.0, ge=0.0, le=1.0, description="Gray-Monaghan-Swift epsilon; 0: off")
    kernel: Kernel = Field(DEFAULT_KERNEL, description="SPH kernel of the target (pair sph/solid): wendland or cubic")


class Erodent(_Section):
    shape: Literal["rhomboid"] = "rhomboid"
    angularity_deg: float = Field(45.0, gt=0.0, lt=90.0)
    long_diagonal_mm: float = Field(4.75, gt=0.0, le=100.0)
    thickness_mm: float = Field(3.2, gt=0.0, le=100.0)
    material: str = Field("aisi_a2_tool_steel", pattern=r"^[A-Za-z0-9_]{1,64}$")
    speed_mps: float = Field(gt=0.0, le=1000.0)
    alpha_deg: float = Field(90.0, gt=0.0, le=90.0)
    theta_deg: float = Field(0.0, ge=-90.0, le=90.0)


class Contact(_Section):
    friction: float = Field(0.1, ge=0.0, le=2.0)
    surface: ContactSurface = Field(DEFAULT_CONTACT_SURFACE,
                                    description="exact: a target particle's Euclidean distance to the erodent's "
                                                "faces, edges and corners; planes: its largest face-plane distance "
                                                "(cheaper; farther beyond sharp edges; docs/fix_erodent.md)")


class Sequence(_Section):
    """Several identical erodents at random points of an impact width, launched in groups."""
    n_erodents: int = Field(ge=1, le=10000)
    group_size: int = Field(1, ge=1, le=1000)
    impact_width_um: float = Field(gt=0.0, le=1.0e5)
    seed: int = Field(ge=0, le=2**63 - 1)
    group_time_us: float | None = Field(None, gt=0.0, le=1.0e6, description="after_previous: the time limit of a "
                                        "group (None: from the sizes and speeds); clock: the interval between groups")
    random_orientation: bool = False
    activation: Literal["after_previous", "clock"] = Field(
        "after_previous", description="after_previous: each group when every erodent before it has struck and left; "
                                      "clock: group g at (g - 1) * group_time_us, left or not")


class Sample(_Section):
    """Isolated 3D impacts of the particles of a sample (scene kind sample_3d): each particle in
    its own small target, all at one impact angle, speeds normal about a mean."""
    source: Literal["alumina", "file"] = "alumina"
    file: str | None = Field(None, pattern=r"^[A-Za-z0-9_./-]{1,512}$", description="sample JSON (erosim sample), relative to the scene")
    n_particles: int = Field(ge=1, le=100000)
    seed: int = Field(0, ge=0, le=2**63 - 1)
    match: Literal["area", "circular_diameter"] = Field(
        "area", description="generated alumina: the measured size distribution followed (erosim sample --match)")
    stratified: bool = Field(
        False, description="generated alumina: areas and thicknesses fill their distributions evenly and pair "
                           "uncorrelated (erosim sample --stratified), so the sample's mean particle mass is the "
                           "powder's to about 1.5 % (sd) at 124 particles, against 7 % drawn independently; false "
                           "draws exactly as before")
    speed_mps: float = Field(gt=0.0, le=1000.0)
    speed_sd_mps: float = Field(0.0, ge=0.0, le=500.0)
    alpha_deg: float = Field(90.0, gt=0.0, le=90.0)
    material: str = Field("alumina", pattern=r"^[A-Za-z0-9_]{1,64}$")
    isolated: bool = Field(True, description="false: overlapping impacts of the particles on one target, in groups")
    group_size: int = Field(3, ge=1, le=1000, description="overlapping: particles per launch group (one dose "
                                                            "point and one restart each)")
    launch: Literal["one_by_one", "together"] = Field(
        "one_by_one", description="overlapping: one_by_one, each particle when the one before has left; together, "
                                  "a group's particles at once, one behind the other (the reference study's three at a "
                                  "time), so a rebounding particle can strike the next")
    impact_area_um: tuple[Length_um, Length_um] | None = Field(
        None, description="overlapping: impact points uniform over this x by y area about the target centre")
    group_time_us: float | None = Field(None, gt=0.0, le=1.0e6, description="overlapping: None from the sizes and speeds")
    max_time_us: float = Field(3.0, gt=0.0, le=1.0e4)
    dump_every: int = Field(500, ge=1, le=10**9)
    workers: int = Field(2, ge=1, le=4096)


class Run(_Section):
    max_time_us: float = Field(200.0, gt=0.0, le=1.0e6)
    cfl: float = Field(0.3, gt=0.0, le=1.0)
    clump_check: float = Field(0.0, ge=0.0, lt=1.0, description="> 0: stop on tensile clumping (x spacing)")
    rest_fraction: float = Field(0.01, gt=0.0, lt=1.0,
                                 description="an erodent in contact with under this fraction of its launch kinetic "
                                             "energy for two crater scales of travel is done (lodged)")
    dump_every: int = Field(2000, ge=1, le=10**9)
    nprocs: int = Field(1, ge=1, le=4096)
    checkpoint_steps: int = Field(1000, ge=0, le=10**9,
                                  description="single impacts: steps between checkpoints, from which "
                                              "erosim run --resume goes on; 0: none")


class Scene(_Section):
    scene: SceneInfo
    target: Target = Target()
    physics: Physics = Physics()
    erodent: Erodent | None = None
    contact: Contact = Contact()
    sequence: Sequence | None = None
    sample: Sample | None = None
    run: Run = Run()

    def sequence_spec(self):
        from .sequence import SequenceImpacts

        if self.sequence is None:
            raise ValueError("scene.kind sequence_2d needs a [sequence] table")
        q = self.sequence
        return SequenceImpacts(single=self.impact(), n_erodents=q.n_erodents, group_size=q.group_size,
                               impact_width_m=1e-6 * q.impact_width_um, seed=q.seed,
                               group_time_s=None if q.group_time_us is None else 1e-6 * q.group_time_us,
                               random_orientation=q.random_orientation, activation=q.activation)

    def impact(self) -> RhomboidImpact:
        from .materials import rigid_material

        if self.erodent is None:
            raise ValueError(f"scene.kind {self.scene.kind} needs an [erodent] table")
        e, t, p = self.erodent, self.target, self.physics
        return RhomboidImpact(
            angularity_deg=e.angularity_deg, long_diagonal_m=1e-3 * e.long_diagonal_mm,
            thickness_m=1e-3 * e.thickness_mm, speed_mps=e.speed_mps, alpha_deg=e.alpha_deg,
            theta_deg=e.theta_deg, erodent_density=rigid_material(e.material).density,
            target_material=t.material, spacing_m=1e-6 * t.spacing_um,
            materials_file=None if t.materials_file is None else str(Path(t.materials_file).resolve()),
            target_width_m=None if t.width_um is None else 1e-6 * t.width_um,
            target_depth_m=None if t.depth_um is None else 1e-6 * t.depth_um, boundary=t.boundary or "held",
            **t.band(),
            friction=self.contact.friction, contact_surface=self.contact.surface, rate_model=p.rate_model,
            thermal_softening=p.thermal_softening, damage=p.damage, viscosity_alpha=p.viscosity_alpha,
            viscosity_beta=p.viscosity_beta, artificial_stress=p.artificial_stress, kernel=p.kernel,
            cfl=self.run.cfl,
            clump_fraction=self.run.clump_check, max_time_s=1e-6 * self.run.max_time_us,
            rest_fraction=self.run.rest_fraction, dump_every=self.run.dump_every)


def _check_kind(scene: Scene) -> None:
    """Tables and dimension that the scene kind needs; materials exist and fit the physics."""
    kind = scene.scene.kind
    if scene.sequence is not None and kind != "sequence_2d":
        raise ValueError("a [sequence] table needs scene.kind = \"sequence_2d\"")
    if scene.sample is not None and kind != "sample_3d":
        raise ValueError("a [sample] table needs scene.kind = \"sample_3d\"")
    graded = scene.target.coarse_factor != 1 or scene.target.fine_depth_scales is not None
    isolated_sample = kind == "sample_3d" and (scene.sample is None or scene.sample.isolated)
    if graded and kind != "rhomboid_2d" and not isolated_sample:
        raise ValueError(f"target.coarse_factor and target.fine_depth_scales (a graded target) are available for "
                         f"scene.kind rhomboid_2d and the isolated impacts of sample_3d only (got {kind}"
                         f"{', sample.isolated = false' if kind == 'sample_3d' else ''}); remove them")
    band = scene.target.fine_depth_scales
    if kind == "sample_3d" and band is not None and band > ISOLATED_MAX_DEPTH_SCALES:
        raise ValueError(f"target.fine_depth_scales = {band:g}: an isolated impact's target is "
                         f"{ISOLATED_MAX_DEPTH_SCALES:g} crater scales deep; allowed [1, {ISOLATED_MAX_DEPTH_SCALES:g}]")
    if kind == "sequence_2d" and scene.target.boundary == "absorbing":
        raise ValueError("target.boundary = \"absorbing\" is not available for scene.kind sequence_2d yet "
                         "(allowed: held)")
    if kind == "sample_3d":
        # input_templates/isolated_3d.lmp.j2 has no kernel choice: refuse rather than ignore it
        if scene.physics.kernel != DEFAULT_KERNEL:
            raise ValueError(f"physics.kernel = \"{scene.physics.kernel}\" is not available for scene.kind "
                             f"sample_3d yet (allowed: {DEFAULT_KERNEL})")
        if scene.sample is None:
            raise ValueError("scene.kind sample_3d needs a [sample] table")
        if scene.target.dimension != 3:
            raise ValueError("scene.kind sample_3d: target.dimension must be 3")
        if not scene.sample.isolated and scene.sample.impact_area_um is None:
            raise ValueError("sample.isolated = false (overlapping impacts on one target) needs sample.impact_area_um "
                             "= [x, y], the area the impact points are spread over (um)")
        if scene.sample.isolated and (scene.target.width_um or scene.target.depth_um):
            raise ValueError("target.width_um and target.depth_um apply to overlapping impacts "
                             "(sample.isolated = false); isolated impacts size their targets automatically")
        if scene.target.materials_file is not None:
            raise ValueError("target.materials_file is not available for scene.kind sample_3d yet; "
                             "copy the material table into data/materials.toml")
        if scene.sample.source == "file" and scene.sample.file is None:
            raise ValueError("sample.source = \"file\" needs sample.file")
        if scene.sample.source == "file" and scene.sample.stratified:
            raise ValueError("sample.stratified applies to generated samples (sample.source = \"alumina\"); "
                             "a sample file's particles are read as written")
        from .materials import rigid_material, target_material

        rigid_material(scene.sample.material)
        target_material(scene.target.material).template_values(
            scene.physics.rate_model, scene.physics.thermal_softening, scene.physics.damage)
        return
    if scene.target.dimension != 2:
        raise ValueError(f"scene.kind {kind}: target.dimension must be 2")
    scene.impact().template_values()
    if kind == "sequence_2d":
        scene.sequence_spec()


MAX_SCENE_BYTES = 1_000_000


def _format(exc: ValidationError, source: str) -> str:
    lines = []
    for err in exc.errors():
        where = ".".join(str(p) for p in err["loc"]) or "(top level)"
        msg = err["msg"]
        if err["type"] == "extra_forbidden":
            msg = "unknown key (check the spelling; allowed keys are in docs/scenes.md)"
        got = err.get("input")
        shown = "" if isinstance(got, dict) or err["type"] in ("missing", "extra_forbidden") else f" (got {got!r})"
        lines.append(f"  {where}: {msg}{shown}")
    return f"{source}: invalid scene\n" + "\n".join(lines)


def scene_table(text: str, source: str = "scene") -> dict:
    """The TOML of a scene file as a dict, or a SceneError naming the file and the fault."""
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise SceneError(f"{source}: not valid TOML: {exc}") from None


def parse_scene(text: str, source: str = "scene") -> Scene:
    data = scene_table(text, source)
    try:
        scene = Scene(**data)
        _check_kind(scene)
    except ValidationError as exc:
        raise SceneError(_format(exc, source)) from None
    except ValueError as exc:
        raise SceneError(f"{source}: {exc}") from None
    return scene


def load_scene(path: str | Path) -> Scene:
    text = read_user_text(path, "scene", MAX_SCENE_BYTES, SceneError)
    return parse_scene(text, str(path))
