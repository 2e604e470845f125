"""Graded 2D targets (RhomboidImpact.coarse_factor 2): a band of the spacing at the surface,
particles twice as far apart below it.  Sizes, the rendered input, the removal's anchors and
a coarse impact against the same impact on a uniform target."""

import numpy as np
import pytest

from erosim.analysis.removal import anchor_ids
from erosim.cli.validate import SphRung, _spec, read_cases
from erosim.inputs.render import render
from erosim.spec.rhomboid import RhomboidImpact, impact_for_case
from erosim.workflow import single_impact

import datafiles


def test_graded_sizes_are_whole_coarse_spacings_and_the_band_holds_eight_crater_scales():
    spec = impact_for_case(2, spacing_m=40e-6, coarse_factor=2)
    dxc = 80e-6
    width, depth = spec.target_size()
    for length in (0.5 * width, depth, spec.fine_depth()):
        assert length / dxc == pytest.approx(round(length / dxc), abs=1e-9)
    # eight crater scales (278 um for row 2) rounded up to whole 80 um: 2226 -> 2240 um
    assert spec.crater_scale() == pytest.approx(278.2e-6, rel=1e-3)
    assert spec.fine_depth() == pytest.approx(2240e-6, rel=1e-12)
    assert spec.fine_depth() <= depth - 2 * dxc
    uniform = impact_for_case(2, spacing_m=40e-6)
    assert uniform.fine_depth() == uniform.target_size()[1] and not uniform.graded


def test_a_graded_target_renders_two_lattices_and_each_types_smoothing_length():
    spec = impact_for_case(2, spacing_m=40e-6, coarse_factor=2)
    text = render("rhomboid_2d.lmp.j2", spec.template_values())
    assert "create_box 2 box" in text and "lattice sq ${DXC} origin 0.5 0.5 0.0" in text
    assert "variable DXC index 8e-05" in text and "smoothing $(1.2*v_DXC)" in text
    assert "region base block INF INF INF $(-v_LY+2.0*v_DXC)" in text
    assert "{{" not in text and "{%" not in text
    uniform = render("rhomboid_2d.lmp.j2", impact_for_case(2, spacing_m=40e-6).template_values())
    assert "DXC" not in uniform and "smoothing" not in uniform and "create_box 1 box" in uniform
    assert "\n\n\n" not in uniform


@pytest.mark.parametrize("overrides, words", [
    ({"coarse_factor": 2, "dimension": 3}, ["coarse_factor 2", "dimension 2"]),
    ({"coarse_factor": 2, "boundary": "absorbing"}, ["coarse_factor 2", "held"]),
    ({"fine_depth_scales": 3.0}, ["fine_depth_scales", "graded target only"]),
    ({"coarse_factor": 3}, ["coarse_factor"]),
    ({"coarse_factor": 2, "fine_depth_scales": 0.5}, ["fine_depth_scales"]),
])
def test_graded_settings_out_of_their_range_are_refused_by_name(overrides, words):
    with pytest.raises(ValueError) as err:
        RhomboidImpact(speed_mps=46.0, **overrides)
    for word in words:
        assert word in str(err.value)


def test_a_band_deeper_than_the_target_is_refused_naming_the_depths():
    spec = RhomboidImpact(speed_mps=46.0, spacing_m=40e-6, coarse_factor=2, fine_depth_scales=16.0,
                          target_depth_m=2.0e-3)
    with pytest.raises(ValueError, match="fine_depth_scales = 16.0.*target_depth_m"):
        spec.fine_depth()


def test_the_fine_bands_two_lowest_rows_and_everything_below_anchor_it():
    """Spacing 1, a band 4 deep (rows y = -0.5 .. -3.5) above coarse rows y = -5, -7, -9, -11:
    anchors are the band's rows within 2.5 of its floor (-3.5 and -2.5) and every coarse row;
    without a band only the held base, the two lowest rows (-11, -9)."""
    fine_rows = [-0.5, -1.5, -2.5, -3.5]
    coarse_rows = [-5.0, -7.0, -9.0, -11.0]
    heights = np.array(fine_rows + coarse_rows)
    ids = np.arange(1, len(heights) + 1)
    assert list(anchor_ids(ids, heights, 1.0, fine_depth=4.0)) == [3, 4, 5, 6, 7, 8]
    assert list(anchor_ids(ids, heights, 1.0)) == [7, 8]


@pytest.fixture(scope="module")
def row2_pair(tmp_path_factory):
    """Row 2 (46 m/s, square corner first) at 120 um with the validation's artificial stress
    0.3, on one 6.24 x 4.8 mm target uniform and graded (fine band 8 crater scales, 2.4 mm)."""
    case = [c for c in read_cases(datafiles.RHOMBOID_IMPACTS) if int(c["point"]) == 2][0]
    out = {}
    for factor in (1, 2):
        spec = _spec(case, SphRung(120.0, artificial_stress=0.3, coarse_factor=factor))
        spec = spec.model_copy(update={"target_width_m": 6.24e-3, "target_depth_m": 4.8e-3})
        run_dir = tmp_path_factory.mktemp(f"row2_f{factor}")
        single_impact.prepare(spec, run_dir)
        single_impact.run(run_dir, nprocs=1, progress=False)
        out[factor] = single_impact.analyze(run_dir)
    return out


def test_a_graded_target_leaves_the_crater_of_the_uniform_one_with_fewer_particles(row2_pair):
    """What the grading must not change, on a target whose fine band ends 7 crater scales below
    the crater (the default 8 crater scales; measured at 120 um: depth and crater area +0.7 %,
    lip -0.6 %, rebound -0.8 %; row 2 at 40 and 20 um on its automatic target in docs/scenes.md):
    depth and crater area within 3 %, rebound within 3 %, nothing removed, the same mechanism,
    energy within 1 %, with over a third fewer particles (1300 of 2080)."""
    uniform, graded = row2_pair[1], row2_pair[2]
    assert graded["particles"] < 0.65 * uniform["particles"]
    assert graded["depth_um"] == pytest.approx(uniform["depth_um"], rel=0.03)
    assert graded["crater_area_um2"] == pytest.approx(uniform["crater_area_um2"], rel=0.03)
    assert graded["rebound_speed_mps"] == pytest.approx(uniform["rebound_speed_mps"], rel=0.03)
    assert graded["removed_particles"] == uniform["removed_particles"] == 0
    assert graded["mechanism"] == uniform["mechanism"] == "pile-up"
    assert graded["energy_drift_percent"] < 1.0


def test_a_scene_asks_for_a_graded_target_in_its_target_table():
    from erosim.spec.scene import parse_scene

    row2 = datafiles.WORKFLOWS / "rhomboid_2d" / "row2.toml"
    text = row2.read_text().replace('spacing_um = 40', 'spacing_um = 40\ncoarse_factor = 2\nfine_depth_scales = 5')
    impact = parse_scene(text).impact()
    assert impact.graded and impact.fine_depth_scales == 5.0 and impact.coarse_spacing_m == pytest.approx(80e-6)


def test_a_sequence_scene_refuses_a_graded_target_by_name():
    from erosim.spec.scene import parse_scene

    text = datafiles.TINY_SEQUENCE.read_text().replace("spacing_um = 60", "spacing_um = 60\ncoarse_factor = 2")
    with pytest.raises(ValueError, match="target.coarse_factor.*rhomboid_2d and the isolated impacts of sample_3d only"):
        parse_scene(text)


def test_pictures_draw_each_particle_of_a_graded_target_one_of_its_own_spacings(tmp_path):
    import json

    from erosim.workflow.pictures import particle_spacing

    (tmp_path / "scene.json").write_text(json.dumps({"kind": "rhomboid_2d", "spacing_m": 1e-5, "coarse_factor": 2}))
    assert list(particle_spacing(tmp_path, np.array([1, 2, 2, 1]))) == [1e-5, 2e-5, 2e-5, 1e-5]
    (tmp_path / "scene.json").write_text(json.dumps({"kind": "rhomboid_2d", "spacing_m": 1e-5}))
    assert particle_spacing(tmp_path, np.array([1, 1])) == 1e-5


def test_a_convergence_ladder_over_the_grading_reports_its_cost_and_its_effect(tmp_path):
    """`erosim convergence scene --vary target.coarse_factor=2,1` measures what the grading costs
    and changes, as for any setting: the uniform target is the reference (the finer), the graded
    one has fewer particles and is reported against it for every output, with no Richardson
    estimate (a grading is not a spacing ladder)."""
    import json

    from erosim.cli import main as cli

    scene = tmp_path / "row2_120um.toml"
    text = (datafiles.WORKFLOWS / "rhomboid_2d" / "row2.toml").read_text()
    scene.write_text(text.replace("spacing_um = 40", "spacing_um = 120").replace("nprocs = 2", "nprocs = 1"))
    report = tmp_path / "report.json"
    assert cli(["convergence", str(scene), "--vary", "target.coarse_factor=2,1", "--workers", "1",
                "--out", str(tmp_path / "runs"), "-o", str(report)]) == 0
    rep = json.loads(report.read_text())
    assert rep["settings"] == [2, 1] and rep["settings"][rep["reference_index"]] == 1
    assert rep["particles"][0] < 0.8 * rep["particles"][1]
    depth = rep["outputs"]["depth_um"]
    assert abs(depth["change_vs_reference"][0]) < 0.03 and depth["richardson"] is None
