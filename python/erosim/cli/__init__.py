"""The ``erosim`` command line: one module per command."""

from __future__ import annotations

import argparse
import sys

from .. import __version__
from . import analyze, calibrate, convergence, demo, ensemble, models, partscale, report, run, sample, stability, submit
from . import status, switches, validate
from . import crater_sizes, erosion_rate, surface    # post-processing across runs

COMMANDS = {"demo": demo, "sample": sample, "run": run, "submit": submit, "analyze": analyze,
            "ensemble": ensemble, "convergence": convergence, "validate": validate, "report": report,
            "models": models, "calibrate": calibrate, "partscale": partscale, "stability": stability,
            "switches": switches}
COMMANDS.update({"erosion-rate": erosion_rate, "crater-sizes": crater_sizes, "surface": surface, "status": status})


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="erosim", description="Solid particle erosion of ductile metals with LAMMPS")
    parser.add_argument("--version", action="version", version=f"erosim {__version__}")
    sub = parser.add_subparsers(dest="command")
    for name, module in COMMANDS.items():
        module.add_parser(sub)
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 0
    try:
        return COMMANDS[args.command].main(args)
    except (ValueError, FileNotFoundError, RuntimeError) as exc:
        print(f"erosim {args.command}: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
