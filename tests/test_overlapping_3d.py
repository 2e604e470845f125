"""Overlapping 3D impacts of sample particles on one target (sample_3d, isolated = false): where
and when each particle lands, the scene checks, and a LAMMPS run of two launch groups that
conserves energy, counts the launched mass by hand and resumes from its restart."""

import json
import math
import shutil

import numpy as np
import pytest

from datafiles import BLASTING, OVERLAPPING_3D_NO_THERMAL, OVERLAPPING_3D_SCENES
from erosim.analysis.angle import run_point
from hull_distance import hull_distance
from erosim.samples.shapes import prism
from erosim.spec.isolated import Piece
from erosim.spec.overlapping import OverlappingImpacts, SampleParticle
from erosim.spec.scene import SceneError, parse_scene
from erosim.workflow import overlapping, sequence

# a cube standing on an edge (45 deg about y): its lowest edge leads, a 90 deg wedge
ON_EDGE = (math.cos(math.pi / 8), 0.0, math.sin(math.pi / 8), 0.0)


def _cube(side_um):
    verts, faces = prism(np.array([[0.0, 0.0], [side_um, 0.0], [side_um, side_um], [0.0, side_um]]), side_um)
    return Piece(vertices_um=np.asarray(verts).tolist(), faces=faces)


def _spec(n=3, group_size=3, alpha=30.0, side=40.0, speeds=None, **kw):
    speeds = speeds or [100.0 + 10.0 * k for k in range(n)]
    particles = [SampleParticle(particle_id=10 + k, pieces=[_cube(side)], orientation_quaternion=ON_EDGE,
                                speed_mps=speeds[k]) for k in range(n)]
    return OverlappingImpacts(particles=particles, erodent_density=3950.0, alpha_deg=alpha, spacing_m=20e-6,
                              group_size=group_size, impact_area_m=(60e-6, 40e-6), seed=4, **kw)


def _landing(spec, k):
    """Where and when particle k's lowest vertex reaches z = 0 flying straight."""
    one = spec.single(k)
    verts = np.vstack(one.lab_vertices_m()) + spec.start_positions_m()[k]
    low = verts[np.argmin(verts[:, 2])]
    v = one.velocity_mps()
    t = -low[2] / v[2]
    return low + v * t, t


@pytest.mark.parametrize("alpha", [90.0, 30.0])
def test_each_particle_lands_on_its_impact_point_within_the_group_time_limit(alpha):
    spec = _spec(n=5, group_size=3, alpha=alpha)
    points = spec.impact_points_m()
    activation = spec.activation_times_s()
    t_group = spec.group_time()
    for k in range(spec.n_particles):
        hit, flight = _landing(spec, k)
        assert hit[:2] == pytest.approx(points[k], abs=1e-12)
        assert abs(points[k][0]) <= 30e-6 and abs(points[k][1]) <= 20e-6
        one = spec.single(k)
        vn = one.speed_mps * math.sin(math.radians(alpha))
        assert flight == pytest.approx(spec.gap_m() / vn, rel=1e-9)
        # the time limit of a group allows each member its flight, ten crater scales of contact
        # at its normal speed and its size plus the start height of rebound at a fifth of its speed
        done = activation[k] + flight + 10 * one.crater_scale() / vn + (one.size_m() + spec.gap_m()) / (0.2 * one.speed_mps)
        if k + 1 < spec.n_particles:
            assert activation[k + 1] >= done - 1e-15
        assert done <= (k // 3 + 1) * t_group + 1e-15
    assert activation[0] == 0.0 and activation[3] == pytest.approx(t_group)
    lx, ly, lz = spec.target_size()
    assert lx >= 60e-6 + 12 * spec.crater_scale() and ly >= 40e-6 + 12 * spec.crater_scale()
    assert round(lx / spec.spacing_m) % 2 == 0 and lz >= 6 * spec.crater_scale()


def test_the_erodent_file_chains_the_activations_and_is_seeded():
    spec = _spec(n=5, group_size=2)
    text = spec.erodent_file_text()
    # the first at once, every other one when the one before has struck and left
    activations = [line.split()[1] for line in text.splitlines() if line.strip().startswith("activate")]
    assert activations == ["0.0"] + ["after_previous"] * 4
    assert [int(line.split()[1]) for line in text.splitlines() if line.startswith("erodent ")] == [10, 11, 12, 13, 14]
    assert text == _spec(n=5, group_size=2).erodent_file_text()
    other = _spec(n=5, group_size=2).model_copy(update={"seed": 5})
    assert not np.allclose(other.impact_points_m(), spec.impact_points_m())
    # the launched mass, counted by hand: rho x (40 um)^3 a cube
    assert spec.launched_mass_kg(2) == pytest.approx(4 * 3950.0 * (40e-6) ** 3, rel=1e-9)
    assert spec.launched_mass_kg(9) == pytest.approx(5 * 3950.0 * (40e-6) ** 3, rel=1e-9)


def test_a_group_launched_together_starts_one_behind_the_other_just_clear():
    """launch = together: a group's members are activated with its first, each placed back along
    the common flight path until its pieces clear those of the members before it by one spacing
    (spec.clearance, tested alone in test_clearance.py), never further than their bounding
    spheres would need; they still land on their impact points, and the group time allows the
    last one its longer flight."""
    spec = _spec(n=5, group_size=3, alpha=30.0, launch="together")
    text = spec.erodent_file_text()
    activations = [line.split()[1] for line in text.splitlines() if line.strip().startswith("activate")]
    assert activations == ["0.0", "with_previous", "with_previous", "after_previous", "with_previous"]
    starts, back = spec.start_positions_m(), spec.setbacks_m()
    radii = [spec.bounding_radius_m(k) for k in range(5)]
    # a 40 um cube's corners are sqrt(3) x 20 um from its centre
    assert radii == pytest.approx([math.sqrt(3) * 20e-6] * 5, rel=1e-9)
    u = np.array([math.cos(math.radians(30.0)), 0.0, -math.sin(math.radians(30.0))])
    shapes = [np.vstack(spec.single(k).lab_vertices_m()) for k in range(5)]
    for group in ([0, 1, 2], [3, 4]):
        assert back[group[0]] == 0.0
        for j in group[1:]:
            for i in (i for i in group if i < j):
                assert hull_distance(shapes[i] + starts[i], shapes[j] + starts[j]) >= spec.spacing_m * (1 - 1e-9)
            assert back[j] > 0.0
            # the bounding-sphere rule: the least setback past which the spheres clear by a spacing
            sphere = 0.0
            for i in (i for i in group if i < j):
                d = starts[j] + back[j] * u - starts[i]
                reach = radii[i] + radii[j] + spec.spacing_m
                sphere = max(sphere, d @ u + math.sqrt(max((d @ u) ** 2 - d @ d + reach ** 2, 0.0)))
            assert back[j] <= sphere * (1 + 1e-12)
    activation, t_group = spec.activation_times_s(), spec.group_time()
    assert list(activation) == pytest.approx([0.0, 0.0, 0.0, t_group, t_group])
    for k in range(5):
        hit, flight = _landing(spec, k)
        assert hit[:2] == pytest.approx(spec.impact_points_m()[k], abs=1e-12)
        one = spec.single(k)
        vn = one.speed_mps * 0.5
        assert flight == pytest.approx((spec.gap_m() + 0.5 * back[k]) / vn, rel=1e-9)
        assert flight + 10 * one.crater_scale() / vn + (one.size_m() + spec.gap_m()) / (0.2 * one.speed_mps) \
            <= t_group * (1 + 1e-12)
    # one by one, nothing is set back and the file chains every particle
    assert not _spec(n=5, group_size=3).setbacks_m().any()
    from erosim.samples.erodent_file import erodent_block

    with pytest.raises(ValueError, match="erodent 3: activate after_previous or with_previous, not both"):
        erodent_block(3, 1.0, [0, 0, 0], [0, 0, 0], [], after_previous=True, with_previous=True)


def test_an_impact_area_larger_than_the_target_is_refused():
    with pytest.raises(ValueError, match="impact area .* must fit on the target surface"):
        _spec(target_size_m=(50e-6, 400e-6, 200e-6))


SCENE = """
[scene]
name = "ov"
kind = "sample_3d"
[target]
spacing_um = 20.0
dimension = 3
{target}
[sample]
n_particles = 3
speed_mps = 117.0
isolated = false
{extra}
"""


@pytest.mark.parametrize("target, extra, expected", [
    ("", "", "needs sample.impact_area_um"),
    ("", "impact_area_um = [100.0, 0.0]", "sample.impact_area_um.1"),
    ("", "impact_area_um = [100.0]", "sample.impact_area_um"),
    ("", 'impact_area_um = [100.0, 100.0]\nlaunch = "all_at_once"', "sample.launch.*'one_by_one' or 'together'"),
    ("width_um = 600.0", "impact_area_um = [100.0, 100.0]", "give both target.width_um"),
])
def test_bad_overlapping_scenes_name_the_item(target, extra, expected):
    from erosim.workflow import sample_impacts

    with pytest.raises((SceneError, ValueError), match=expected):
        scene = parse_scene(SCENE.format(target=target, extra=extra))
        sample_impacts.overlapping_spec(scene, sample_impacts.load_sample(scene, "."))


def test_isolated_samples_refuse_a_target_size():
    with pytest.raises(SceneError, match="apply to overlapping impacts"):
        parse_scene(SCENE.format(target="width_um = 600.0", extra="").replace("isolated = false", "isolated = true"))


def test_two_groups_conserve_energy_count_their_mass_and_resume_from_the_restart(tmp_path):
    """Two 40 um alumina cubes on an edge at 110 and 120 m/s and 60 deg, one a group, at 20 um
    (coarse: seconds).  The total energy (target, erodents, contact, dissipation, boundary) stays
    within 1 % through both activations and impacts; the second is activated only when the first
    has struck and left; the dose curve's launched mass is rho V of the cubes; the rebound is
    slower than the impact; a run cut after group 1 and resumed ends where the uninterrupted one
    does."""
    spec = _spec(n=2, group_size=1, alpha=60.0, speeds=[110.0, 120.0])
    full = tmp_path / "full"
    full.mkdir()
    overlapping.prepare(spec, full)
    overlapping.run(full)
    assert sequence.completed_groups(full) == 2
    result = overlapping.analyze(full)
    s = result["summary"]
    assert s["energy_max_drift_percent"] < 1.0
    cube = 3950.0 * (40e-6) ** 3
    dose = json.loads((full / "dose.json").read_text())["groups"]
    assert [g["erodent_mass_kg"] for g in dose] == pytest.approx([cube, 2 * cube], rel=1e-9)
    assert len(result["impacts"]) == 2
    for hit, speed in zip(result["impacts"], (110.0, 120.0)):
        assert hit["impact_speed_mps"] == pytest.approx(speed, rel=1e-6)
        assert 0.0 < hit["rebound_speed_mps"] < speed and hit["first_contact_time_s"] is not None
    # the second is activated when the first has struck and left, well before the time limit
    first, second = result["impacts"]
    assert second["first_contact_time_s"] > first["last_contact_time_s"]
    assert s["impacts_in_contact_when_next_activated"] == 0 and s["groups_ended_at_time_limit"] == 0
    assert dose[0]["end_time_s"] < 0.8 * spec.group_time()
    from erosim.analysis.erodents import COL, read_trajectories, trajectory_files

    traj = read_trajectories(trajectory_files(full))
    on = traj[11][traj[11][:, COL["active"]] > 0.5]
    t_on = on[0, COL["time"]]
    assert first["last_contact_time_s"] <= t_on < dose[0]["end_time_s"] + 1e-9
    before = traj[10][traj[10][:, COL["time"]] <= t_on][-1]
    assert before[COL["vz"]] > 0.0 and before[COL["contacts"]] == 0
    point = run_point(full)
    assert point["alpha_deg"] == 60.0 and point["erosion_rate"] == pytest.approx(s["erosion_rate_cumulative"])

    cut = tmp_path / "cut"
    shutil.copytree(full, cut)
    # as a launch killed during group 2 leaves it (its trajectory and energy files run on)
    for name in ("group_2.restart", "target_group_2.dump", "target_final.dump"):
        (cut / name).unlink()
    (cut / "groups_done.txt").write_text("1\n")
    (cut / "group_times.txt").write_text((full / "group_times.txt").read_text().splitlines()[0] + "\n")
    stamp = (cut / "group_1.restart").stat().st_mtime_ns
    overlapping.run(cut)
    assert sequence.completed_groups(cut) == 2 and (cut / "in.resume_1.lammps").is_file()
    assert (cut / "group_1.restart").stat().st_mtime_ns == stamp
    a = np.loadtxt(full / "target_group_2.dump", skiprows=9)
    b = np.loadtxt(cut / "target_group_2.dump", skiprows=9)
    assert np.max(np.abs(a[:, 2:5] - b[:, 2:5])) < 1e-3 * 20e-6
    resumed = overlapping.analyze(cut)["impacts"]
    assert [h["rebound_speed_mps"] for h in resumed] == pytest.approx([h["rebound_speed_mps"] for h in result["impacts"]],
                                                                       rel=1e-3)


def test_a_particle_turned_away_by_its_group_neighbour_counts_as_gone(tmp_path):
    """Two 40 um cubes on an edge launched together at 90 deg onto the same point (20 um
    spacing, seconds): the second, following the first down, meets it rebounding and is turned
    away before it ever touches the target.  It is struck in flight (its velocity changes by far
    more than 1 % before any target contact), and it has left once it is out of contact, rising
    and above the start height, though it never struck: the group ends when both have gone,
    long before its time limit, instead of waiting for an impact that never comes (and holding
    back every later group).  The total energy stays within 1 % throughout (0.47 % at most, the
    meetings of the two advanced in substeps; on the target's step alone they took it to 2.6 %
    and the 2 % guard stopped the run) and after."""
    particles = [SampleParticle(particle_id=10 + k, pieces=[_cube(40.0)], orientation_quaternion=ON_EDGE,
                                speed_mps=110.0) for k in range(2)]
    spec = OverlappingImpacts(particles=particles, erodent_density=3950.0, alpha_deg=90.0, spacing_m=20e-6,
                              group_size=2, impact_area_m=(2e-6, 2e-6), seed=4, launch="together", group_time_s=30e-6)
    overlapping.prepare(spec, tmp_path)
    overlapping.run(tmp_path)
    result = overlapping.analyze(tmp_path, make_plots=False)
    s = result["summary"]
    first, second = result["impacts"]
    assert first["first_contact_time_s"] is not None and not first["struck_in_flight"]
    assert second["first_contact_time_s"] is None and second["struck_in_flight"]
    assert second["rebound_angle_deg"] > 0.0
    assert s["groups_ended_at_time_limit"] == 0 and s["simulated_time_s"] < 0.5 * spec.group_time()
    assert s["impacts_struck_in_flight"] == 1 and s["launch"] == "together"
    assert s["energy_max_drift_percent"] < 1.0 and abs(s["energy_final_drift_percent"]) < 1.0
    from erosim.analysis.erodents import COL, read_trajectories, trajectory_files

    traj = read_trajectories(trajectory_files(tmp_path))
    assert traj[10][0, COL["active"]] == 1 and traj[11][0, COL["active"]] == 1


def test_the_reference_erosion_rate_scenes_have_its_settings():
    """data/blasting_conditions.toml [overlapping]: 105 particles launched three at a time over
    100 x 100 um of a 600 x 600 um target at 15/30/45/60 deg, and 30 deg without thermal
    softening."""
    import tomllib

    from erosim.spec.scene import load_scene

    ref = tomllib.loads(BLASTING.read_text())["overlapping"]
    angles = []
    for path in OVERLAPPING_3D_SCENES + [OVERLAPPING_3D_NO_THERMAL]:
        scene = load_scene(path)
        s = scene.sample
        assert not s.isolated and s.n_particles == ref["particles_simulated"] and s.group_size == ref["groups_of"]
        # "launched three at a time, each group after the last has finished"
        assert s.launch == "together"
        assert list(s.impact_area_um) == ref["impact_area_um"]
        assert [scene.target.width_um] * 2 == ref["target_area_um"]
        angles.append(s.alpha_deg)
        assert scene.physics.thermal_softening == (path != OVERLAPPING_3D_NO_THERMAL)
    assert angles[:4] == ref["impact_angles_deg"] and angles[4] == 30.0


def test_erosim_run_analyze_and_resume_of_an_overlapping_scene(tmp_path, capsys):
    """The command line on a sample file of two 40 um spheres (seconds at 30 um): `erosim run`
    writes the dose curve and analysis and records the run; `erosim analyze` and `erosim
    erosion-rate` read the directory; `erosim run --resume` finds it complete."""
    from erosim.cli import main as cli
    from erosim.samples.sample_file import spheres, write_sample
    from erosim.workflow.run_index import latest_status

    write_sample(tmp_path / "two.json", {"kind": "sphere", "seed": 0, "n": 2, "density_kg_m3": 3950.0,
                                          "particles": spheres(2, 0, 40.0, 3950.0, subdivisions=1)})
    (tmp_path / "two.toml").write_text(SCENE.format(target="", extra='impact_area_um = [40.0, 40.0]\ngroup_size = 1\n'
                                                    'source = "file"\nfile = "two.json"\nmaterial = "alumina"')
                                       .replace("n_particles = 3", "n_particles = 2").replace("spacing_um = 20.0",
                                                                                              "spacing_um = 30.0"))
    out = tmp_path / "runs"
    assert cli(["run", str(tmp_path / "two.toml"), "--out", str(out), "--no-progress"]) == 0
    (entry,) = latest_status(out).values()
    assert entry["status"] == "finished" and entry["groups"] == 2
    run_dir = next(out.glob("ov-*"))
    for name in ("dose.json", "analysis.json", "results.h5", "dose.png", "group_times.txt", "erodents.in"):
        assert (run_dir / name).is_file(), name
    assert cli(["analyze", str(run_dir)]) == 0
    capsys.readouterr()
    # erosion-rate takes the run as a point (its angle and rate); one angle draws no curve
    assert cli(["erosion-rate", str(run_dir), "--out", str(tmp_path / "rate")]) == 2
    assert "needs at least 3 impact angles, got 1" in capsys.readouterr().err
    assert cli(["run", "--resume", str(run_dir), "--no-progress"]) == 0
    assert "2 group(s) complete" in capsys.readouterr().out


def test_a_lodged_particle_releases_the_next_group_after_two_crater_scales_at_rest():
    """The rest time fix erodent at_rest gets: two crater scales at the normal speed of the
    particles, the longest over them (one time for the fix), within the group time; both reach the
    script, so a particle lodged in its crater cannot hold back the groups after it."""
    spec = _spec(n=3, speeds=[100.0, 117.0, 140.0], side=40.0, alpha=30.0)
    sin_a = math.sin(math.radians(30.0))
    each = [2.0 * spec.single(k).crater_scale() / (v * sin_a) for k, v in enumerate([100.0, 117.0, 140.0])]
    assert spec.rest_time_s() == pytest.approx(max(each), rel=1e-12) and spec.rest_time_s() <= spec.group_time()
    values = spec.template_values()
    assert values["TREST"] == spec.rest_time_s() and values["REST"] == 0.01
