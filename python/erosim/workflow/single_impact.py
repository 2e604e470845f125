"""One rhomboid impact in 2D: prepare the run directory, run LAMMPS, measure the crater."""

from __future__ import annotations

import json
import math
import re
import resource
import subprocess
import time
from pathlib import Path

import numpy as np

from ..analysis.dumps import read_dump, read_table
from ..analysis.energy import energy_columns, max_drift_percent
from ..analysis.lammps_output import erodents_at_rest, memory_mb as memory_mb_of, mpi_ranks, read_thermo
from ..analysis.mechanism import crater_mechanism, cutting_fraction
from ..analysis.removal import anchor_ids, detached, initial_bonds
from ..analysis.store import write_results
from ..analysis.surface import (bridge_slits, crater_metrics_2d, far_field_level, height_map,
                                isolated_crater_metrics_3d, scan_limits, top_face_edges, top_face_profile)
from ..analysis.tumbling import tumbling
from ..atomic import atomic_path
from ..inputs.render import render, render_to
from ..launch.local import build_argv, child_environment, failure_message
from ..spec.rhomboid import CHECKPOINT_STEPS, RhomboidImpact
from . import checkpoint
from .rundir import versions, write_json_atomic


KIND = "rhomboid_2d"   # scene.json's kind of a rhomboid impact (2D, thin slice or full 3D)


def prepare(spec: RhomboidImpact, run_dir: Path, checkpoint_steps: int = CHECKPOINT_STEPS) -> Path:
    """Write scene.json, versions.json and the rendered in.lammps into run_dir (checkpoints every
    checkpoint_steps steps, 0: none)."""
    write_json_atomic(run_dir / "scene.json", {"kind": KIND, **spec.model_dump()})
    write_json_atomic(run_dir / "versions.json", versions())
    return render_to(spec.template_name(), spec.template_values(checkpoint_steps), run_dir / "in.lammps")


def load_spec(run_dir: Path) -> RhomboidImpact:
    """The specification prepare() wrote to scene.json."""
    data = json.loads((Path(run_dir) / "scene.json").read_text())
    return RhomboidImpact(**{k: v for k, v in data.items() if k != "kind"})


def run(run_dir: Path, nprocs: int = 1, progress: bool = True, max_time_s: float | None = None,
        script: str = "in.lammps") -> float:
    """Run a script of run_dir (stdout to lammps.out); returns the wall time in seconds."""
    log = _log_of(script)
    argv = build_argv(script, nprocs=nprocs, log_file=log, screen=True)
    finished_marker(run_dir, script).unlink(missing_ok=True)     # a rerun is not finished until it ends
    # the software LAMMPS runs with, read now: versions.json holds that of prepare(), and a member
    # of an ensemble may start hours later, after the plugin was rebuilt
    launched_with = versions()
    start = time.perf_counter()
    cpu_before = _children_cpu_seconds()
    with open(run_dir / "lammps.out", "a") as out:
        proc = subprocess.Popen(argv, cwd=run_dir, stdout=out, stderr=subprocess.STDOUT, env=child_environment())
        bar = None
        if progress:
            from tqdm import tqdm
            bar = tqdm(total=100, desc="impact", unit="%", bar_format="{l_bar}{bar}| {elapsed}<{remaining}")
        while proc.poll() is None:
            time.sleep(0.5)
            if bar is not None and max_time_s:
                frac = _simulated_fraction(run_dir / log, max_time_s)
                bar.n = min(99, int(100 * frac))
                bar.refresh()
        if bar is not None:
            bar.n = 100
            bar.close()
    if proc.returncode != 0:
        text = (run_dir / "lammps.out").read_text(errors="replace")
        raise RuntimeError(failure_message(run_dir, proc.returncode, text))
    wall = time.perf_counter() - start
    cpu = _children_cpu_seconds() - cpu_before
    # written only after LAMMPS exited cleanly: every output it wrote is complete and flushed
    write_json_atomic(finished_marker(run_dir, script),
                      {"script": script, "argv": argv, "nprocs": nprocs, "wall_seconds": wall, "cpu_seconds": cpu,
                       "versions": launched_with})
    checkpoint.remove_checkpoints(run_dir)        # the run has ended: nothing to continue from
    return wall


def resume(run_dir: Path, nprocs: int = 1, progress: bool = False) -> tuple[float, str]:
    """Continue a single impact whose LAMMPS run did not finish (prepare_resume) and run it.
    Returns the wall time of this launch and a sentence saying what it did."""
    script, how = prepare_resume(run_dir)
    wall = run(Path(run_dir), nprocs=nprocs, progress=progress, max_time_s=load_spec(run_dir).expected_duration_s(),
               script=script)
    return wall, how


def prepare_resume(run_dir: Path) -> tuple[str, str]:
    """The script that continues a single impact whose LAMMPS run did not finish, rendered but
    not run (a job script launches it with the scheduler's own launcher): the next part
    in.resume_<k>.lammps from the newest complete checkpoint, or in.lammps from the start where
    there is none or it may not be continued (continuation_refused; the old parts are removed).
    Returns the script's name and a sentence saying which."""
    run_dir = Path(run_dir)
    spec = load_spec(run_dir)
    latest = checkpoint.latest_checkpoint(run_dir)
    current = versions()
    change = continuation_refused(run_dir, spec, current) if latest is not None else None
    if latest is None or change is not None:
        why = "it has no complete checkpoint" if latest is None else f"its checkpoint cannot be continued: {change}"
        checkpoint.discard_resumed_parts(run_dir)
        checkpoint.remove_checkpoints(run_dir)
        if change is not None:          # the new start runs with the current software
            write_json_atomic(run_dir / "versions.json", current)
        return "in.lammps", f"ran again from the start ({why})"
    parts = checkpoint.resumed_parts(run_dir)
    k = (parts[-1] if parts else 0) + 1
    script = f"in.resume_{k}.lammps"
    values = spec.template_values(checkpoint.checkpoint_steps(run_dir), part=k, restart_file=latest.name,
                                  initial_energy=checkpoint.initial_total_energy(run_dir))
    render_to(spec.template_name(), values, run_dir / script)
    write_json_atomic(run_dir / f"versions.resume_{k}.json", current)
    return script, f"continued from {latest.name} as part {k} ({script})"


def continuation_refused(run_dir: Path, spec: RhomboidImpact, current: dict) -> str | None:
    """Why a later part may not continue this run's checkpoint with the software of `current`
    (versions()): the plugin or LAMMPS changed, or the template now renders another in.lammps
    (the parts would run different inputs); None when it may."""
    change = checkpoint.version_change(run_dir, current)
    if change is not None:
        return change
    script = Path(run_dir) / "in.lammps"
    if not script.is_file():
        return "it has no in.lammps (the run was never prepared to its end)"
    steps = checkpoint.checkpoint_steps(run_dir)
    if render(spec.template_name(), spec.template_values(steps)) != script.read_text():
        return f"{spec.template_name()} renders another in.lammps now than when the run started"
    return None


def lammps_finished(run_dir: Path) -> Path | None:
    """The finished marker of the run's latest part, None while that part has not ended cleanly."""
    marker = finished_marker(run_dir, checkpoint.last_script(run_dir))
    return marker if marker.is_file() else None


def _children_cpu_seconds() -> float:
    """User + system CPU of this process's finished children (LAMMPS, and mpiexec's ranks, once
    reaped).  The difference around one run is that run's CPU when the process runs one LAMMPS
    at a time, as `erosim run` and each ensemble worker do: on a shared machine the honest cost,
    where the wall time also counts the waiting for a core."""
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def cpu_seconds(run_dir: Path, script: str = "in.lammps") -> float | None:
    """The CPU seconds run() recorded for a finished script, None when the run predates it.  For
    a single impact resumed from checkpoints (script in.lammps): the sum over its parts, a part
    killed after its last checkpoint counted up to the step the next part started from, as its
    wall time then (thermo cpu) times its ranks; None when a finished part predates the record."""
    parts = checkpoint.resumed_parts(run_dir) if script == "in.lammps" else []
    if not parts:
        marker = finished_marker(run_dir, script)
        return json.loads(marker.read_text()).get("cpu_seconds") if marker.is_file() else None
    scripts = ["in.lammps"] + [f"in.resume_{k}.lammps" for k in parts]
    total = 0.0
    for i, name in enumerate(scripts):
        marker = finished_marker(run_dir, name)
        if marker.is_file():
            cpu = json.loads(marker.read_text()).get("cpu_seconds")
        elif i + 1 < len(scripts):
            cpu = _killed_part_cpu(run_dir, name, scripts[i + 1])
        else:
            cpu = None                    # the last part is still running, or was killed
        if cpu is None:
            return None
        total += cpu
    return total


def ranks(run_dir: Path) -> int | None:
    """The MPI ranks the run's latest finished part ran on, as run() recorded it; None where no
    part has finished.  CPU seconds depend on it: waiting ranks spin, and MPICH's spin counts."""
    marker = finished_marker(run_dir, checkpoint.last_script(run_dir))
    if not marker.is_file():
        marker = finished_marker(run_dir)
    return json.loads(marker.read_text()).get("nprocs") if marker.is_file() else None


def _log_of(script: str) -> str:
    """The log run() gives LAMMPS for a script of the run directory."""
    return "log.lammps" if script == "in.lammps" else f"log.{Path(script).stem}.lammps"


def part_logs(run_dir: Path) -> list[Path]:
    """The logs of the run's parts, in order: in.lammps's, then each resumed part's."""
    scripts = ["in.lammps"] + [f"in.resume_{k}.lammps" for k in checkpoint.resumed_parts(run_dir)]
    return [Path(run_dir) / _log_of(s) for s in scripts]


def _killed_part_cpu(run_dir: Path, script: str, next_script: str) -> float | None:
    """Wall time x ranks of a killed part up to the first step of the part that continued it
    (the work after that was recomputed), from the thermo 'cpu' column of the two logs."""
    mine, after = read_thermo(run_dir / _log_of(script)), read_thermo(run_dir / _log_of(next_script))
    if not mine or not after or "CPU" not in mine[-1] or not len(after[0].get("Step", [])):
        return None
    steps, wall = mine[-1]["Step"], mine[-1]["CPU"]
    upto = steps <= after[0]["Step"][0]
    if not upto.any():
        return None
    ranks = mpi_ranks(run_dir / _log_of(script))
    return float(wall[upto][-1]) * ranks if ranks else None


def memory_mb(run_dir: Path) -> float | None:
    """The largest memory LAMMPS reported over the run's parts (lammps_output.memory_mb), None
    when no log has the line."""
    found = [memory_mb_of(log) for log in part_logs(run_dir) if log.is_file()]
    found = [m for m in found if m is not None]
    return max(found) if found else None


def rest_time_s(run_dir: Path) -> float | None:
    """When the erodent came to rest in contact (fix erodent at_rest) over the run's parts, in s;
    None where it did not (it left, or the run met its time limit)."""
    found = {}
    for log in part_logs(run_dir):
        found.update(erodents_at_rest(log))
    return found[min(found)][1] if found else None


def finished_marker(run_dir: Path, script: str = "in.lammps") -> Path:
    """The file run() writes once LAMMPS has run `script` to its end."""
    stem = Path(script).stem
    return run_dir / ("lammps.finished.json" if script == "in.lammps" else f"lammps.{stem}.finished.json")


def _simulated_fraction(log: Path, max_time_s: float) -> float:
    """Progress from the last thermo line (simulated time over the time limit)."""
    try:
        lines = log.read_text(errors="replace").splitlines()[-5:]
    except OSError:
        return 0.0
    for line in reversed(lines):
        words = line.split()
        if len(words) >= 2 and re.fullmatch(r"\d+", words[0]):
            try:
                return float(words[1]) / max_time_s
            except ValueError:
                return 0.0
    return 0.0


def analyze(run_dir: Path) -> dict:
    """Crater, rebound and tumbling of a finished run; writes summary.json and plots."""
    spec = load_spec(run_dir)
    dx = spec.spacing_m
    initial = read_dump(run_dir / "target_initial.dump")     # complete, or TornDump naming the file
    final = read_dump(run_dir / "target_final.dump")
    traj = _trajectory(run_dir)
    base_ids = anchor_ids(initial[:, 0].astype(int), initial[:, 3], dx, spec.fine_depth() if spec.graded else None)
    # a slice's layers stand for the same section (removal links them in x, y); in full 3D the
    # links run in space (x, y, z: the last column of both dumps)
    removal_columns = [2, 3, -1] if spec.whole_thickness else [2, 3]
    bonds = initial_bonds(initial[:, 0], initial[:, removal_columns], dx)
    removed, _ = detached(final[:, removal_columns], final[:, 8], np.isin(final[:, 0].astype(int), base_ids), dx,
                          ids=final[:, 0], bonds=bonds)
    removed_count = int(removed.sum())
    original = float(initial[:, 3].max() + 0.5 * dx)
    half = 0.5 * spec.target_size()[0]
    # the profilometer sees the target after detached material (chips, fragments) has left,
    # over its top face as it stands at the end; in full 3D the profile, its level and the
    # crater area are those of the middle section (the two layers about z = 0)
    kept = final[~removed]
    section_initial, section = initial, kept
    if spec.whole_thickness:
        section_initial = initial[np.abs(initial[:, -1]) < dx]
        section = kept[np.abs(kept[:, -1]) < dx]
    centres, profile = _section_profile(section_initial, section, dx, half)
    profile, slits = bridge_slits(profile, dx)
    # level on the undisturbed far field, as a profilometer scan is levelled
    surface = far_field_level(centres, profile)
    m = crater_metrics_2d(centres, profile, surface, tolerance=0.02 * dx)
    # crater and pile-up volumes: the section times the thickness, or (full 3D) the height map
    crater_volume, pileup_volume = m["crater_area"] * spec.thickness_m, m["pileup_area"] * spec.thickness_m
    depth, lip, rims, whole = m["depth"], m["lip_height"], (m["lip_left_height"], m["lip_right_height"]), {}
    if spec.whole_thickness:
        # depth and lip are the largest anywhere (the measured quantities' definition): in full
        # 3D the trench need not be deepest in its middle; the section's stay beside them
        whole = _whole_thickness_crater(initial, kept, spec, surface)
        crater_volume, pileup_volume = whole.pop("crater_volume"), whole.pop("pileup_volume")
        depth, lip, rims = _deepest_section(initial, kept, spec, surface)
        whole.update({"depth_mid_section_um": 1e6 * m["depth"], "lip_mid_section_um": 1e6 * m["lip_height"]})
    v_in = traj[0][6:9]
    v_out, w_out = traj[-1][6:9], traj[-1][11]
    # the front rim is the one the erodent flies towards (+x at normal incidence)
    rear, front = rims if v_in[0] >= 0.0 else rims[::-1]
    turn = tumbling(traj[:, 1], traj[:, 11], np.hypot(traj[:, 16], traj[:, 17]), v_in[0], spec.speed_mps,
                    0.5 * spec.long_diagonal_m)
    rebound_speed = float(math.hypot(v_out[0], v_out[1]))
    rest = rest_time_s(run_dir)
    summary = {
        "depth_um": 1e6 * depth,
        "lip_um": 1e6 * lip,
        "lip_front_um": 1e6 * front,
        "lip_rear_um": 1e6 * rear,
        "crater_area_um2": 1e12 * m["crater_area"],
        "crater_volume_mm3": 1e9 * crater_volume,
        "pileup_volume_mm3": 1e9 * pileup_volume,
        **whole,
        "rebound_speed_mps": rebound_speed,
        "rebound_angle_deg": float(math.degrees(math.atan2(v_out[1], abs(v_out[0])))) if rebound_speed > 0 else None,
        "final_spin_rad_per_s": float(w_out),
        "tumbling": turn["tumbling"],
        "rotation_during_impact_deg": turn["rotation_deg"],
        "primary_spin_change_rad_per_s": turn["primary_spin_change_rad_per_s"],
        "contact_episodes": turn["contact_episodes"],
        "rebound_tumbling": turn["rebound_tumbling"],
        "peak_spin_rad_per_s": turn["peak_spin_rad_per_s"],
        "failed_particles": int((final[:, 8] >= 1.0).sum()),
        "removed_particles": removed_count,
        "particles": int(len(final)),
        "spacing_um": 1e6 * dx,
        "far_field_offset_um": 1e6 * (surface - original),
        "crater_width_um": 1e6 * m["crater_width"],
        "slits_bridged": slits,
        "memory_mb": memory_mb(run_dir),
        # lodged: the run ended with the erodent in contact and almost still (its "rebound" is that state)
        "erodent_at_rest": rest is not None,
        "at_rest_time_us": None if rest is None else 1e6 * rest,
    }
    energy = energy_columns(run_dir)
    if energy:
        summary["energy_drift_percent"] = max_drift_percent(energy["v_etot"])
    summary.update(_removal_by_mechanism(run_dir, spec))
    crater_mass = spec.material().density * crater_volume
    summary["cutting_fraction"] = cutting_fraction(1e-6 * summary["removed_chip_mg"], crater_mass)
    summary["mechanism"] = crater_mechanism(summary["removal_mechanism"], summary["cutting_fraction"])
    write_results(run_dir / "results.h5", KIND, summary, (centres, profile), surface, traj, energy)
    _plot(run_dir, centres, profile, surface, final[np.abs(final[:, -1]) < dx] if spec.whole_thickness else final,
          traj, spec, summary)
    _plot_energy(run_dir)
    # last: a summary.json means the whole analysis is done (erosim run --resume relies on it)
    write_json_atomic(run_dir / "summary.json", summary)
    return summary


def _section_profile(initial: np.ndarray, final: np.ndarray, dx: float, half: float) -> tuple[np.ndarray, np.ndarray]:
    """The profile of dump rows (id, type, x, y, ...) over their top face as it stands, the scan's
    edges from the initial rows of the same section."""
    edges = top_face_edges(initial[:, 0].astype(int), initial[:, 2:4], dx)
    return top_face_profile(edges, final[:, 0].astype(int), final[:, 2:4], dx, -half, half)


def _deepest_section(initial: np.ndarray, kept: np.ndarray, spec, surface: float) -> tuple[float, float, tuple]:
    """Depth, lip height and the two rims' heights (-x, +x; m) of a full 3D run: the largest over
    the sections x-y through each particle layer along z, each measured as the 2D rungs' profile is (the stylus of
    erosim.analysis.surface.surface_profile), so that the rungs read a crater by the same rule;
    the trench need not be deepest in its middle."""
    dx = spec.spacing_m
    half = 0.5 * spec.target_size()[0]
    depth = lip = left = right = 0.0
    for z in np.unique(np.round(initial[:, -1] / dx - 0.5)):
        centre = (z + 0.5) * dx
        ini = initial[np.abs(initial[:, -1] - centre) < 0.5 * dx]
        now = kept[np.abs(kept[:, -1] - centre) < 0.5 * dx]
        if len(now) < 2:
            continue
        centres, profile = _section_profile(ini, now, dx, half)
        profile, _ = bridge_slits(profile, dx)
        m = crater_metrics_2d(centres, profile, surface, tolerance=0.02 * dx)
        depth, lip = max(depth, m["depth"]), max(lip, m["lip_height"])
        left, right = max(left, m["lip_left_height"]), max(right, m["lip_right_height"])
    return depth, lip, (left, right)


def _whole_thickness_crater(initial: np.ndarray, kept: np.ndarray, spec, surface: float) -> dict:
    """Crater and pile-up volumes (m^3) of a full 3D run from its height map over x and z (the
    vertical is y), against the section's far-field level; and the crater's length along z,
    the trench's (um)."""
    dx = spec.spacing_m
    half_x, half_z = 0.5 * spec.target_size()[0], 0.5 * spec.target_length_z()

    def columns(rows: np.ndarray) -> np.ndarray:      # x, z (the dumps' last column), then y, the vertical
        return rows[:, [2, rows.shape[1] - 1, 3]]

    edges = top_face_edges(initial[:, 0].astype(int), columns(initial), dx)
    (x0, x1), (z0, z1) = scan_limits(edges, kept[:, 0].astype(int), columns(kept), dx,
                                     [(-half_x, half_x), (-half_z, half_z)])
    _, _, heights = height_map(kept[:, 2], kept[:, -1], kept[:, 3], dx, (x0, x1, z0, z1))
    m = isolated_crater_metrics_3d(heights, surface, dx, tolerance=0.02 * dx)
    return {"crater_volume": m["crater_volume"], "pileup_volume": m["pileup_volume"],
            "crater_length_um": 1e6 * m["crater_extent"][1]}


def _trajectory(run_dir: Path) -> np.ndarray:
    """The erodent's trajectory rows over every part of the run (erodent.txt, erodent.<k>.txt)."""
    from ..analysis.erodents import read_trajectories, trajectory_files

    files = trajectory_files(run_dir)
    last = read_table(files[-1])           # the last part complete (read_table names a torn file)
    if len(files) == 1:
        return last
    (rows,) = read_trajectories(files).values()
    return rows


def _removal_by_mechanism(run_dir, spec):
    """Removed mass by mechanism (chip, lip, pry-out) from the fragment attribution."""
    from .single_fragments import single_impact_fragments

    return single_impact_fragments(run_dir, spec)


def _plot_energy(run_dir):
    """energy.png: the energy balance and the drift of the total (erosim.analysis.plots)."""
    from ..analysis.energy import energy_histories
    from ..analysis.plots import energy_balance

    histories = energy_histories(run_dir)
    if histories:
        energy_balance(histories, run_dir / "energy.png")


def _plot(run_dir, centres, profile, surface, final, traj, spec, summary):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    sel = np.abs(centres) < 2.0e-3
    fig, ax = plt.subplots(figsize=(7, 3))
    ax.plot(1e3 * centres[sel], 1e6 * (profile[sel] - surface), lw=1.5, label="profile")
    ax.axhline(0.0, color="0.5", lw=0.8, ls="--", label="original surface")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("height (um)")
    ax.set_title(f"crater depth {summary['depth_um']:.0f} um, lip {summary['lip_um']:.0f} um")
    ax.legend(loc="lower right", fontsize=8)
    fig.tight_layout()
    with atomic_path(run_dir / "profile.png") as tmp:       # no torn figure on a kill or a full disk
        fig.savefig(tmp, dpi=150, format="png")
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(7, 4))
    near = (np.abs(final[:, 2]) < 2.0e-3) & (final[:, 3] > surface - 1.2e-3)
    sc = ax.scatter(1e3 * final[near, 2], 1e3 * final[near, 3], c=final[near, 6], s=4, cmap="viridis", vmin=0.0)
    fig.colorbar(sc, ax=ax, label="plastic strain")
    ax.set_aspect("equal")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.set_title("target after the impact")
    fig.tight_layout()
    with atomic_path(run_dir / "target.png") as tmp:
        fig.savefig(tmp, dpi=150, format="png")
    plt.close(fig)
