"""A sample as a `fix erodent` file (docs/fix_erodent.md): SI units, numbers only.

Every value written is a finite number formatted by repr (the sample was checked by
:func:`erosim.samples.read_sample.load_sample`), so nothing of a sample file becomes text that
LAMMPS or the erodent parser could read as anything but a number.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..atomic import write_text_atomic
from .read_sample import SampleFile

UM = 1e-6


def _nums(values) -> str:
    return " ".join(repr(float(v)) for v in values)


def erodent_block(erodent_id: int, density: float, position_m, velocity_mps, pieces_m,
                  quaternion=None, activate_s: float | None = None, after_previous: bool = False,
                  with_previous: bool = False) -> list[str]:
    """Lines of one erodent block: pieces as (vertices in metres, faces) in the shape's own frame
    (any origin: fix erodent places the centroid at ``position_m``); ``after_previous``: it is
    activated when every erodent before it has struck and left, ``with_previous``: with the
    erodent just before it (either instead of at ``activate_s``)."""
    if after_previous and with_previous:
        raise ValueError(f"erodent {erodent_id}: activate after_previous or with_previous, not both")
    lines = [f"erodent {int(erodent_id)}", f"  density {float(density)!r}", f"  position {_nums(position_m)}"]
    if quaternion is not None:
        lines.append(f"  quaternion {_nums(quaternion)}")
    lines.append(f"  velocity {_nums(velocity_mps)}")
    if after_previous:
        lines.append("  activate after_previous")
    elif with_previous:
        lines.append("  activate with_previous")
    elif activate_s is not None:
        lines.append(f"  activate {float(activate_s)!r}")
    for verts, faces in pieces_m:
        lines.append(f"  piece {len(verts)} {len(faces)}")
        lines += [f"    {_nums(vert)}" for vert in verts]
        lines += [f"    {len(f)} " + " ".join(str(int(i)) for i in f) for f in faces]
    lines.append("end")
    return lines


def erodent_text(sample: SampleFile, positions_m, velocities_mps=None, activate_s=None) -> str:
    """Erodent blocks for the first len(positions_m) particles of the sample, ids as in the sample."""
    positions = np.asarray(positions_m, float).reshape(-1, 3)
    n = len(positions)
    if n > len(sample.particles):
        raise ValueError(f"{n} positions for a sample of {len(sample.particles)} particles")
    velocities = np.zeros((n, 3)) if velocities_mps is None else np.asarray(velocities_mps, float).reshape(n, 3)
    activate = np.zeros(n) if activate_s is None else np.asarray(activate_s, float).reshape(n)
    for name, arr in (("positions_m", positions), ("velocities_mps", velocities), ("activate_s", activate)):
        if not np.all(np.isfinite(arr)):
            raise ValueError(f"{name}: every value must be a finite number")
    lines = [f"# erodents from a {sample.kind} sample, seed {sample.seed}"]
    for p, x, v, t in zip(sample.particles, positions, velocities, activate):
        pieces = [(UM * np.array(piece.vertices_um), piece.faces) for piece in p.pieces]
        lines += erodent_block(p.id, sample.density_kg_m3, x, v, pieces, p.orientation_quaternion, t)
    return "\n".join(lines) + "\n"


def write_erodent_file(path: str | Path, sample: SampleFile, positions_m, velocities_mps=None,
                       activate_s=None) -> Path:
    return write_text_atomic(path, erodent_text(sample, positions_m, velocities_mps, activate_s))
