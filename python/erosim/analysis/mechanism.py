"""The mechanism of one crater (physics.md, 1): pile-up, chip separation or tunnelling.

The fragment attribution (:mod:`erosim.analysis.attribution`, 2D; :mod:`erosim.analysis.cutting`,
3D) says *how* each removed fragment left: cut off ahead of the particle (chip), pried out over
a tunnelling edge (pry-out), or knocked off a lip crest or spalled (lip, other).  The crater's
mechanism also asks *how much* of the crater went that way:

* **tunnelling** when pry-out removed the most mass;
* **chip separation** when chips removed the most mass *and* the chips hold at least half of
  the crater's material: Zum Gahr's degree of micro-cutting f_ab = (A_v - A_ridges) / A_v
  (1 for ideal micro-cutting, all of the groove leaves as a chip; 0 for ideal micro-ploughing,
  all of it is pushed into the ridges), with A_v - A_ridges taken as the chip itself (plastic
  flow keeps the volume).  The chip is counted rather than the ridges because the measured
  pile-up also holds the target's elastic bulge and the far-field shift (at 60 um it exceeded the
  crater on row 2, where nothing was removed).  f_ab >= 1/2 is the midpoint of the two ideal
  modes: cutting took more of the crater than the lips did;
* **pile-up** otherwise: nothing removed, debris or spall only, or a few particles cut off
  ahead of the tip while the crater's material went into its lip.
"""

from __future__ import annotations

# f_ab at and above which a crater whose removal was by chips is a chip-separation one
CHIP_SEPARATION_FRACTION = 0.5


def cutting_fraction(chip_mass_kg: float, crater_mass_kg: float) -> float | None:
    """Zum Gahr's f_ab as chip mass over the crater's mass (its volume below the levelled
    surface times the target density); None when nothing was cut or the crater has no measured
    volume (a chip below the profile's resolution cuts no crater)."""
    if not (chip_mass_kg > 0.0 and crater_mass_kg > 0.0):
        return None
    return chip_mass_kg / crater_mass_kg


def crater_mechanism(removal_mechanism: str, chip_fraction: float | None) -> str:
    """The crater's mechanism from the removal mechanism that removed the most mass
    ("chip separation", "tunnelling pry-out", ...) and the crater's cutting fraction."""
    if removal_mechanism == "tunnelling pry-out":
        return "tunnelling"
    if removal_mechanism == "chip separation" and chip_fraction is not None \
            and chip_fraction >= CHIP_SEPARATION_FRACTION:
        return "chip separation"
    return "pile-up"
