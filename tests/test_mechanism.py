"""The crater mechanism (erosim.analysis.mechanism): Zum Gahr's degree of micro-cutting f_ab
decides whether a crater that lost chips is a chip-separation one."""

import math

import pytest

from erosim.analysis.mechanism import CHIP_SEPARATION_FRACTION, crater_mechanism, cutting_fraction
from erosim.spec.rhomboid import impact_for_case


def test_the_cutting_fraction_is_chip_over_crater_mass():
    """A 2D crater of 10 x 4 particle cells (40 cells) that lost 30 cells of chip: f_ab = 0.75;
    nothing cut, or a chip with no crater below the surface, has no fraction."""
    cell = 2700.0 * (20e-6) ** 2 * 3.2e-3
    assert cutting_fraction(30 * cell, 40 * cell) == pytest.approx(0.75, rel=1e-12)
    assert cutting_fraction(0.0, 40 * cell) is None
    assert cutting_fraction(3 * cell, 0.0) is None


@pytest.mark.parametrize("removal, fraction, expected", [
    ("chip separation", 0.82, "chip separation"),          # row 8 at 20 um: its chip is the crater
    ("chip separation", CHIP_SEPARATION_FRACTION, "chip separation"),
    ("chip separation", 0.28, "pile-up"),                  # row 6 at 20 um: debris ahead, 82 um lip kept
    ("chip separation", None, "pile-up"),
    ("tunnelling pry-out", 0.1, "tunnelling"),             # a pry-out is tunnelling whatever its size
    ("lip knock-off", 0.9, "pile-up"),
    ("pile-up", None, "pile-up"),
])
def test_chip_separation_needs_the_chip_to_take_half_the_crater(removal, fraction, expected):
    assert crater_mechanism(removal, fraction) == expected


def test_a_slice_layer_stands_for_its_share_of_the_column():
    """A 2D particle stands for a dx x dx x thickness column (20 um x 20 um x 3.2 mm of the
    target); the four layers of a 3D slice share it, so a column removed through the
    slice weighs what the 2D particle does."""
    flat = impact_for_case(8, spacing_m=20e-6)
    layered = impact_for_case(8, spacing_m=20e-6, dimension=3, slice_layers=4)
    density = flat.material().density
    assert flat.represented_particle_mass_kg() == pytest.approx(density * 20e-6 ** 2 * 3.2e-3, rel=1e-12)
    assert 4 * layered.represented_particle_mass_kg() == pytest.approx(flat.represented_particle_mass_kg(), rel=1e-12)


def test_a_full_3d_particle_is_its_own_cube_and_its_target_reaches_beyond_the_prism():
    """In full 3D (out_of_plane free) a particle is a dx^3 cube of the target, and the target's
    length along z is the prism's 3.2 mm plus the margin each side, in whole pairs of spacings
    (0.5 mm at 20 um: 4.2 mm); the option is refused in 2D and the margin on a periodic slice."""
    full = impact_for_case(8, spacing_m=20e-6, dimension=3, out_of_plane="free", end_margin_m=0.5e-3)
    assert full.represented_particle_mass_kg() == pytest.approx(full.material().density * 20e-6 ** 3, rel=1e-12)
    assert full.target_length_z() == pytest.approx(4.2e-3, rel=1e-12)
    assert full.template_values()["OUT_OF_PLANE"] == "free"
    with pytest.raises(ValueError, match="out_of_plane 'free' needs dimension 3"):
        impact_for_case(8, spacing_m=20e-6, out_of_plane="free")
    with pytest.raises(ValueError, match="end_margin_m applies to out_of_plane 'free' only"):
        impact_for_case(8, spacing_m=20e-6, dimension=3, end_margin_m=0.5e-3)


def test_the_rest_time_is_two_crater_scales_at_the_normal_speed():
    """Row 8 (45 m/s at 51 deg): the time an erodent must stay at rest in contact before the run
    ends is 2 l / (v sin alpha), with l the sizing crater scale; and the fraction reaches the script."""
    spec = impact_for_case(8, spacing_m=20e-6)
    vn = 45.0 * math.sin(math.radians(51.0))
    assert spec.rest_time_s() == pytest.approx(2.0 * spec.crater_scale() / vn, rel=1e-12)
    assert spec.template_values()["TREST"] == spec.rest_time_s() and spec.template_values()["REST"] == 0.01
    with pytest.raises(ValueError, match="rest_fraction"):
        impact_for_case(8, spacing_m=20e-6, rest_fraction=1.0)
