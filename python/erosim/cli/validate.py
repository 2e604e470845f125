"""``erosim validate rhomboid CASES.csv``: every row of a CSV in the format of
data/rhomboid_impacts_al6061.csv set up, run (as an ensemble) and measured; per-row errors and
the mean absolute percentage error per quantity against the measured columns."""

from __future__ import annotations

import csv
import json
import math
import sys
import time
import typing
from dataclasses import dataclass
from pathlib import Path

from ..analysis.validation_report import (MODEL_SETTINGS, mape, model_setting, percent_error, rim_asymmetry_percent,
                                         reported_lip, stopped_figures, stopped_part_way)
from ..number_lists import parse_number_list
from ..spec.rhomboid import DEFAULT_LONG_DIAGONAL_M, FINE_DEPTH_SCALES, RhomboidImpact
from ..spec.target_physics import DEFAULT_CONTACT_SURFACE, ContactSurface
from ..workflow import single_impact
from ..workflow.rundir import new_run_dir, versions, write_json_atomic

MEASURED = {"depth_um": "depth_um", "lip_um": "lip_um"}


def add_parser(sub):
    p = sub.add_parser("validate", help="run measured cases and report errors")
    p.add_argument("kind", choices=["rhomboid"])
    p.add_argument("cases", help="CSV in the format of data/rhomboid_impacts_al6061.csv")
    p.add_argument("--fidelity", choices=["sph", "rigid-plastic"], default="sph",
                   help="rung of the fidelity ladder (docs/fidelity_ladder.md); rigid-plastic ignores the SPH options")
    p.add_argument("--spacing-um", type=float, default=40.0)
    p.add_argument("--dimension", type=int, choices=[2, 3], default=2,
                   help="2: plane strain; 3: a thin 3D slice periodic along z (the reference study's model)")
    p.add_argument("--slice-layers", type=int, default=4, help="particle layers across the 3D slice")
    p.add_argument("--out-of-plane", choices=["periodic", "free"], default="periodic",
                   help="with --dimension 3: periodic, a thin slice (plane strain); free, the particle's whole "
                        "thickness with free end faces on a target 4 crater scales longer each side (full 3D)")
    p.add_argument("--rate-model", choices=["reference", "cowper_symonds", "johnson_cook", "none"], default="reference",
                   help="reference: Cowper-Symonds where the material has it (the reference study's choice), "
                        "else the Johnson-Cook rate term")
    p.add_argument("--artificial-stress", type=float, default=0.0, metavar="EPS",
                   help="Gray-Monaghan-Swift artificial stress epsilon of the target, [0, 1]; 0: off (default). "
                        "Fine 2D spacings need it (docs/convergence_spacing.md: 0.3 from 20 um down)")
    p.add_argument("--contact-surface", choices=typing.get_args(ContactSurface), default=DEFAULT_CONTACT_SURFACE,
                   help="how fix erodent measures a target particle's distance outside the erodent: exact "
                        "(default; to its faces, edges and corners) or planes (its largest face-plane distance, "
                        "the rule of every report made before this setting was recorded; docs/fix_erodent.md)")
    p.add_argument("--coarse-factor", type=int, choices=[1, 2], default=1,
                   help="2: graded 2D targets, the spacing in a band at the surface (--fine-depth-scales deep) and "
                        "twice it below: a third to a half fewer particles and CPU seconds for the same crater depth and "
                        "area; lip heights at 10-20 um (rim flaps a column or two wide) moved by -35 to +1 %% "
                        "(docs/scenes.md, graded targets); 1: one spacing throughout (default)")
    p.add_argument("--fine-depth-scales", type=float, default=FINE_DEPTH_SCALES, metavar="K",
                   help=f"with --coarse-factor 2: the fine band's depth in crater scales (default {FINE_DEPTH_SCALES:g})")
    p.add_argument("--np", type=int, default=1, help="MPI ranks per run")
    p.add_argument("--workers", type=int, default=2, help="runs at a time")
    p.add_argument("--out", default="runs")
    p.add_argument("--materials", default=None,
                   help="extra material file (e.g. the fit.toml of erosim calibrate), searched before data/materials.toml")
    p.add_argument("--target-material", default=None,
                   help="target of every row, replacing the CSV's target column (default with --materials: the "
                        "material its [calibration] table names, if any)")
    p.add_argument("--resume", default=None, metavar="REPORT",
                   help="an earlier report of the same settings: its completed rows are kept, only the others "
                        "(failed, not run, or not in it) run; the new report names which rows came from it")
    p.add_argument("--points", default=None, metavar="LIST",
                   help="run these points (comma-separated numbers and ranges, e.g. 8,6,7 or 1-4), also where --resume has them; the other "
                        "rows are kept from --resume as they are there (complete, failed or still running, with "
                        "their run directories), else reported as not run; 'none' runs no row "
                        "(with --reanalyze: analyse the kept rows again, run nothing); the rows start in the order "
                        "given, so with fewer --workers than rows name the longest first (the report keeps the "
                        "file's order)")
    p.add_argument("--reanalyze", action="store_true",
                   help="with --resume: analyse the kept rows again from their run directories (where these "
                        "still exist) with this version's analysis, keeping their runs' CPU time")
    p.add_argument("-o", "--output", required=True, help="report (JSON)")


def read_cases(path: str | Path) -> list[dict]:
    """Rows with the required columns as numbers; optional h_mm, thickness_mm, target, erodent."""
    path = Path(path)
    with open(path, newline="") as fh:
        rows = list(csv.DictReader(line for line in fh if not line.lstrip().startswith("#")))
    required = ("point", "angularity_deg", "v_mps", "theta_deg", "alpha_deg")
    cases = []
    for k, row in enumerate(rows, start=1):
        for col in required:
            if row.get(col) in (None, ""):
                raise ValueError(f"{path}: row {k}: column '{col}' is missing or empty")
        try:
            case = {c: float(row[c]) for c in required}
        except ValueError as exc:
            raise ValueError(f"{path}: row {k}: {exc}") from None
        a = case["angularity_deg"]
        h = float(row["h_mm"]) if row.get("h_mm") else 1e3 * DEFAULT_LONG_DIAGONAL_M.get(a, float("nan"))
        if math.isnan(h):
            raise ValueError(f"{path}: row {k}: angularity {a} has no default long diagonal; add an h_mm column")
        case.update({"h_mm": h, "thickness_mm": float(row["thickness_mm"]) if row.get("thickness_mm") else 3.2,
                     "target": row.get("target") or "al6061_t6", "erodent": row.get("erodent") or "aisi_a2_tool_steel"})
        for m in ("depth_um", "lip_um", "rebound_mps"):
            try:
                case["measured_" + m] = float(row[m]) if row.get(m) not in (None, "") else None
            except ValueError:
                raise ValueError(f"{path}: row {k}: column '{m}' = {row[m]!r} is not a number") from None
        case["measured_mechanism"] = row.get("mechanism") or None
        cases.append(case)
    if not cases:
        raise ValueError(f"{path}: no rows")
    return cases


def apply_materials(cases: list[dict], materials: str | None, target_name: str | None) -> list[dict]:
    """Rows with the target replaced (target_name) and an extra material file to search first."""
    from ..spec.materials import _load

    if materials is None and target_name is None:
        return cases
    if materials is not None:
        path = Path(materials).resolve()
        data = _load(path)
        if target_name is None:
            target_name = data.get("calibration", {}).get("material")
            if target_name is None and not any(c["target"] in data for c in cases):
                raise ValueError(f"--materials {materials}: none of the rows' targets "
                                 f"({', '.join(sorted({c['target'] for c in cases}))}) is in it and it has no "
                                 f"[calibration] table naming one; give --target-material (it has: {', '.join(sorted(data))})")
        if target_name is not None and target_name not in data:
            raise ValueError(f"--target-material {target_name}: not in {materials}; it has: {', '.join(sorted(data))}")
        materials = str(path)
    out = []
    for case in cases:
        case = dict(case, materials_file=materials)
        if target_name is not None:
            case["target"] = target_name
        out.append(case)
    return out


@dataclass(frozen=True)
class SphRung:
    """The SPH model every row of a validation runs (the command line's model options)."""

    spacing_um: float
    dimension: int = 2
    slice_layers: int = 4
    out_of_plane: str = "periodic"        # 3D: periodic slice, or the whole thickness ("free")
    rate_model: str = "reference"
    artificial_stress: float = 0.0
    contact_surface: str = DEFAULT_CONTACT_SURFACE
    coarse_factor: int = 1                # 2: graded targets (RhomboidImpact.coarse_factor)
    fine_depth_scales: float = FINE_DEPTH_SCALES

    @classmethod
    def from_args(cls, args) -> "SphRung":
        return cls(args.spacing_um, args.dimension, args.slice_layers, getattr(args, "out_of_plane", "periodic"),
                   args.rate_model, getattr(args, "artificial_stress", 0.0),
                   getattr(args, "contact_surface", DEFAULT_CONTACT_SURFACE), getattr(args, "coarse_factor", 1),
                   getattr(args, "fine_depth_scales", FINE_DEPTH_SCALES))

    def settings(self) -> dict:
        """The report's settings of the model (None where they do not apply)."""
        return {"spacing_um": self.spacing_um, "dimension": self.dimension,
                "slice_layers": self.slice_layers if self.dimension == 3 and self.out_of_plane == "periodic" else None,
                "out_of_plane": self.out_of_plane if self.dimension == 3 else None,
                "rate_model": self.rate_model, "artificial_stress": self.artificial_stress,
                "contact_surface": self.contact_surface, "coarse_factor": self.coarse_factor,
                "fine_depth_scales": self.fine_depth_scales if self.coarse_factor != 1 else None}


def _spec(case: dict, rung: SphRung) -> RhomboidImpact:
    """The reference settings (Cowper-Symonds, thermal softening, JC damage, mu = 0.1), falling
    back to the JC rate term and no damage for materials without those data (OFHC copper)."""
    from ..spec.materials import material_file, rigid_material, target_material

    m = target_material(case["target"], material_file(case["target"], case.get("materials_file")))
    rate_model = rung.rate_model
    if rate_model == "reference":
        rate_model = "cowper_symonds" if m.cowper_symonds else "johnson_cook"
    return RhomboidImpact(materials_file=case.get("materials_file"), rate_model=rate_model,
                          damage=m.johnson_cook_failure is not None, angularity_deg=case["angularity_deg"],
                          long_diagonal_m=1e-3 * case["h_mm"],
                          thickness_m=1e-3 * case["thickness_mm"], speed_mps=case["v_mps"],
                          alpha_deg=case["alpha_deg"], theta_deg=case["theta_deg"],
                          erodent_density=rigid_material(case["erodent"]).density, target_material=case["target"],
                          spacing_m=1e-6 * rung.spacing_um, dimension=rung.dimension, slice_layers=rung.slice_layers,
                          out_of_plane=rung.out_of_plane, artificial_stress=rung.artificial_stress,
                          contact_surface=rung.contact_surface, coarse_factor=rung.coarse_factor,
                          **({"fine_depth_scales": rung.fine_depth_scales} if rung.coarse_factor != 1 else {}))


def _run_case(run_dir: str, case: dict, rung: SphRung, nprocs: int, continued: bool = False) -> dict:
    """Run one row in run_dir, prepared by main(), and analyse it; continued: run_dir holds this
    row's unfinished run (continuable_run_dir), which goes on from its newest checkpoint, or is
    only analysed where its LAMMPS run had finished."""
    run_dir = Path(run_dir)
    t0 = time.process_time()
    if not continued:
        wall = single_impact.run(run_dir, nprocs=nprocs, progress=False)
    elif single_impact.lammps_finished(run_dir) is None:
        wall, how = single_impact.resume(run_dir, nprocs=nprocs, progress=False)
        print(f"point {int(case['point'])}: {run_dir}: {how}", flush=True)
    else:
        wall = None                       # finished before: its recorded wall time
    return _analysed_row(run_dir, case, wall, nprocs, t0)


def continuable_run_dir(row: dict | None, spec: RhomboidImpact) -> Path | None:
    """The run directory of an unfinished row of an earlier report that this row can go on with:
    the same scene, written by this plugin and LAMMPS, and either finished (only its analysis
    was lost) or holding a complete checkpoint; None otherwise (the row runs afresh)."""
    from ..workflow import checkpoint

    run_dir = Path(row["run_dir"]) if row and row.get("run_dir") else None
    if run_dir is None or not (run_dir / "scene.json").is_file():
        return None
    try:
        same_scene = single_impact.load_spec(run_dir) == spec
    except (OSError, ValueError):
        return None
    if not same_scene:
        return None
    # finished: only its analysis is missing, so nothing more runs and its input need not be what
    # the template renders now
    if single_impact.lammps_finished(run_dir) is not None:
        return run_dir
    if single_impact.continuation_refused(run_dir, spec, versions()) is not None:
        return None
    return run_dir if checkpoint.latest_checkpoint(run_dir) is not None else None


def _analysed_row(run_dir: Path, case: dict, wall: float | None, nprocs: int, t0: float) -> dict:
    """The report row of a finished run, analysed now (t0: process time before the run)."""
    s = single_impact.analyze(run_dir)
    if wall is None:                      # a run analysed again: its wall time as the run recorded it
        marker = single_impact.finished_marker(run_dir)
        wall = json.loads(marker.read_text()).get("wall_seconds", 0.0) if marker.is_file() else 0.0
    return {"point": int(case["point"]), "depth_um": s["depth_um"], "lip_um": reported_lip(s["lip_um"]),
            "lip_front_um": s.get("lip_front_um"), "lip_rear_um": s.get("lip_rear_um"),
            "crater_area_um2": s["crater_area_um2"], "crater_volume_mm3": s["crater_volume_mm3"],
            "rebound_speed_mps": s["rebound_speed_mps"], "rebound_angle_deg": s["rebound_angle_deg"],
            "tumbling": s["tumbling"], "erodent_at_rest": s["erodent_at_rest"],
            "primary_spin_change_rad_per_s": s["primary_spin_change_rad_per_s"],
            "rotation_during_impact_deg": s["rotation_during_impact_deg"], "rebound_tumbling": s["rebound_tumbling"],
            "mechanism": s["mechanism"], "removed_particles": s["removed_particles"],
            "removed_mass_mg": s["removed_mass_mg"], "cutting_fraction": s["cutting_fraction"],
            # the CPU the LAMMPS ranks used (wall x ranks only where a run predates that record), plus
            # this process's analysis: wall time would charge a shared machine's waiting to the rung
            "cpu_s": (single_impact.cpu_seconds(run_dir) or wall * nprocs) + (time.process_time() - t0),
            "wall_s": wall, "ranks": single_impact.ranks(run_dir), "particles": s["particles"],
            "memory_mb": s["memory_mb"],
            "run_dir": str(run_dir)}


def main(args) -> int:
    from concurrent.futures import ProcessPoolExecutor, as_completed

    cases = apply_materials(read_cases(args.cases), getattr(args, "materials", None),
                            getattr(args, "target_material", None))
    if getattr(args, "fidelity", "sph") == "rigid-plastic":
        given = [o for o, a in (("--resume", "resume"), ("--points", "points"), ("--reanalyze", "reanalyze"))
                 if getattr(args, a, None)]
        if given:
            raise ValueError(f"{', '.join(given)}: for the SPH rungs only; the rigid-plastic rung runs every row "
                             "in about a second")
        return _main_rigid_plastic(args, cases)
    rung = SphRung.from_args(args)
    if not 0.0 <= rung.artificial_stress <= 1.0:
        raise ValueError(f"--artificial-stress {rung.artificial_stress}: must lie in [0, 1] (0: off)")
    if rung.out_of_plane == "free" and rung.dimension != 3:
        raise ValueError(f"--out-of-plane free: needs --dimension 3 (got {rung.dimension}): 2D is plane strain")
    for case in cases:
        _spec(case, rung).template_values()  # all valid first
    settings = {"fidelity": "sph", **rung.settings(),
                "thermal_softening": True, "damage": True,
                "friction": 0.1, "cases": str(args.cases), "versions": versions(),
                **_material_settings(cases)}
    kept, unfinished, notes = {}, {}, None
    if getattr(args, "resume", None):
        old = read_report(args.resume)
        # the earlier report's notes describe the rows it keeps: carried over, to be edited
        notes = old.get("notes")
        kept = resumed_rows(old, args.resume, settings, cases, getattr(args, "materials", None),
                            getattr(args, "target_material", None))
        # the earlier report's unfinished rows, whose run directories may go on from a checkpoint
        unfinished = {int(r["point"]): r for r in old["rows"]
                      if r.get("point") is not None and int(r["point"]) not in kept}
    by_point = {int(c["point"]): c for c in cases}
    if getattr(args, "reanalyze", False):
        if not kept:
            raise ValueError("--reanalyze: needs --resume REPORT with completed rows")
        kept = {point: reanalysed_row(row, by_point[point]) for point, row in kept.items()}
    selected = parse_points(args.points, cases) if getattr(args, "points", None) else None
    # --points names the rows to run, in the order they start (a kept row among them runs again);
    # without it, every row not kept, in the file's order
    todo = ([by_point[p] for p in selected] if selected is not None
            else [c for c in cases if int(c["point"]) not in kept])
    if kept:
        settings["resumed_from"] = str(args.resume)
    rows_run: dict[int, dict] = {}
    to_run = {int(c["point"]) for c in todo}
    if getattr(args, "reanalyze", False):
        # the earlier report's stopped rows that do not run again: measured anew at their last frame
        unfinished = {point: (with_last_frame(row) if point not in to_run and stopped_part_way(row) else row)
                      for point, row in unfinished.items()}

    def assemble(pending: str) -> dict:
        """The report of the rows run so far and the kept ones; `pending` names a row still to run."""
        def row_of(case: dict) -> dict:
            point = int(case["point"])
            if point in rows_run or point in kept:
                return rows_run.get(point) or kept[point]
            if point in to_run:       # names its run directory: a later --resume continues it
                return failed_row(case, dirs.get(point), RuntimeError(pending))
            if unfinished.get(point, {}).get("error"):   # failed or still running in the earlier
                return unfinished[point]                  # report: as it was, its run directory named
            return failed_row(case, None, RuntimeError("not run: not among --points"))

        report = _report(cases, [row_of(c) for c in cases], settings)
        return {**report, "notes": notes} if notes else report

    dirs: dict[int, Path] = {}
    continued: set[int] = set()
    if todo:
        for case in todo:
            point = int(case["point"])
            spec = _spec(case, rung)
            if (found := continuable_run_dir(unfinished.get(point), spec)) is not None:
                dirs[point] = found
                continued.add(point)
                print(f"point {point}: continuing {found}", flush=True)
        fresh = [c for c in todo if int(c["point"]) not in continued]
        root = new_run_dir(args.out, "validate-rhomboid") if fresh else None
        # every fresh row's input is rendered now, before the first row runs: a template edited
        # during a long validation then changes no row of it
        for case in fresh:
            d = root / f"point-{int(case['point']):03d}"
            d.mkdir()
            single_impact.prepare(_spec(case, rung), d)
            dirs[int(case["point"])] = d
        # a report before any row has finished: killed even then, it names each row's run
        # directory, from which --resume REPORT goes on
        write_json_atomic(args.output, assemble("not run: still running when this report was written"))
        print(f"{len(todo)} row(s) to run; `erosim status {args.output}` shows where each stands", flush=True)
        with ProcessPoolExecutor(max_workers=max(1, args.workers)) as pool:
            futures = {pool.submit(_run_case, str(dirs[int(c["point"])]), c, rung, args.np,
                                   int(c["point"]) in continued): c
                       for c in todo}
            for fut in as_completed(futures):
                case = futures[fut]
                point = int(case["point"])
                try:
                    rows_run[point] = fut.result()
                except Exception as exc:      # one failed row must not lose the others: record it
                    rows_run[point] = with_last_frame(failed_row(case, dirs[point], exc))
                # the report so far after every row: a killed validation keeps its finished rows
                # (erosim validate ... --resume REPORT runs the rest)
                write_json_atomic(args.output, assemble("not run: still running when this report was written"))
                print(f"point {point} finished ({len(rows_run)} of {len(todo)}); report so far {args.output}",
                      flush=True)
    report = assemble("not run")
    write_json_atomic(args.output, report)
    _print(report, args.output)
    # the rows this command ran and that failed (a row carried over from --resume is not its failure)
    failed = [r for r in report["rows"] if r.get("error") and r.get("point") in rows_run]
    for r in failed:
        print(f"erosim validate: point {r['point']} failed ({r['error']}); see {r['run_dir']} (`erosim analyze "
              f"{r['run_dir']} --last-frame` measures it as it stood at its last dump)", file=sys.stderr)
    return 1 if failed else 0


# what a row of the report carries; a failed row has each of them None
ROW_KEYS = ("depth_um", "lip_um", "lip_front_um", "lip_rear_um", "crater_area_um2", "crater_volume_mm3",
            "rebound_speed_mps", "rebound_angle_deg", "tumbling", "primary_spin_change_rad_per_s",
            "rotation_during_impact_deg", "rebound_tumbling", "mechanism", "removed_particles", "removed_mass_mg", "cutting_fraction", "cpu_s", "wall_s", "particles")


# settings that must agree for a row of an earlier report to be kept (versions may differ: the
# kept rows carry theirs)
RESUME_SETTINGS = MODEL_SETTINGS


def read_report(report_path: str | Path) -> dict:
    """An earlier validate report, refused unless it has its settings and rows."""
    try:
        old = json.loads(Path(report_path).read_text())
        if not isinstance(old["settings"], dict) or not isinstance(old["rows"], list):
            raise TypeError("settings or rows of the wrong type")
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise ValueError(f"--resume {report_path}: not a readable validate report ({exc})") from None
    return old


def resumed_rows(old: dict, report_path: str | Path, settings: dict, cases: list[dict], materials: str | None = None,
                 target_material: str | None = None) -> dict[int, dict]:
    """The completed rows of an earlier report (read_report of report_path), by point, for the
    cases whose inputs match.
    materials, target_material: this run's --materials/--target-material; the earlier report's
    cases pass through the same mapping (apply_materials), else a mapped target would differ from
    its CSV's target column and drop every row without a word.

    Refused when a setting differs (naming it), so rows of different models never share a report.
    A row is kept when it has no error and its case's inputs (speed, angles, shape) are unchanged;
    it keeps the versions it ran with under ``versions``."""
    old_settings, old_rows = old["settings"], old["rows"]
    for key in RESUME_SETTINGS:
        if model_setting(old_settings, key) != model_setting(settings, key):
            raise ValueError(f"--resume {report_path}: setting '{key}' is {model_setting(old_settings, key)!r} there "
                             f"but {model_setting(settings, key)!r} here; rerun without --resume, or with the same "
                             "settings")
    by_point = {int(c["point"]): c for c in cases}
    old_cases = {}
    try:
        old_read = apply_materials(read_cases(old_settings["cases"]), materials, target_material)
        old_cases = {int(c["point"]): c for c in old_read}
    except (OSError, ValueError, KeyError):
        pass                              # the old case file is gone: the row's own measured values are checked
    kept = {}
    for row in old_rows:
        point = row.get("point")
        if row.get("error") or point not in by_point or row.get("depth_um") is None:
            continue
        case = by_point[point]
        if point in old_cases and any(old_cases[point][k] != case[k] for k in INPUT_COLUMNS):
            continue
        if row.get("measured_depth_um") != case["measured_depth_um"]:
            continue
        kept[point] = {**row, "versions": row.get("versions") or old_settings.get("versions")}
    return kept


def parse_points(text: str, cases: list[dict]) -> list[int]:
    """The point numbers of --points ("8,6,7", "1-4,6") in the order given (a repeat dropped),
    each one a point of the case file; "none" runs no row (with --resume --reanalyze: the kept
    rows through this version's analysis, nothing run)."""
    if text.strip().lower() == "none":
        return []
    return parse_number_list(text, "--points", (int(c["point"]) for c in cases), "points of the case file")


def reanalysed_row(row: dict, case: dict) -> dict:
    """A kept row analysed again from its run directory (the analysis may have changed since);
    taken as it is, marked ``reanalysed: false``, where the directory or its final dump is gone."""
    run_dir = Path(row.get("run_dir") or "")
    if not (run_dir / "target_final.dump").is_file():
        return {**row, "reanalysed": False}
    fresh = _analysed_row(run_dir, case, row.get("wall_s"), 1, time.process_time())
    # the run's CPU stays what it was; this analysis is not part of the rung's cost
    return {**fresh, "cpu_s": row.get("cpu_s"), "versions": row.get("versions"), "reanalysed": True,
            "reanalysed_with": versions()}


# what defines a row's run: a kept row must have had the same
INPUT_COLUMNS = ("angularity_deg", "v_mps", "theta_deg", "alpha_deg", "h_mm", "thickness_mm", "target", "erodent")


def failed_row(case: dict, run_dir: Path, exc: Exception) -> dict:
    """The report row of a case whose run or analysis failed: its error and run directory, every
    quantity None (so MAPE and counts skip it)."""
    return {"point": int(case["point"]), **{k: None for k in ROW_KEYS}, "error": str(exc) or type(exc).__name__,
            "run_dir": None if run_dir is None else str(run_dir)}


def with_last_frame(row: dict) -> dict:
    """A failed row with its run measured as it stood at its last dump (``last_frame``,
    erosim.workflow.last_frame.partial_figures) where it stopped part way; the row's own
    quantities stay None, so a run cut short never enters the means."""
    from ..workflow.last_frame import partial_figures

    figures = partial_figures(row.get("run_dir"))
    if figures is None:
        return {k: v for k, v in row.items() if k != "last_frame"}
    return {**row, "last_frame": figures}


def _report(cases: list[dict], rows: list[dict], settings: dict) -> dict:
    """Per-row errors against the measured columns, MAPE per quantity, mechanisms right; a
    stopped row's last-frame figures get their errors too (outside the means)."""
    for case, row in zip(cases, rows):
        for m in ("depth_um", "lip_um"):
            meas, pred = case["measured_" + m], row[m]
            row["measured_" + m] = meas
            row["error_percent_" + m] = percent_error(pred, meas)
            if stopped_figures(row):
                row["last_frame"]["error_percent_" + m] = percent_error(row["last_frame"].get(m), meas)
        row["measured_mechanism"] = case["measured_mechanism"]
        row["rim_asymmetry_percent"] = rim_asymmetry_percent(row, case)
    errors = {m: mape([r["error_percent_" + m] for r in rows]) for m in ("depth_um", "lip_um")}
    mech = [r for r in rows if r["measured_mechanism"] and not r.get("error")]
    asymmetry = [r["rim_asymmetry_percent"] for r in rows if r["rim_asymmetry_percent"] is not None]
    return {"rows": rows, "mape_percent": errors,
            # rows that stopped part way and were measured at their last dump, not in mape_percent
            "stopped_rows_measured": [r["point"] for r in rows if stopped_figures(r)],
            "rim_asymmetry_percent_mean": float(sum(asymmetry) / len(asymmetry)) if asymmetry else None,
            "mechanisms_right": sum(r["mechanism"] == r["measured_mechanism"] for r in mech),
            "mechanisms_total": len(mech), "settings": settings}


def _main_rigid_plastic(args, cases: list[dict]) -> int:
    """The rigid-plastic rung (erosim.models.rigid_plastic): in process, a second or so a row."""
    from ..models import rhomboid_rung

    from ..models.target_data import material_key
    from ..spec.materials import material_file, target_material

    keys = [material_key(c["target"]) for c in cases]
    materials = [target_material(k, material_file(k, c.get("materials_file"))) for k, c in zip(keys, cases)]
    specs = [rhomboid_rung.spec_for_case(c, material=m) for c, m in zip(cases, materials)]  # all valid first
    root = new_run_dir(args.out, "validate-rhomboid-rigid-plastic")
    rows = []
    for case, material in zip(cases, materials):
        d = root / f"point-{int(case['point']):03d}"
        d.mkdir()
        rows.append(rhomboid_rung.run_case(case, d, material=material))
    report = _report(cases, rows, {**rhomboid_rung.SETTINGS, "cases": str(args.cases), "versions": versions(),
                                   **_material_settings(cases)})
    write_json_atomic(args.output, report)
    _print(report, args.output)
    return 0


def _material_settings(cases: list[dict]) -> dict:
    return {"target_materials": sorted({c["target"] for c in cases}),
            "materials_file": cases[0].get("materials_file")}


def _print(report: dict, output) -> None:
    rows, errors = report["rows"], report["mape_percent"]
    for r in rows:
        if r.get("error"):
            print(f"point {r['point']}: " + (f"failed ({r['error']})" if r.get("run_dir") else r["error"]))
            lf = r.get("last_frame") or {}
            if lf.get("depth_um") is not None:
                print(f"  at its last dump ({lf['frame_time_us']:.4g} us, erodent "
                      f"{'still in contact' if lf['erodent_in_contact'] else 'free'}): depth {lf['depth_um']:.0f} um, "
                      f"lip {'-' if lf['lip_um'] is None else round(lf['lip_um'])} um, {lf['mechanism']}; "
                      "not in the MAPE")
            elif lf.get("error"):
                print(f"  {lf['error']}")
            continue
        print(f"point {r['point']}: depth {r['depth_um']:.0f} um (measured {r['measured_depth_um']}), lip "
              f"{r['lip_um'] if r['lip_um'] is None else round(r['lip_um'])} um (measured {r['measured_lip_um']}), "
              f"{r['mechanism']}, {r['tumbling']} tumbling, {r['cpu_s']:.3g} CPU s"
              + (" (kept from the resumed report)" if r.get("versions") else ""))
    print(f"MAPE depth {errors['depth_um']}, lip {errors['lip_um']}; report {output}")
