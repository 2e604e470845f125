"""``erosim analyze DIR``: (re)run the analysis stage on a finished run directory; with
``--snapshots FIELD[,T1,T2...]`` (times in microseconds) PNG snapshots of the target coloured by
the field, with ``--animate`` an animated GIF of every dump frame, with ``--rate-field`` the plastic
strain rate statistics of a single impact and the factor each rate law draws from them; with
``--last-frame`` a single impact that stopped early, as it stood at its last complete dump
(erosim.workflow.last_frame: RUN/last_frame/)."""

from __future__ import annotations

import json
import math
from pathlib import Path

from ..workflow import isolated, overlapping

SINGLE_IMPACTS = isolated.single_impact_analyzers()
KINDS = (*SINGLE_IMPACTS, "sequence_2d", overlapping.KIND)


def add_parser(sub):
    p = sub.add_parser("analyze", help="measure craters, rebound, removal and energies of a finished run; pictures")
    p.add_argument("run_dir")
    p.add_argument("--snapshots", metavar="FIELD[,T_US...]",
                   help="snapshots coloured by FIELD (ep, T, D, p or a d_sph_* column) at the dump frames "
                        "nearest the times in us (default: the last frame)")
    p.add_argument("--animate", action="store_true", help="animated GIF of the dump frames (field of --snapshots, "
                                                           "default plastic strain)")
    p.add_argument("--fps", type=int, default=5, help="frames per second of the GIF (1-60)")
    p.add_argument("--pictures-only", action="store_true",
                   help="skip the crater measurements: only draw, or only the rate field")
    p.add_argument("--last-frame", action="store_true",
                   help="a single impact that stopped before its end (a fault, a guard, a kill): measure it at its "
                        "last complete target.<step>.dump into RUN/last_frame/ (summary.json there says the step, "
                        "the time and why the run stopped); the run directory is left as it is")
    p.add_argument("--rate-field", action="store_true",
                   help="plastic strain rate percentiles over the dump series, weighted by the strain accrued, "
                        "and the mean flow-stress factor of each rate law of the material (rate_field.json)")


def parse_snapshots(text: str) -> tuple[str, list[float]]:
    """'ep,10,20.5' -> ('d_sph_ep', [1e-5, 2.05e-5])."""
    from ..analysis.pictures import field_column

    words = [w.strip() for w in text.split(",")]
    column = field_column(words[0])
    times = []
    for w in words[1:]:
        try:
            t = float(w)
        except ValueError:
            raise ValueError(f"--snapshots: time {w!r} is not a number (microseconds)") from None
        if not (math.isfinite(t) and t >= 0.0):
            raise ValueError(f"--snapshots: time {w!r} must be a finite number of microseconds >= 0")
        times.append(1e-6 * t)
    return column, times


def main(args) -> int:
    run_dir = Path(args.run_dir)
    scene = run_dir / "scene.json"
    if not scene.is_file():
        raise FileNotFoundError(f"{run_dir} is not an erosim run directory (no scene.json)")
    if not 1 <= args.fps <= 60:
        raise ValueError(f"--fps {args.fps} must be in [1, 60]")
    column, times = parse_snapshots(args.snapshots) if args.snapshots else (None, [])
    kind = json.loads(scene.read_text()).get("kind")
    if kind not in KINDS:
        raise ValueError(f"{run_dir}: no analysis for scene kind {kind!r}; allowed: {', '.join(KINDS)}")
    if args.rate_field and kind not in SINGLE_IMPACTS:
        raise ValueError(f"{run_dir}: --rate-field is for single impacts ({', '.join(SINGLE_IMPACTS)}), "
                         f"not {kind!r}")
    if args.last_frame and args.pictures_only:
        raise ValueError(f"{run_dir}: --last-frame measures a crater; --pictures-only measures none")
    if args.last_frame:
        from ..workflow.last_frame import LAST_FRAME_DIR, analyze_last_frame

        summary = analyze_last_frame(run_dir)      # refuses, by name, a kind it cannot measure
        print(json.dumps(summary, indent=2, sort_keys=True))
        lf = summary["last_frame"]
        print(f"measured at step {lf['frame_step']} ({lf['frame_time_us']:.4g} us, {lf['source_dump']}) in "
              f"{run_dir / LAST_FRAME_DIR}" + (f"; the run stopped: {lf['stop_reason']}" if lf["stop_reason"] else ""))
    elif not args.pictures_only:
        if kind in SINGLE_IMPACTS:
            for needed in ("target_initial.dump", "target_final.dump", "erodent.txt"):
                if not (run_dir / needed).is_file():
                    raise FileNotFoundError(f"{run_dir}: {needed} is missing; did the run finish? (see lammps.out; "
                                            "--last-frame measures a stopped run at its last dump)")
            print(json.dumps(SINGLE_IMPACTS[kind](run_dir), indent=2, sort_keys=True))
        elif kind == overlapping.KIND:
            result = overlapping.analyze(run_dir)
            print(json.dumps(result["summary"], indent=2, sort_keys=True))
            print(f"{len(result['impacts'])} impact(s), dose curve in {run_dir / 'dose.json'}")
        else:
            from ..workflow import sequence_analysis

            result = sequence_analysis.analyze(run_dir)
            print(json.dumps(result["summary"], indent=2, sort_keys=True))
            print(f"{len(result['fragments'])} fragment(s), per impact and mechanism in {run_dir / 'analysis.json'}")
    if args.rate_field:
        from ..workflow.rate_field import analyze_rate_field

        print(json.dumps(analyze_rate_field(run_dir), indent=2, sort_keys=True))
    if column or args.animate:
        from ..workflow import pictures

        field = column or "d_sph_ep"
        if column:
            for path in pictures.snapshots(run_dir, field, times):
                print(f"snapshot: {path}")
        if args.animate:
            print(f"animation: {pictures.animation(run_dir, field, fps=args.fps)}")
    return 0
