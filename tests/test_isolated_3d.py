"""Isolated 3D impacts of sample particles: geometry of the set-up, one LAMMPS impact, the
statistics over a sample, and the ensemble over MPI ranks."""

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from datafiles import SAMPLE_3D_5UM, SAMPLE_3D_10UM_30DEG, SAMPLE_3D_SCENES, SAMPLE_3D_SEEDED
from erosim.samples.sample_file import spheres
from erosim.samples.shapes import prism
from erosim.spec.isolated import IsolatedImpact, Piece, pieces_centroid
from erosim.spec.scene import SceneError, load_scene, parse_scene
from erosim.workflow import isolated, sample_impacts


def _cube(side, offset=(0.0, 0.0, 0.0)):
    verts, faces = prism(np.array([[0.0, 0.0], [side, 0.0], [side, side], [0.0, side]]), side)
    verts = np.asarray(verts) + np.asarray(offset) - np.array([0.0, 0.0, verts[:, 2].min()])
    return Piece(vertices_um=verts.tolist(), faces=faces)


def test_centroid_and_volume_of_two_cubes_by_hand():
    # cubes [0,10]^3 and [10,20]x[0,10]x[0,10]: volume 2000 um^3, centroid (10, 5, 5)
    c, v = pieces_centroid([_cube(10.0), _cube(10.0, (10.0, 0.0, 0.0))])
    assert v == pytest.approx(2000.0, rel=1e-12)
    assert c == pytest.approx([10.0, 5.0, 5.0], abs=1e-9)


@pytest.mark.parametrize("alpha", [90.0, 30.0])
def test_the_lowest_vertex_lands_on_the_target_centre(alpha):
    # a cube standing on an edge (45 deg about y): its lowest edge flies onto (0, y, 0)
    q = (math.cos(math.pi / 8), 0.0, math.sin(math.pi / 8), 0.0)
    spec = IsolatedImpact(pieces=[_cube(40.0)], orientation_quaternion=q, speed_mps=100.0, alpha_deg=alpha,
                          spacing_m=5e-6)
    verts = np.vstack(spec.lab_vertices_m()) + spec.start_position_m()
    v = spec.velocity_mps()
    low = verts[np.argmin(verts[:, 2])]
    t = -low[2] / v[2]
    assert low[2] == pytest.approx(spec.spacing_m, rel=1e-9)
    assert low[0] + v[0] * t == pytest.approx(0.0, abs=1e-12)
    assert abs(low[1]) < 1e-12 + 0.5 * 40e-6
    lx, ly, lz = spec.target_size()
    assert lx >= ly >= 12 * spec.crater_scale() and round(lx / spec.spacing_m) % 2 == 0


def test_a_sphere_at_normal_incidence_leaves_an_axisymmetric_crater_and_rebounds_straight(tmp_path):
    """A 100 um alumina sphere at 117 m/s, 15 um spacing (coarse, a few seconds): the crater map is
    mirror-symmetric in x and in y to within one spacing, the sphere leaves along +z without
    spin, and the total energy stays within 1 %.  Dumped every 20 steps (18 frames), the plastic
    strain rate integrates to the plastic strain accrued within 5 % (the trapezoid rule on so few
    frames; measured 2.8 %)."""
    from erosim.workflow.rate_field import analyze_rate_field

    rec = spheres(1, 0, 100.0, 3800.0, subdivisions=1)[0]
    spec = IsolatedImpact(pieces=[Piece(**p) for p in rec["pieces"]], speed_mps=117.0, alpha_deg=90.0,
                          spacing_m=15e-6, max_time_s=2e-6, dump_every=20)
    isolated.prepare(spec, tmp_path)
    isolated.run(tmp_path, nprocs=1, progress=False)
    s = isolated.analyze(tmp_path)
    assert s["depth_um"] > 0.5 and s["crater_volume_um3"] > 0.0
    assert s["tumbling"] == "none" and s["rebound_angle_deg"] == pytest.approx(90.0, abs=0.5)
    assert 0.0 < s["rebound_speed_mps"] < 117.0
    assert s["energy_drift_percent"] < 1.0
    import h5py

    with h5py.File(tmp_path / "results.h5") as h5:
        z = h5["surface_map/z"][()]
    dz = 1e-6 * 15.0
    assert np.nanmax(np.abs(z - z[::-1, :])) <= dz and np.nanmax(np.abs(z - z[:, ::-1])) <= dz
    assert analyze_rate_field(tmp_path)["sampling_ratio"] == pytest.approx(1.0, abs=0.05)


def test_a_concave_flake_of_two_pieces_keeps_its_energy_in_contact(tmp_path):
    """Particle 113 of the 90 deg sample (seed 1): a 19 um thick quadrilateral flake with a reflex
    corner, split into two prisms from that corner, landing on its tip where the two meet, at
    129 m/s and 10 um spacing (12 s).  With one distance for the union (its nearest piece's) the
    target particles at the tip were pushed back and forth between the two pieces' faces every
    step and the energy guard stopped the run at 2.5 % growth, whatever the CFL number; with
    each piece pushing by its own spring the total stays within 1 % (measured 0.33 %) and the
    flake rebounds."""
    from erosim.samples.geometry import convex_parts, prism

    outline = np.array([[-91.179003, 109.29715], [-47.050627, -125.63745], [119.73512, -12.633883],
                        [18.49451, 28.974183]])
    parts = convex_parts(outline)
    assert len(parts) == 2
    pieces = []
    for part in parts:
        verts, faces = prism(part, 19.036059926539043)
        pieces.append(Piece(vertices_um=np.asarray(verts).tolist(), faces=faces))
    spec = IsolatedImpact(pieces=pieces, particle_id=113, speed_mps=129.4162381635241, alpha_deg=90.0,
                          orientation_quaternion=(-0.624252720929, 0.064982952632, 0.721359326334, 0.292790844444),
                          spacing_m=10e-6, max_time_s=1e-6)
    isolated.prepare(spec, tmp_path)
    isolated.run(tmp_path, nprocs=1, progress=False)
    s = isolated.analyze(tmp_path)
    assert s["energy_drift_percent"] < 1.0
    assert s["depth_um"] > 1.0 and s["rebound_speed_mps"] > 10.0


def _sphere_crater(tmp_path, name, boundary, scale):
    rec = spheres(1, 0, 100.0, 3800.0, subdivisions=1)[0]
    kw = dict(pieces=[Piece(**p) for p in rec["pieces"]], speed_mps=117.0, alpha_deg=90.0, spacing_m=10e-6,
              boundary=boundary)
    size = tuple(scale * c for c in IsolatedImpact(**kw).target_size())
    spec = IsolatedImpact(**kw, target_size_m=size)
    run_dir = tmp_path / name
    run_dir.mkdir()
    isolated.prepare(spec, run_dir)
    isolated.run(run_dir, nprocs=1, progress=False)
    return isolated.analyze(run_dir)


def test_enlarging_the_automatic_target_changes_the_crater_by_less_than_2_percent(tmp_path):
    """The automatic local target (12 l x 12 l x (6 l + 3 dx), absorbing sides and bottom) against
    one 1.5 times larger in every direction (3.4 times the particles): crater depth, crater volume
    and rebound speed within 2 % (measured -0.5, -1.2, +0.8 %; a 100 um alumina sphere at 117 m/s,
    10 um spacing, 13 k and 46 k particles).  Control: with the held (reflecting) base the same
    enlargement moves them by more than 2 % (measured +3.1, +8.1, -4.2 %): the impact lasts
    120 ns while its waves return from the base in 55 ns, so only an absorbing boundary lets so
    small a target stand for a plate."""
    keys = ("depth_um", "crater_volume_um3", "rebound_speed_mps")
    small = _sphere_crater(tmp_path, "absorbing_1", "absorbing", 1.0)
    large = _sphere_crater(tmp_path, "absorbing_15", "absorbing", 1.5)
    assert large["particles"] > 3 * small["particles"]
    for key in keys:
        assert large[key] == pytest.approx(small[key], rel=0.02), key
    held_small = _sphere_crater(tmp_path, "held_1", "held", 1.0)
    held_large = _sphere_crater(tmp_path, "held_15", "held", 1.5)
    assert max(abs(held_large[k] / held_small[k] - 1.0) for k in keys) > 0.02


def test_statistics_over_hand_made_summaries():
    rows = [{"crater_volume_um3": v, "depth_um": d, "tumbling": t, "removed_particles": r}
            for v, d, t, r in [(100.0, 3.0, "forward", 0), (200.0, 5.0, "forward", 2), (300.0, 7.0, "backward", 0),
                               (400.0, 9.0, "forward", 0)]]
    s = sample_impacts.statistics(rows)
    assert s["crater_volume_um3"]["mean"] == 250.0 and s["depth_um"]["median"] == 6.0
    assert s["crater_volume_um3"]["sd"] == pytest.approx(np.std([100, 200, 300, 400], ddof=1))
    assert s["fraction_tumbling_forward"] == 0.75 and s["fraction_tumbling_backward"] == 0.25
    assert s["fraction_removing_material"] == 0.25 and s["members"] == 4
    rows[2]["erodent_at_rest"] = True               # one of four embedded; the others predate the flag
    assert sample_impacts.statistics(rows)["fraction_at_rest"] == 0.25


def test_statistics_of_an_unfinished_sample_say_how_far_it_got(tmp_path):
    """Three of five members finished, one failed, one not run: the statistics cover the three
    and name them (erosim ensemble --resume DIR --reanalyze on a sample part way)."""
    (tmp_path / "plan.json").write_text(json.dumps({"kind": "sample_3d", "members": [{"member": k} for k in range(5)]}))
    results = {str(k): {"variations": {}, "summary": {"depth_um": d, "crater_volume_um3": 10.0 * d,
                                                      "tumbling": "forward"}}
               for k, d in [(0, 3.0), (2, 6.0), (4, 9.0)]}
    results["1"] = {"variations": {}, "error": "LAMMPS stopped"}
    stats = sample_impacts.finish(tmp_path, results)
    assert stats["members"] == 3 and stats["members_planned"] == 5
    assert stats["member_ids"] == [0, 2, 4] and stats["failed_members"] == [1]
    assert stats["depth_um"]["mean"] == 6.0
    assert json.loads((tmp_path / "statistics.json").read_text())["members_planned"] == 5


def test_ready_sample_scenes_load():
    for path in SAMPLE_3D_SCENES:
        scene = load_scene(path)
        assert scene.scene.kind == "sample_3d" and scene.sample.n_particles == 124


@pytest.mark.parametrize("angle", [90, 30])
def test_the_independent_samples_differ_from_the_first_in_their_seed_alone(angle):
    """Seeds 2 and 3 of a 10 um scene: the same scene but for its name and seed, and other particles."""
    first_path = SAMPLE_3D_SCENES[1 if angle == 90 else 3]     # the 10 um scene of seed 1
    first = load_scene(first_path)

    def without_seed(scene):
        d = scene.model_dump()
        d["scene"].pop("name")
        d["sample"].pop("seed")
        return d

    areas = [[p["area_um2"] for p in sample_impacts.load_sample(first, first_path.parent)["particles"]]]
    for k, path in zip((2, 3), SAMPLE_3D_SEEDED[angle]):
        scene = load_scene(path)
        assert scene.sample.seed == k and scene.scene.name == f"alumina_{angle}deg_10um_seed{k}"
        assert without_seed(scene) == without_seed(first)
        areas.append([p["area_um2"] for p in sample_impacts.load_sample(scene, path.parent)["particles"]])
    assert all(len(a) == 124 for a in areas)
    assert areas[0] != areas[1] and areas[0] != areas[2] and areas[1] != areas[2]


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_the_5um_scene_of_each_30deg_sample_differs_in_its_spacing_alone(seed):
    """Its members are those of the 10 um record of its seed at half the spacing: the same scene but
    for name, description and spacing, and the same particles and speeds, member by member."""
    coarse_path, fine_path = SAMPLE_3D_10UM_30DEG[seed], SAMPLE_3D_5UM[seed]
    coarse, fine = load_scene(coarse_path), load_scene(fine_path)
    assert coarse.sample.seed == fine.sample.seed == seed
    assert (coarse.target.spacing_um, fine.target.spacing_um) == (10.0, 5.0)

    def without_spacing(scene):
        d = scene.model_dump()
        d["scene"].pop("name"), d["scene"].pop("description")
        d["target"].pop("spacing_um")
        return d

    assert without_spacing(fine) == without_spacing(coarse)
    assert (sample_impacts.load_sample(fine, fine_path.parent)
            == sample_impacts.load_sample(coarse, coarse_path.parent))


BASE = """
[scene]
name = "s"
kind = "sample_3d"
[target]
spacing_um = 20.0
dimension = {dim}
[sample]
n_particles = 2
speed_mps = 117.0
{extra}
"""


@pytest.mark.parametrize("dim, extra, expected", [
    (2, "", "target.dimension must be 3"),
    (3, "isolated = false", "overlapping impacts"),
    (3, 'source = "file"', "needs sample.file"),
    (3, 'material = "unobtainium"', "unobtainium"),
    (3, "alpha_deg = 0.0", "sample.alpha_deg"),
    (3, 'source = "file"\nfile = "s.json"\nstratified = true', "sample.stratified applies to generated samples"),
])
def test_bad_sample_scenes_name_the_item(dim, extra, expected):
    with pytest.raises(SceneError, match=expected):
        parse_scene(BASE.format(dim=dim, extra=extra))


def test_a_stratified_scene_generates_its_sample_stratified():
    """sample.stratified reaches the generator: the scene's particles are those of
    powder.generate(..., stratified=True) for its seed, and differ from the default draw."""
    from erosim.samples import powder

    stratified = parse_scene(BASE.format(dim=3, extra="seed = 3\nstratified = true"))
    default = parse_scene(BASE.format(dim=3, extra="seed = 3"))
    got = sample_impacts.load_sample(stratified, Path("."))
    assert got["stratified"] is True
    assert got == powder.generate(2, 3, density=3800.0, stratified=True)
    assert got["particles"] != sample_impacts.load_sample(default, Path("."))["particles"]


def _tiny_sample_scene(tmp_path):
    text = BASE.format(dim=3, extra="seed = 3\nmax_time_us = 1.5").replace("spacing_um = 20.0", "spacing_um = 30.0")
    path = tmp_path / "tiny.toml"
    path.write_text(text)
    return path


@pytest.mark.mpi
def test_sample_members_are_reproducible_and_run_over_mpi_ranks(tmp_path):
    """The plan of a seeded sample is the same twice; two MPI ranks (mpi4py) run the members
    and give the same summaries as the local process pool."""
    from erosim.workflow import ensemble

    path = _tiny_sample_scene(tmp_path)
    scene = load_scene(path)
    dirs = []
    for name in ("mpi", "pool"):
        d = tmp_path / name
        d.mkdir()
        sample_impacts.create(d, scene, path)
        dirs.append(d)
    plans = [json.loads((d / "plan.json").read_text())["members"] for d in dirs]
    assert plans[0] == plans[1]
    erosim = [sys.executable, "-c", "import sys; from erosim.cli import main; sys.exit(main())"]
    mpiexec = str(__import__("pathlib").Path(sys.prefix) / "bin" / "mpiexec")
    out = subprocess.run([mpiexec, "-n", "2", *erosim, "ensemble", "--resume", str(dirs[0]), "--mpi"],
                         capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr[-2000:]
    pool = ensemble.run(dirs[1], workers=2, progress=False)
    mpi = json.loads((dirs[0] / "results.json").read_text())
    assert sorted(mpi) == sorted(pool) == ["0", "1"]
    for k in mpi:
        for q in ("depth_um", "crater_volume_um3", "rebound_speed_mps"):
            assert mpi[k]["summary"][q] == pool[k]["summary"][q]
    stats = json.loads((dirs[0] / "statistics.json").read_text())
    assert stats["members"] == 2 and (dirs[0] / "distributions.png").is_file()


def test_erosim_run_of_a_sample_scene_is_recorded_in_the_run_index(tmp_path, capsys):
    """`erosim run` on a sample_3d scene adds a "finished" line with the member count to the
    output root's index.jsonl, as single runs and sequences do, and says which members it ran."""
    from erosim.cli import main as cli
    from erosim.workflow.run_index import latest_status

    path = _tiny_sample_scene(tmp_path)
    out = tmp_path / "out"
    assert cli(["run", str(path), "--out", str(out), "--no-progress"]) == 0
    (entry,) = latest_status(out).values()
    assert entry["status"] == "finished" and entry["members"] == 2 and entry["failed_members"] == 0
    assert "2 of 2 impact(s) done (members 0-1), 0 failed; mean crater volume" in capsys.readouterr().out
