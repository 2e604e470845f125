"""Graded targets for isolated 3D impacts (IsolatedImpact.coarse_factor 2): a band of the
spacing at the surface, fine_depth_scales crater scales deep, above particles twice as far
apart.  Sizes, the rendered input, the scene keys, and one impact against the uniform target."""

import pytest
from datafiles import SAMPLE_3D_GRADED

from erosim.analysis.lammps_output import read_ave_time
from erosim.inputs.render import render
from erosim.samples.sample_file import spheres
from erosim.spec.isolated import ISOLATED_FINE_DEPTH_SCALES, IsolatedImpact, Piece
from erosim.spec.scene import load_scene, parse_scene
from erosim.workflow import isolated, sample_impacts

SPHERE = [Piece(**p) for p in spheres(1, 0, 100.0, 3800.0, subdivisions=1)[0]["pieces"]]


def _sphere(**kw) -> IsolatedImpact:
    """A 100 um alumina sphere at 117 m/s, normal incidence (crater scale 22.5 um)."""
    return IsolatedImpact(pieces=SPHERE, speed_mps=117.0, alpha_deg=90.0, **kw)


def test_graded_sizes_are_whole_coarse_spacings_and_the_band_holds_three_crater_scales():
    """At 10 um: three crater scales (67 um) rounded up to whole 20 um are 80 um; the depth,
    six crater scales and three spacings (165 um), rounds up to 180 um; across, twelve crater
    scales (269 um) round up to an even number of 20 um, 280 um."""
    spec = _sphere(spacing_m=10e-6, coarse_factor=2)
    assert spec.crater_scale() == pytest.approx(22.45e-6, rel=1e-3)
    lx, ly, lz = spec.target_size()
    assert (lx, ly, lz) == pytest.approx((280e-6, 280e-6, 180e-6), rel=1e-12)
    assert spec.fine_depth() == pytest.approx(80e-6, rel=1e-12)
    assert spec.fine_depth_scales == ISOLATED_FINE_DEPTH_SCALES == 3.0
    uniform = _sphere(spacing_m=10e-6)
    assert not uniform.graded and uniform.fine_depth() == uniform.target_size()[2] == pytest.approx(170e-6)


def test_a_small_particles_target_deepens_to_hold_the_band_and_three_coarse_rows():
    """At 15 um the band's floor of four coarse spacings (120 um) is more than three crater scales
    (67 um); six crater scales and three spacings (180 um) leave fewer than three 30 um rows
    below it (the absorbing boundary's coarse part must span more than two), so the automatic
    depth grows to 120 + 90 = 210 um.  A target of given size is not deepened: it is refused."""
    spec = _sphere(spacing_m=15e-6, coarse_factor=2)
    assert spec.fine_depth() == pytest.approx(120e-6, rel=1e-12)
    assert spec.target_size()[2] == pytest.approx(210e-6, rel=1e-12)
    given = _sphere(spacing_m=15e-6, coarse_factor=2, target_size_m=(300e-6, 300e-6, 180e-6))
    with pytest.raises(ValueError, match="fine_depth_scales = 3.0.*3 coarse spacings.*target_size_m"):
        given.fine_depth()
    held = _sphere(spacing_m=15e-6, coarse_factor=2, boundary="held", target_size_m=(300e-6, 300e-6, 180e-6))
    assert held.fine_depth() == pytest.approx(120e-6, rel=1e-12)      # two held rows below suffice


@pytest.mark.parametrize("overrides, words", [
    ({"fine_depth_scales": 2.0}, ["fine_depth_scales", "graded target only"]),
    ({"coarse_factor": 3}, ["coarse_factor"]),
    ({"coarse_factor": 2, "fine_depth_scales": 7.0}, ["fine_depth_scales", "6"]),
])
def test_graded_settings_out_of_their_range_are_refused_by_name(overrides, words):
    with pytest.raises(ValueError) as err:
        _sphere(spacing_m=10e-6, **overrides)
    for word in words:
        assert word in str(err.value)


def test_a_graded_isolated_target_renders_two_lattices_and_their_own_boundaries():
    """Each type its own mass and smoothing length; absorbing: the fine band's sides with the
    fine particles' area, the coarse part's sides and bottom with the coarse one, both in the
    energy balance; held: the two lowest coarse rows."""
    text = render("isolated_3d.lmp.j2", _sphere(spacing_m=10e-6, coarse_factor=2).template_values())
    assert "create_box 2 box" in text and "lattice sc ${DXC} origin 0.5 0.5 0.5" in text
    assert "variable DXC index 2e-05" in text and "variable ZF index 8e-05" in text
    assert "set type 2 mass $(v_RHO*v_DXC^3)" in text and "smoothing $(1.2*v_DXC)" in text
    assert "fix hold fine sph/solid/absorbing" in text and "faces xXyY" in text
    assert "fix holdc coarse sph/solid/absorbing ${RHO} ${VP} ${VS} area $(v_DXC^2) layer $(0.5*v_DXC)" in text
    assert "variable EBOUND equal f_hold+f_holdc" in text
    assert "region base block INF INF INF INF INF $(-v_LZ+2.0*v_DXC)" in text
    assert "{{" not in text and "{%" not in text
    uniform = render("isolated_3d.lmp.j2", _sphere(spacing_m=10e-6).template_values())
    assert "DXC" not in uniform and "smoothing" not in uniform and "holdc" not in uniform
    assert "create_box 1 box" in uniform and "\n\n\n" not in uniform


SAMPLE_SCENE = """
[scene]
name = "s"
kind = "sample_3d"
[target]
spacing_um = 10.0
dimension = 3
{target}
[sample]
n_particles = 2
speed_mps = 117.0
{sample}
"""


def _member_specs(scene, where):
    return sample_impacts.member_specs(scene, sample_impacts.load_sample(scene, where))


def test_a_sample_scene_grades_its_members_targets(tmp_path):
    scene = parse_scene(SAMPLE_SCENE.format(target="coarse_factor = 2\nfine_depth_scales = 4", sample=""))
    assert [(s.graded, s.fine_depth_scales) for s in _member_specs(scene, tmp_path)] == [(True, 4.0)] * 2
    default = parse_scene(SAMPLE_SCENE.format(target="coarse_factor = 2", sample=""))
    assert {s.fine_depth_scales for s in _member_specs(default, tmp_path)} == {ISOLATED_FINE_DEPTH_SCALES}
    uniform = parse_scene(SAMPLE_SCENE.format(target="", sample=""))
    assert {s.graded for s in _member_specs(uniform, tmp_path)} == {False}


@pytest.mark.parametrize("graded", sorted(SAMPLE_3D_GRADED), ids=lambda p: p.stem)
def test_each_graded_sample_scene_is_its_uniform_scene_on_graded_targets(graded):
    """The same sample, particles and speeds (the members compare one by one): the scene differs
    from the uniform one in its name, description and coarse_factor alone."""
    g, u = load_scene(graded), load_scene(SAMPLE_3D_GRADED[graded])
    assert (g.target.coarse_factor, u.target.coarse_factor) == (2, 1)

    def ungraded(scene):
        d = scene.model_dump()
        d["target"].pop("coarse_factor")
        for key in ("name", "description"):
            d["scene"].pop(key)
        return d

    assert ungraded(g) == ungraded(u)


@pytest.mark.parametrize("target, sample, expected", [
    ("coarse_factor = 2\nfine_depth_scales = 8", "", "target.fine_depth_scales = 8.*allowed \\[1, 6\\]"),
    ("coarse_factor = 2", "isolated = false\nimpact_area_um = [100.0, 100.0]", "sample.isolated = false"),
])
def test_graded_sample_scenes_out_of_range_are_refused_by_name(target, sample, expected):
    with pytest.raises(ValueError, match=expected):
        parse_scene(SAMPLE_SCENE.format(target=target, sample=sample))


def _run(spec, run_dir):
    run_dir.mkdir()
    isolated.prepare(spec, run_dir)
    isolated.run(run_dir, nprocs=1, progress=False)
    summary = isolated.analyze(run_dir)
    energy = read_ave_time(run_dir / "energy.txt")
    return summary, float(energy["v_EBOUND"][-1]), float(energy["v_etot"][0])


def test_a_graded_target_leaves_the_crater_of_the_uniform_one_with_half_the_particles(tmp_path):
    """The sphere at 10 um (absorbing sides and bottom, 13 328 particles uniform, 7 252 graded;
    a few seconds each).  Measured: crater depth -0.2 %, crater volume -0.6 %, rebound speed
    +0.5 %, energy through the boundaries 6.3 % of the impact's against 6.7 % (-4.8 %), drift
    0.095 % against 0.093 %.  Asserted: depth, volume and rebound within 2 % (the criterion by
    which the automatic target's size was chosen, test_isolated_3d), the boundary energy within
    15 %, and the energy guard's drift under 1 %.  Checked by hand: the coarse boundary given
    the fine particles' area takes 9.4 % of the energy (+41 %) and leaves 10 % more crater
    volume; left out of the balance, the energy guard stops the run at a 3.45 % loss."""
    uniform, u_bound, u_start = _run(_sphere(spacing_m=10e-6), tmp_path / "uniform")
    graded, g_bound, g_start = _run(_sphere(spacing_m=10e-6, coarse_factor=2), tmp_path / "graded")
    assert graded["particles"] < 0.6 * uniform["particles"]
    for key in ("depth_um", "crater_volume_um3", "rebound_speed_mps"):
        assert graded[key] == pytest.approx(uniform[key], rel=0.02), key
    assert g_bound / g_start == pytest.approx(u_bound / u_start, rel=0.15)
    assert u_bound / u_start > 0.03           # the boundaries do take a share of the energy
    assert graded["energy_drift_percent"] < 1.0 and graded["coarse_factor"] == 2
