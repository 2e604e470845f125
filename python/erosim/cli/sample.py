"""``erosim sample``: generate erodent samples (alumina powder, rhomboids, spheres, STL/OBJ)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from ..atomic import atomic_path, write_text_atomic
from ..samples import powder, sample_file


def add_parser(sub):
    p = sub.add_parser("sample", help="generate an erodent sample file (JSON)")
    p.add_argument("kind", choices=["alumina", "rhomboid", "sphere", "polyhedron"])
    p.add_argument("-n", type=int, default=124, help="number of particles (default 124)")
    p.add_argument("--seed", type=int, required=True, help="random seed (recorded in the file)")
    p.add_argument("-o", "--output", required=True, help="sample file to write (JSON)")
    p.add_argument("--powder", default=str(powder.DEFAULT_POWDER), help="powder statistics (TOML)")
    p.add_argument("--density", type=float, default=None, help="kg/m^3 (alumina 3800, tool steel 7800)")
    p.add_argument("--angularity", type=float, default=45.0, help="rhomboid A in degrees")
    p.add_argument("--h-um", type=float, default=4750.0, help="rhomboid long diagonal")
    p.add_argument("--thickness-um", type=float, default=3200.0, help="rhomboid thickness")
    p.add_argument("--diameter-um", type=float, default=150.0, help="sphere diameter")
    p.add_argument("--mesh", help="STL or OBJ file for 'polyhedron' (OBJ groups are convex pieces)")
    p.add_argument("--scale-um", type=float, default=1.0, help="mesh units in micrometres")
    p.add_argument("--report", action="store_true", help="compare with the measured distributions")
    p.add_argument("--match", choices=list(powder.MATCHES), default="area",
                   help="alumina: the measured size distribution to follow, the in-plane area (default, "
                        "it sets the mass) or the circular diameter; both cannot be met when the measured "
                        "statistics disagree (see --report)")
    p.add_argument("--stratified", action="store_true",
                   help="alumina: areas and thicknesses fill their distributions evenly and pair uncorrelated "
                        "instead of being drawn independently, so the sample's mean particle mass is the powder's "
                        "to about 1.5 %% (sd) at 124 particles (7 %% drawn independently); outlines and "
                        "orientations stay random")


def main(args) -> int:
    if args.n < 1 or args.n > 10**6:
        raise ValueError(f"-n {args.n}: the number of particles must be in [1, 1000000]")
    if args.kind == "alumina":
        stats = powder.PowderStats.from_toml(args.powder)
        sample = powder.generate(args.n, args.seed, stats, density=args.density or powder.ALUMINA_DENSITY,
                                 match=args.match, stratified=args.stratified)
    else:
        density = args.density or 7800.0
        if args.kind == "rhomboid":
            particles = sample_file.rhomboids(args.n, args.seed, args.angularity, args.h_um, args.thickness_um, density)
        elif args.kind == "sphere":
            particles = sample_file.spheres(args.n, args.seed, args.diameter_um, density)
        else:
            if not args.mesh:
                raise ValueError("polyhedron samples need --mesh FILE.stl|FILE.obj")
            particles = sample_file.polyhedra(args.n, args.seed, args.mesh, density, args.scale_um)
        sample = {"kind": args.kind, "seed": args.seed, "n": args.n, "density_kg_m3": density, "particles": particles}
    path = sample_file.write_sample(args.output, sample)
    print(f"wrote {len(sample['particles'])} particles to {path} (seed {args.seed})")
    if args.report and args.kind == "alumina":
        report = powder_report(sample, powder.PowderStats.from_toml(args.powder), path.with_suffix(".report.png"))
        write_text_atomic(path.with_suffix(".report.json"), json.dumps(report, indent=2) + "\n")
        for name, r in report["quantities"].items():
            print(f"{name:22s} mean {r['mean']:10.4g} (measured {r['measured_mean']:10.4g}, {r['mean_error_percent']:+6.1f} %)  "
                  f"sd {r['sd']:9.4g} (measured {r['measured_sd']:9.4g}, {r['sd_error_percent']:+6.1f} %)  KS D = {r['ks_statistic']:.3f}")
        print(f"note: {report['note']}")
    return 0


def powder_report(sample: dict, stats: powder.PowderStats, png: Path) -> dict:
    """Generated against measured: means, sds, Kolmogorov-Smirnov statistics, and a figure."""
    from scipy import stats as st

    got = powder.measured_statistics(sample)
    s2 = math.log(1.0 + (stats.thickness_sd / stats.thickness_mean) ** 2)
    bins = stats.roundness_bins
    counts = np.array([c for _, _, c in bins], float)
    edges = np.array([bins[0][0]] + [b[1] for b in bins])

    def roundness_cdf(x):
        return np.interp(x, edges, np.concatenate([[0.0], np.cumsum(counts) / counts.sum()]))

    reference = {
        "area_um2": (stats.area_mean, stats.area_sd, st.norm(stats.area_mean, stats.area_sd).cdf),
        "roundness": (stats.roundness_mean, stats.roundness_sd, roundness_cdf),
        "circular_diameter_um": (stats.diameter_mean, stats.diameter_sd,
                                 st.norm(stats.diameter_mean, stats.diameter_sd).cdf),
        "thickness_um": (stats.thickness_mean, stats.thickness_sd,
                         st.lognorm(math.sqrt(s2), scale=math.exp(math.log(stats.thickness_mean) - 0.5 * s2)).cdf),
    }
    out = {}
    for name, (mean, sd, cdf) in reference.items():
        v = got[name]["values"]
        ks = st.kstest(v, cdf)
        out[name] = {"mean": got[name]["mean"], "sd": got[name]["sd"], "measured_mean": mean, "measured_sd": sd,
                     "mean_error_percent": 100 * (got[name]["mean"] / mean - 1),
                     "sd_error_percent": 100 * (got[name]["sd"] / sd - 1),
                     "ks_statistic": float(ks.statistic), "ks_pvalue": float(ks.pvalue)}
    implied = powder.implied_circular_diameter(stats.area_mean, stats.area_sd)
    matched = sample.get("matched", "area")
    follows = ("matches the area (which sets the mass) and reports D" if matched == "area" else
               "matches the circular diameter (--match circular_diameter) and reports the area")
    note = (f"D = 2 sqrt(A/pi) per particle: the measured area distribution implies a mean circular diameter of "
            f"{implied:.1f} um, not the measured {stats.diameter_mean:.1f} um, so both cannot be met; this sample "
            + follows)
    _plot(got, reference, png)
    return {"n": len(sample["particles"]), "seed": sample["seed"], "matched": matched, "quantities": out, "note": note,
            "figure": str(png)}


def _plot(got, reference, png):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 4, figsize=(14, 3))
    for ax, (name, (mean, sd, cdf)) in zip(axes, reference.items()):
        v = np.sort(got[name]["values"])
        ax.plot(v, np.arange(1, len(v) + 1) / len(v), label="generated")
        x = np.linspace(v.min(), v.max(), 200)
        ax.plot(x, cdf(x), "--", label="measured")
        ax.set_xlabel(name)
        ax.set_ylabel("cumulative fraction")
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    with atomic_path(png) as tmp:
        fig.savefig(tmp, dpi=120, format="png")
    plt.close(fig)
