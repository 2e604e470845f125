"""Erodent samples: the alumina powder against its measured statistics, other shapes, files."""

import json
import math

import numpy as np
import pytest

import datafiles
from erosim.cli import main as cli
from erosim.samples import powder, sample_file
from erosim.samples.shapes import GeometryError, check_closed, icosphere, read_mesh


@pytest.fixture(scope="module")
def sample_1000():
    return powder.generate(1000, seed=2024)


def test_powder_matches_measured_statistics(sample_1000):
    """N = 1000, statistics recomputed from the written vertices: means of area and roundness
    within 3 %, their sds within 10 %, thickness mean within 5 %."""
    stats = powder.PowderStats.from_toml(datafiles.POWDER)
    got = powder.measured_statistics(sample_1000)
    assert got["area_um2"]["mean"] == pytest.approx(stats.area_mean, rel=0.03)
    assert got["area_um2"]["sd"] == pytest.approx(stats.area_sd, rel=0.10)
    assert got["roundness"]["mean"] == pytest.approx(stats.roundness_mean, rel=0.03)
    assert got["roundness"]["sd"] == pytest.approx(stats.roundness_sd, rel=0.10)
    assert got["thickness_um"]["mean"] == pytest.approx(stats.thickness_mean, rel=0.05)


def test_circular_diameter_follows_from_the_area_as_it_must(sample_1000):
    """D = 2 sqrt(A/pi) per particle, so its mean is fixed by the area distribution: the measured
    area statistics imply ~190 um, not the measured 172 um (the measured set is inconsistent),
    and the generated sample sits at the implied value."""
    stats = powder.PowderStats.from_toml(datafiles.POWDER)
    implied = powder.implied_circular_diameter(stats.area_mean, stats.area_sd)
    assert implied > 1.08 * stats.diameter_mean
    got = powder.measured_statistics(sample_1000)
    assert got["circular_diameter_um"]["mean"] == pytest.approx(implied, rel=0.03)


def test_matching_the_circular_diameter_instead_meets_its_statistics():
    """--match circular_diameter, N = 1000, from the written vertices: D mean within 3 %, sd within
    10 %, roundness and thickness as for the default; the area mean then follows from D as
    E[A] = pi/4 (mean_D^2 + sd_D^2) for the generated D (within 1 %), 13 % below the measured
    area mean -- the measured set is inconsistent, so the user picks which size to honour."""
    stats = powder.PowderStats.from_toml(datafiles.POWDER)
    sample = powder.generate(1000, seed=2024, match="circular_diameter")
    assert sample["matched"] == "circular_diameter"
    got = powder.measured_statistics(sample)
    d = got["circular_diameter_um"]
    assert d["mean"] == pytest.approx(stats.diameter_mean, rel=0.03)
    assert d["sd"] == pytest.approx(stats.diameter_sd, rel=0.10)
    assert got["roundness"]["mean"] == pytest.approx(stats.roundness_mean, rel=0.03)
    assert got["roundness"]["sd"] == pytest.approx(stats.roundness_sd, rel=0.10)
    assert got["thickness_um"]["mean"] == pytest.approx(stats.thickness_mean, rel=0.05)
    n = len(d["values"])
    from_d = 0.25 * math.pi * (d["mean"] ** 2 + d["sd"] ** 2 * (n - 1) / n)
    assert got["area_um2"]["mean"] == pytest.approx(from_d, rel=0.01)
    assert got["area_um2"]["mean"] < 0.9 * stats.area_mean
    with pytest.raises(ValueError, match="allowed values are area, circular_diameter"):
        powder.generate(10, seed=1, match="diameter")


def test_pieces_are_convex_closed_and_carry_the_mass(sample_1000):
    for p in sample_1000["particles"][:200]:
        volume = 0.0
        for piece in p["pieces"]:
            v = np.array(piece["vertices_um"])
            volume += check_closed(v, piece["faces"], f"particle {p['id']}")
            for f in piece["faces"]:
                n = np.cross(v[f[1]] - v[f[0]], v[f[2]] - v[f[0]])
                assert np.all((v - v[f[0]]) @ n <= 1e-6 * np.linalg.norm(n) * np.ptp(v))
        assert volume == pytest.approx(p["area_um2"] * p["thickness_um"], rel=1e-6)
        assert p["mass_kg"] == pytest.approx(3800.0 * volume * 1e-18, rel=1e-9)
        assert np.linalg.norm(p["orientation_quaternion"]) == pytest.approx(1.0, abs=1e-9)
    assert any(not p["convex"] for p in sample_1000["particles"])    # concave ones were split


def test_same_seed_same_sample_and_seed_recorded():
    a, b = powder.generate(50, seed=3), powder.generate(50, seed=3)
    assert json.dumps(a) == json.dumps(b)
    assert a["seed"] == 3
    assert json.dumps(powder.generate(50, seed=4)) != json.dumps(a)


def test_cli_writes_rhomboids_and_spheres(tmp_path):
    out = tmp_path / "r.json"
    assert cli(["sample", "rhomboid", "-n", "3", "--seed", "1", "-o", str(out), "--angularity", "60",
                "--h-um", "5780"]) == 0
    r = json.loads(out.read_text())["particles"][0]
    s = 5780 * math.tan(math.radians(30))
    assert r["area_um2"] == pytest.approx(0.5 * 5780 * s)
    assert r["mass_kg"] == pytest.approx(7800 * 0.5 * 5780 * s * 3200 * 1e-18)
    out = tmp_path / "s.json"
    assert cli(["sample", "sphere", "-n", "2", "--seed", "1", "-o", str(out), "--diameter-um", "100"]) == 0
    sp = json.loads(out.read_text())["particles"][0]
    assert sp["volume_um3"] == pytest.approx(math.pi / 6 * 100**3, rel=1e-9)


def test_obj_groups_become_convex_pieces_and_open_meshes_are_named(tmp_path):
    cube = ["v 0 0 0", "v 1 0 0", "v 1 1 0", "v 0 1 0", "v 0 0 1", "v 1 0 1", "v 1 1 1", "v 0 1 1",
            "f 1 4 3 2", "f 5 6 7 8", "f 1 2 6 5", "f 2 3 7 6", "f 3 4 8 7", "f 4 1 5 8"]
    path = tmp_path / "two.obj"
    path.write_text("\n".join(["o a"] + cube + ["o b"] + [ln if ln[0] != "v" else "v " + " ".join(
        str(float(c) + (2 if i == 0 else 0)) for i, c in enumerate(ln.split()[1:])) for ln in cube]))
    pieces = read_mesh(path)
    assert len(pieces) == 2
    assert sum(check_closed(v, f, "p") for v, f in pieces) == pytest.approx(2.0)
    open_mesh = tmp_path / "open.obj"
    open_mesh.write_text("\n".join(cube[:-1]))
    with pytest.raises(GeometryError, match="open mesh"):
        (v, f), = read_mesh(open_mesh)
        check_closed(v, f, "open.obj")


def test_icosphere_has_the_sphere_volume():
    v, f = icosphere(2.0, 2)
    assert check_closed(v, f, "sphere") == pytest.approx(4 / 3 * math.pi * 8.0, rel=1e-12)


def test_a_sample_runs_as_fix_erodent_bodies_with_its_masses(lammps, tmp_path):
    """A rhomboid and a concave (two-piece) alumina flake, read back from their sample files and
    written as a fix erodent file: the plugin's rigid bodies (mass from density and the exact
    pieces) carry kinetic energy m v^2 / 2 with the sample's masses to 1e-9."""
    from erosim.samples.erodent_file import write_erodent_file
    from erosim.samples.read_sample import load_sample
    from test_erodent import _script

    rh = tmp_path / "r.json"
    assert cli(["sample", "rhomboid", "-n", "1", "--seed", "2", "-o", str(rh), "--h-um", "200",
                "--thickness-um", "100"]) == 0
    flakes = powder.generate(40, seed=5)
    concave = next(p for p in flakes["particles"] if not p["convex"])
    al = tmp_path / "a.json"
    sample_file.write_sample(al, {**flakes, "n": 1, "particles": [concave]})
    masses = []
    for k, path in enumerate((rh, al)):
        sample = load_sample(path)
        masses.append(sample.particles[0].mass_kg)
        write_erodent_file(tmp_path / f"e{k}.txt", sample, [[4e-4, 4e-4, 1.1e-3]], [[0.0, 0.0, -10.0]])
    body = "".join(f"fix e{k} all erodent file {tmp_path / f'e{k}.txt'} radius 5e-5 trajectory 1 t{k}.txt\n"
                   for k in range(2))
    run = lammps(_script(tmp_path, body + "run 0\n"))
    for k, m in enumerate(masses):
        ke = np.loadtxt(run / f"t{k}.txt", ndmin=2)[0, 19]
        assert ke == pytest.approx(0.5 * m * 10.0**2, rel=1e-9)


def test_the_powders_mean_particle_mass_is_its_density_area_and_thickness(sample_1000):
    """3800 kg/m^3 x 29 591 um^2 x 44 um = 4.948e-9 kg (area and thickness are uncorrelated in the
    measured powder); 1000 generated particles have that mean mass within 3 standard errors."""
    stats = powder.PowderStats.from_toml(datafiles.POWDER)
    mean = powder.mean_particle_mass_kg(stats, 3800.0)
    assert mean == pytest.approx(3800.0 * 29591.0 * 44.0e-18, rel=1e-12)
    masses = np.array([p["mass_kg"] for p in sample_1000["particles"]])
    assert abs(masses.mean() - mean) < 3 * masses.std(ddof=1) / math.sqrt(len(masses))


def test_stratified_lognormal_puts_one_draw_in_each_nth_of_the_distribution():
    """n = 50: the lognormal CDF of the sorted draws, times n, floors to 0, 1, ..., 49."""
    from scipy.stats import lognorm

    t = powder.stratified_lognormal(np.random.default_rng(5), 50, 3.65, 0.51)
    strata = np.floor(50 * lognorm.cdf(np.sort(t), 0.51, scale=math.exp(3.65))).astype(int)
    assert strata.tolist() == list(range(50))
    # the order is random: not sorted either way
    assert not (np.all(np.diff(t) > 0) or np.all(np.diff(t) < 0))


def test_systematic_picks_fall_one_in_each_kth_of_the_weighted_areas():
    """A pool of areas 1..1000 in shuffled order, equal weights, 10 picks: one in each block of 100.
    Weights 3 on the upper half: it holds three quarters of the weight, so 7 or 8 of 10 picks."""
    rng = np.random.default_rng(1)
    areas = rng.permutation(np.arange(1.0, 1001.0))
    members = np.arange(1000)
    picks = powder._pick(rng, members, np.ones(1000), 10, areas, stratified=True)
    assert sorted((areas[picks] - 1) // 100) == list(range(10))
    heavy = np.where(areas > 500, 3.0, 1.0)
    upper = sum(areas[powder._pick(rng, members, heavy, 10, areas, stratified=True)] > 500)
    assert upper in (7, 8)


def test_an_uncorrelated_order_keeps_the_thicknesses_and_pairs_them_within_a_quarter_sd():
    rng = np.random.default_rng(4)
    areas, thick = rng.lognormal(10.0, 0.4, 124), rng.lognormal(3.7, 0.5, 124)
    out = powder.uncorrelated_order(rng, areas, thick)
    assert sorted(out) == sorted(thick)
    assert abs(np.corrcoef(areas, out)[0, 1]) <= 0.25 / math.sqrt(123)


def test_stratified_samples_hold_the_powders_mean_mass_closer_than_independent_draws():
    """Seeds 1-8 of 124 particles: drawn independently, the mean mass falls about 7 % (sd) about
    the powder's (0.69 / sqrt(124) = 6.2 % expected); stratified, under 2.5 % and under half of that,
    while the areas and thicknesses still follow the measured means and the seed is recorded."""
    stats = powder.PowderStats.from_toml(datafiles.POWDER)
    mean = powder.mean_particle_mass_kg(stats)
    off = {False: [], True: []}
    pooled = []
    for stratified in off:
        for seed in range(1, 9):
            sample = powder.generate(124, seed, stats, stratified=stratified)
            assert sample["stratified"] is stratified and len(sample["particles"]) == 124
            off[stratified].append(np.mean([p["mass_kg"] for p in sample["particles"]]) / mean - 1.0)
            if stratified:
                pooled.extend(sample["particles"])
    independent, stratified = np.std(off[False], ddof=1), np.std(off[True], ddof=1)
    assert independent > 0.04 and stratified < 0.025 and stratified < 0.5 * independent
    got = powder.measured_statistics({"particles": pooled})
    assert got["area_um2"]["mean"] == pytest.approx(stats.area_mean, rel=0.03)
    assert got["thickness_um"]["mean"] == pytest.approx(stats.thickness_mean, rel=0.02)
    assert got["thickness_um"]["sd"] == pytest.approx(stats.thickness_sd, rel=0.10)


def test_the_default_draws_the_particles_of_the_validation_records():
    """Seeds 1-3 without stratification give, particle by particle, the masses the 30 deg records in
    docs/ were run with: the option leaves the recorded samples reproducible."""
    for seed, path in datafiles.SAMPLE_RECORDS_30DEG.items():
        record = json.loads(path.read_text())
        assert record["seed"] == seed
        masses = {p["id"]: p["mass_kg"] for p in powder.generate(124, seed)["particles"]}
        rows = record["member_figures"].values()
        assert len(rows) == 124
        assert all(r["erodent_mass_kg"] == pytest.approx(masses[r["particle_id"]], rel=1e-9) for r in rows)
