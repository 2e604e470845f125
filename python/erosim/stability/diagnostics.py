"""Which run guard stopped a LAMMPS run, read from its error message."""

from __future__ import annotations

import re

# (kind, pattern of the ERROR line), first match wins; each kind is one guard of the plugin
GUARDS = [
    ("cfl", re.compile(r"CFL number .* exceeds cfl_limit|CFL time step .* fell below dtmin")),
    ("tunnelling", re.compile(r"fix erodent: erodent \d+ .* (is passing|has passed) through the target")),
    ("erodent_overlap", re.compile(r"fix erodent: erodent \d+ is activated at step \d+ overlapping|"
                                   r"fix erodent: erodents \d+ and \d+ interpenetrate")),
    ("clumping", re.compile(r"pair sph/solid: tensile instability")),
    ("energy_growth", re.compile(r"energy_guard: energy growth")),
    ("energy_loss", re.compile(r"energy_guard: energy loss")),
    ("non_finite", re.compile(r"non-finite|is not finite")),
    ("material_fault", re.compile(r"pair sph/solid: particle \d+ reached")),
]
KINDS = [k for k, _ in GUARDS]


def classify(message: str) -> str | None:
    """The guard kind of an error message, or None when no guard wrote it."""
    for kind, pattern in GUARDS:
        if pattern.search(message):
            return kind
    return None


def error_line(text: str) -> str:
    """The first LAMMPS ERROR line of a run's output ('' when there is none)."""
    for line in text.splitlines():
        if "ERROR" in line:
            return line.strip()
    return ""
