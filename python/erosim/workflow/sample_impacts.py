"""Isolated 3D impacts of a particle sample (scene kind sample_3d), run as an ensemble.

Each particle of the sample hits its own small target (spec.isolated); the members run over a
local process pool, over MPI ranks (mpi4py) or as a scheduler job array, and resume like any
ensemble (workflow.ensemble).  ``statistics`` turns the member summaries into the distributions
and means the reference study reports (crater volume, crater depth, pile-up volume and height,
fraction tumbling forward)."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np

from ..analysis.sampling import standard_error_percent
from ..samples import powder, read_sample
from ..spec.isolated import IsolatedImpact, Piece
from ..spec.overlapping import OverlappingImpacts, SampleParticle
from ..spec.materials import rigid_material
from ..spec.scene import Scene
from . import isolated
from .rundir import write_json_atomic

QUANTITIES = ("crater_volume_um3", "depth_um", "pileup_volume_um3", "lip_um", "crater_area_um2",
              "rebound_speed_mps", "erosion_ratio")


def load_sample(scene: Scene, scene_dir: Path) -> dict:
    """The scene's sample: generated from its seed, or read from its file (relative to the scene)."""
    s = scene.sample
    if s.source == "alumina":
        return powder.generate(s.n_particles, s.seed, density=rigid_material(s.material).density, match=s.match,
                               stratified=s.stratified)
    # the project's strict reader: finite numbers, unique ids, closed convex pieces, mass = rho V
    try:
        sample = read_sample.load_sample((Path(scene_dir) / s.file).resolve()).model_dump()
    except read_sample.SampleError as exc:
        raise ValueError(f"sample.file {s.file}: {exc}") from None
    particles = sample["particles"]
    if len(particles) < s.n_particles:
        raise ValueError(f"sample.n_particles = {s.n_particles}, but {s.file} has only {len(particles)} particles")
    return sample


def sample_speeds(scene: Scene, n: int) -> np.ndarray:
    """The particles' speeds, normal about the mean from the seed (a stream apart from the
    shapes'), raised to at least a fifth of the mean."""
    s = scene.sample
    rng = np.random.default_rng([s.seed, 117])
    return np.clip(rng.normal(s.speed_mps, s.speed_sd_mps, n), 0.2 * s.speed_mps, None)


def member_specs(scene: Scene, sample: dict) -> list[IsolatedImpact]:
    """One isolated impact per particle (the first n_particles), speeds drawn from the seed."""
    s, t, p = scene.sample, scene.target, scene.physics
    particles = sample["particles"][: s.n_particles]
    speeds = sample_speeds(scene, len(particles))
    density = rigid_material(s.material).density
    specs = []
    for rec, speed in zip(particles, speeds):
        where = f"sample particle {rec.get('id')}"
        try:
            pieces = [Piece(**piece) for piece in rec["pieces"]]
            specs.append(IsolatedImpact(
                particle_id=rec["id"], pieces=pieces, orientation_quaternion=tuple(rec["orientation_quaternion"]),
                erodent_density=density, speed_mps=float(speed), alpha_deg=s.alpha_deg,
                target_material=t.material, spacing_m=1e-6 * t.spacing_um, boundary=t.boundary or "absorbing",
                **t.band(), friction=scene.contact.friction, contact_surface=scene.contact.surface,
                rate_model=p.rate_model, thermal_softening=p.thermal_softening, damage=p.damage,
                viscosity_alpha=p.viscosity_alpha, viscosity_beta=p.viscosity_beta, cfl=scene.run.cfl,
                max_time_s=1e-6 * s.max_time_us, rest_fraction=scene.run.rest_fraction, dump_every=s.dump_every))
        except (KeyError, TypeError, ValueError) as exc:
            raise ValueError(f"{where}: {exc}") from None
    return specs


def overlapping_spec(scene: Scene, sample: dict) -> OverlappingImpacts:
    """The overlapping impacts of the sample's first n_particles on one target (sample.isolated
    = false), speeds drawn from the seed as for the isolated impacts."""
    s, t, p = scene.sample, scene.target, scene.physics
    particles = sample["particles"][: s.n_particles]
    speeds = sample_speeds(scene, len(particles))
    members = []
    for rec, speed in zip(particles, speeds):
        try:
            members.append(SampleParticle(particle_id=rec["id"], pieces=[Piece(**piece) for piece in rec["pieces"]],
                                          orientation_quaternion=tuple(rec["orientation_quaternion"]),
                                          speed_mps=float(speed)))
        except (KeyError, TypeError, ValueError) as exc:
            raise ValueError(f"sample particle {rec.get('id')}: {exc}") from None
    size = None
    if t.width_um is not None or t.depth_um is not None:
        if t.width_um is None or t.depth_um is None:
            raise ValueError("overlapping impacts: give both target.width_um (the square surface's side) and "
                             "target.depth_um, or neither (sized automatically)")
        size = (1e-6 * t.width_um, 1e-6 * t.width_um, 1e-6 * t.depth_um)
    return OverlappingImpacts(
        particles=members, erodent_density=rigid_material(s.material).density, alpha_deg=s.alpha_deg,
        target_material=t.material, spacing_m=1e-6 * t.spacing_um, group_size=s.group_size, launch=s.launch,
        impact_area_m=tuple(1e-6 * a for a in s.impact_area_um), seed=s.seed, target_size_m=size,
        boundary=t.boundary or "absorbing",
        group_time_s=None if s.group_time_us is None else 1e-6 * s.group_time_us, dump_every=s.dump_every,
        friction=scene.contact.friction, contact_surface=scene.contact.surface, rate_model=p.rate_model,
        thermal_softening=p.thermal_softening,
        damage=p.damage, viscosity_alpha=p.viscosity_alpha, viscosity_beta=p.viscosity_beta, cfl=scene.run.cfl,
        rest_fraction=scene.run.rest_fraction)


def create(ensemble_dir: Path, scene: Scene, scene_file: Path) -> list[dict]:
    """Plan and prepare every member inside an (already created) run directory."""
    ensemble_dir = Path(ensemble_dir)
    sample = load_sample(scene, Path(scene_file).parent)
    if scene.sample.source == "file":
        shutil.copyfile(Path(scene_file).parent / scene.sample.file, ensemble_dir / "sample.json")
    else:
        write_json_atomic(ensemble_dir / "sample.json", sample)
    specs = member_specs(scene, sample)
    members = [{"member": k, "kind": isolated.KIND, "variations": {"particle_id": sp.particle_id,
                "speed_mps": sp.speed_mps}} for k, sp in enumerate(specs)]
    write_json_atomic(ensemble_dir / "plan.json", {"kind": "sample_3d", "scene": scene.model_dump(),
                                                   "members": members})
    for m, sp in zip(members, specs):
        d = ensemble_dir / f"member-{m['member']:04d}"
        d.mkdir(exist_ok=True)
        isolated.prepare(sp, d)
    return members


def statistics(summaries: list[dict]) -> dict:
    """Mean, standard deviation, standard error of the mean (percent of it), median and range of
    each crater quantity, and the fractions tumbling each way, removing material and embedded (at
    rest), over the members that finished."""
    out = {"members": len(summaries)}
    for q in QUANTITIES:
        vals = np.array([s[q] for s in summaries if s.get(q) is not None], dtype=float)
        if len(vals):
            out[q] = {"mean": float(vals.mean()), "sd": float(vals.std(ddof=1)) if len(vals) > 1 else 0.0,
                      "median": float(np.median(vals)), "min": float(vals.min()), "max": float(vals.max()),
                      "n": int(len(vals)), "se_percent": standard_error_percent(vals)}
    senses = [s.get("tumbling") for s in summaries]
    for sense in ("forward", "backward", "none"):
        out[f"fraction_tumbling_{sense}"] = senses.count(sense) / len(senses) if senses else None
    out["fraction_removing_material"] = (sum(1 for s in summaries if s.get("removed_particles", 0) > 0)
                                         / len(summaries)) if summaries else None
    # embedded in their craters when the run ended (fix erodent at_rest); summaries before it: not
    out["fraction_at_rest"] = (sum(1 for s in summaries if s.get("erodent_at_rest")) / len(summaries)
                               if summaries else None)
    return out


def plot_distributions(summaries: list[dict], path: Path, measured_depth_range_um=(3.0, 37.0)) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 4, figsize=(13, 3))
    for ax, q, label in zip(axes, ("crater_volume_um3", "depth_um", "pileup_volume_um3", "lip_um"),
                            ("crater volume (um^3)", "crater depth (um)", "pile-up volume (um^3)", "lip height (um)")):
        vals = [s[q] for s in summaries if s.get(q) is not None]
        ax.hist(vals, bins=max(5, int(np.sqrt(len(vals)))), color="C0")
        ax.set_xlabel(label)
        if q == "depth_um" and measured_depth_range_um:
            ax.axvspan(*measured_depth_range_um, color="C1", alpha=0.2, label="measured range")
            ax.legend(fontsize=7)
    axes[0].set_ylabel("impacts")
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return path


def finish(ensemble_dir: Path, results: dict) -> dict:
    """statistics.json and distributions.png from the members' summaries."""
    ensemble_dir = Path(ensemble_dir)
    summaries = [r["summary"] for _, r in sorted(results.items(), key=lambda kv: int(kv[0])) if "summary" in r]
    stats = statistics(summaries)
    stats["failed_members"] = sorted(int(k) for k, r in results.items() if "error" in r)
    # an unfinished sample (ensemble --reanalyze part way) says how far it got and which members
    planned = json.loads((ensemble_dir / "plan.json").read_text())["members"]
    stats["members_planned"] = len(planned)
    stats["member_ids"] = sorted(int(k) for k, r in results.items() if "summary" in r)
    write_json_atomic(ensemble_dir / "statistics.json", stats)
    if summaries:
        plot_distributions(summaries, ensemble_dir / "distributions.png")
    return stats
