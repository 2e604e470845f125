"""Throughput of pair_style sph/solid against the MACHDYN peer (smd/tlsph) on the same block.

Runs bench/sph_solid_block.lmp and bench/machdyn_block.lmp (a copy of the brief's peer input)
on 1 and 2 MPI ranks, prints particle-steps per second, the ratio ours/peer and the 2-rank
parallel efficiency, and writes bench/results.json.  Also the 2D block with the artificial
stress (bench/sph_solid_block_2d.lmp, the validation rows' settings) on 1 rank.  A benchmark,
not a test: figures depend on the machine.
"""

from __future__ import annotations

import argparse
import json
import re
import sys
import tempfile
from pathlib import Path

from erosim.launch.local import run_lammps

HERE = Path(__file__).resolve().parent
OURS = HERE / "sph_solid_block.lmp"
OURS_2D = HERE / "sph_solid_block_2d.lmp"
PEER = HERE / "machdyn_block.lmp"
LOOP = re.compile(r"Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms")


def particle_steps_per_second(script: Path, nprocs: int, nsteps: int, workdir: Path) -> dict:
    run_lammps(script, workdir, {"NSTEP": nsteps}, nprocs=nprocs)
    text = (workdir / "log.lammps").read_text()
    loops = LOOP.findall(text)
    seconds, _, steps, atoms = loops[-1]
    neigh = re.findall(r"Ave neighs/atom = ([0-9.]+)", text)
    return {
        "rate": int(atoms) * int(steps) / float(seconds),
        "seconds": float(seconds),
        "atoms": int(atoms),
        "steps": int(steps),
        "neighbours_per_atom": float(neigh[-1]) if neigh else None,
    }


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--steps", type=int, default=300)
    parser.add_argument("--repeat", type=int, default=3,
                        help="best of this many runs per case (shared cores vary in speed from run to run)")
    parser.add_argument("-o", "--output", default=str(HERE / "results.json"))
    args = parser.parse_args(argv)

    def best_of(script: Path, nprocs: int, tag: str) -> dict:
        runs = [particle_steps_per_second(script, nprocs, args.steps, Path(tmp) / f"{tag}_{k}")
                for k in range(args.repeat)]
        return max(runs, key=lambda r: r["rate"])

    results, details = {}, {}
    with tempfile.TemporaryDirectory() as tmp:
        for name, script in (("ours", OURS), ("peer", PEER)):
            for np_ in (1, 2):
                best = best_of(script, np_, f"{name}{np_}")
                results[f"{name}_{np_}"] = best["rate"]
                details[f"{name}_{np_}"] = best
                print(f"{name:4s} {np_} rank(s): {best['rate']:.3e} particle-steps/s "
                      f"({best['atoms']} atoms, {best['steps']} steps, {best['seconds']:.2f} s, "
                      f"{best['neighbours_per_atom']} neighbours/atom in the list)")
        # the 2D block with the artificial stress (the validation rows' settings), one rank, no peer
        best = best_of(OURS_2D, 1, "ours2d")
        results["ours_2d_1"] = best["rate"]
        details["ours_2d_1"] = best
        print(f"ours 2D, artificial stress, 1 rank: {best['rate']:.3e} particle-steps/s ({best['atoms']} atoms, "
              f"{best['steps']} steps, {best['seconds']:.2f} s)")
    results["ratio_1"] = results["ours_1"] / results["peer_1"]
    results["ratio_2"] = results["ours_2"] / results["peer_2"]
    eff_ours = results["ours_2"] / (2 * results["ours_1"])
    eff_peer = results["peer_2"] / (2 * results["peer_1"])
    print(f"ratio ours/peer: 1 rank {results['ratio_1']:.2f}, 2 ranks {results['ratio_2']:.2f}")
    print(f"2-rank parallel efficiency: ours {100 * eff_ours:.1f} %, peer {100 * eff_peer:.1f} %")
    Path(args.output).write_text(json.dumps(results, indent=2) + "\n")
    Path(args.output).with_name("results_details.json").write_text(
        json.dumps({**details, "efficiency_ours": eff_ours, "efficiency_peer": eff_peer}, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
