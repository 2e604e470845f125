"""Malformed inputs the other modules do not already try: material data, sample files, meshes
for samples, erodent files and fix erodent arguments, and scenes through `erosim run`.  Each
is refused with a message naming the item, and nothing is left half-written (the output
directory is checked afterwards)."""

import copy
import functools
import json

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

import datafiles
from erosim.cli import main as cli
from erosim.samples import sample_file
from erosim.samples.read_sample import SampleError, load_sample, parse_sample
from erosim.spec.materials import rigid_material, target_material
from erosim.spec.scene import SceneError, parse_scene
from test_erodent import _script

# ------------------------------------------------------------------ material data (TOML)

COPPER = """
[cu]
description = "test copper"
density = 8960.0
shear_modulus = 46.0e9
melting_temperature = 1356.0
reference_temperature = 296.0
specific_heat = 383.0
poisson_ratio = 0.34
[cu.johnson_cook]
A = 90.0e6
B = 292.0e6
n = 0.31
m = 1.09
[cu.linear_eos]
bulk_modulus = 140.0e9
[cu.johnson_cook_failure]
D1 = 0.54
D2 = 4.89
D3 = -3.03
"""


def _edit(old, new):
    assert old in COPPER
    return COPPER.replace(old, new)


@pytest.mark.parametrize("text, name, expected", [
    (_edit("shear_modulus = 46.0e9\n", ""), "cu", "cu.shear_modulus: Field required"),
    (_edit("density = 8960.0", "density = nan"), "cu", "cu.density: Input should be a finite number"),
    (_edit("B = 292.0e6", "B = inf"), "cu", "cu.johnson_cook.B: Input should be a finite number"),
    (_edit("D3 = -3.03", "D3 = nan"), "cu", "cu.johnson_cook_failure.D3: Input should be a finite number"),
    (_edit("specific_heat = 383.0", "specific_heat = -383.0"), "cu", "cu.specific_heat: Input should be greater than 0"),
    (_edit("n = 0.31", "n = 1.31"), "cu", "cu.johnson_cook.n: Input should be less than or equal to 1"),
    (_edit("density = 8960.0", 'density = "8960 kg/m3"'), "cu", "cu.density: Input should be a valid number"),
    (_edit("shear_modulus", "sheer_modulus"), "cu", "unknown key 'sheer_modulus'"),
    (_edit("m = 1.09", "m = 1.09\nAA = 1"), "cu", "cu.johnson_cook.AA: unknown key"),
    (_edit("poisson_ratio = 0.34", "poisson_ratio = nan"), "cu", "poisson_ratio = nan is not a finite number"),
    (_edit("melting_temperature = 1356.0", "melting_temperature = 200.0"), "cu",
     "melting_temperature must exceed reference_temperature"),
    (_edit("[cu.linear_eos]\nbulk_modulus = 140.0e9\n", ""), "cu", "needs an EOS"),
    (_edit("D1 = 0.54", "D1 = -5.0"), "cu", "failure strain at zero triaxiality"),
    (COPPER + "[cu.gruneisen]\nrho0 = 8960.0\nsound_speed = 3940.0\nS1 = 2.5\ngamma0 = 2.0\n", "cu",
     "cu.gruneisen.S1: Input should be less than 2"),
    (COPPER, "unobtainium", "material 'unobtainium' not in"),
    ("version = 3\n" + COPPER, "version", "'version' is a value, not a material table"),
    (COPPER + "[cu\n", "cu", "not valid TOML"),
])
def test_bad_material_data_names_the_material_and_key(tmp_path, text, name, expected):
    path = tmp_path / "materials.toml"
    path.write_text(text)
    with pytest.raises(ValueError) as info:
        target_material(name, path)
    assert expected in str(info.value)
    assert str(path) in str(info.value)


def test_bad_material_files(tmp_path):
    path = tmp_path / "m.toml"
    for content, expected in ((b"", "is empty"), (b"[cu]\ndensity = 1\xff\n", r"not UTF-8 text \(byte 16\)")):
        path.write_bytes(content)
        with pytest.raises(ValueError, match=expected):
            target_material("cu", path)
    with open(path, "wb") as fh:                       # sparse: costs no disk
        fh.truncate(10_000_001)
    with pytest.raises(ValueError, match="larger than"):
        target_material("cu", path)
    with pytest.raises(ValueError, match="not found"):
        target_material("cu", tmp_path / "missing.toml")
    path.write_text("[grit]\ndescription = 'no density'\n")
    with pytest.raises(ValueError, match="material 'grit': missing key 'density'"):
        rigid_material("grit", path)


def test_the_shipped_materials_pass_and_a_rigid_one_is_no_target():
    assert target_material("al6061_t6", datafiles.MATERIALS).gruneisen.S1 == 1.4
    assert target_material("ofhc_copper", datafiles.MATERIALS).bulk_modulus == 140.0e9
    with pytest.raises(SceneError, match="material 'alumina':\n  alumina.shear_modulus: Field required"):
        parse_scene('[scene]\nname = "t"\n[erodent]\nspeed_mps = 30\n[target]\nmaterial = "alumina"\n')


# ------------------------------------------------------------------ sample files (JSON)

def _rhomboid_sample():
    parts = sample_file.rhomboids(2, 1, 45.0, 200.0, 100.0, 7800.0)
    return {"schema_version": 1, "kind": "rhomboid", "seed": 1, "n": 2, "density_kg_m3": 7800.0, "particles": parts}


@functools.lru_cache(maxsize=1)
def _powder_text():
    from erosim.samples import powder

    return json.dumps({"schema_version": 1, **powder.generate(3, seed=7)})


def _powder_sample():
    return json.loads(_powder_text())          # generated once (a second), copied per case


def _break(sample, change):
    s = copy.deepcopy(sample)
    change(s)
    return s


def _p0(s):
    return s["particles"][0]


def _piece(s):
    return _p0(s)["pieces"][0]


def _concave(s):
    _piece(s)["vertices_um"][0][0] = 10.0            # pull a corner of the rhombus inwards


def _bow_tie(s):
    # swap two corners of the rhombic prism's top and bottom: the side faces cross each other
    v = _piece(s)["vertices_um"]
    v[0], v[1] = v[1], v[0]
    v[4], v[5] = v[5], v[4]


def _lopsided_bow_tie(s):
    # the same, with one lobe larger: the crossing faces now enclose a non-zero volume
    _bow_tie(s)
    v = _piece(s)["vertices_um"]
    for k in (0, 4):
        v[k][1] *= 1.5


def _convex_powder(s):
    return next(p for p in s["particles"] if p["convex"])


SAMPLE_CASES = [
    ("rhomboid", lambda s: s["particles"].__setitem__(1, {**s["particles"][1], "id": 1}), "particle 1: id used twice"),
    ("rhomboid", lambda s: _p0(s).__setitem__("mass_kg", 1000 * _p0(s)["mass_kg"]), "particle 1: mass_kg"),
    ("rhomboid", lambda s: _p0(s).__setitem__("orientation_quaternion", [1.0, 1.0, 0.0, 0.0]), "quaternion norm"),
    ("rhomboid", lambda s: _p0(s).__setitem__("colour", "red"), "particle 1 (entry 0): colour: unknown key"),
    ("rhomboid", lambda s: _p0(s).pop("mass_kg"), "particle 1 (entry 0): mass_kg: Field required"),
    ("rhomboid", lambda s: _p0(s).__setitem__("thickness_um", "100 um"), "thickness_um: Input should be a valid number"),
    ("rhomboid", lambda s: _p0(s).__setitem__("id", "1"), "id: Input should be a valid integer"),
    ("rhomboid", lambda s: _p0(s).__setitem__("thickness_um", -1.0), "thickness_um: Input should be greater than 0"),
    ("rhomboid", lambda s: s.__setitem__("n", 5), "n = 5 but 2 particles are listed"),
    ("rhomboid", lambda s: s.__setitem__("schema_version", 2), "schema_version"),
    ("rhomboid", lambda s: s.__setitem__("kind", "sand"), "kind"),
    ("rhomboid", lambda s: _piece(s)["faces"].pop(), "particle 1 piece 1: open mesh"),
    ("rhomboid", lambda s: _piece(s)["faces"].__setitem__(0, [0, 0, 1]), "particle 1 piece 1: face 0 is degenerate"),
    ("rhomboid", lambda s: _piece(s)["faces"].__setitem__(0, [0, 1, 99]), "particle 1 piece 1: face 0 [0, 1, 99]"),
    ("rhomboid", lambda s: _piece(s).__setitem__("faces", [f[::-1] for f in _piece(s)["faces"]]),
     "particle 1 piece 1: inside-out"),
    ("rhomboid", _concave, "particle 1 piece 1: not convex"),
    ("rhomboid", _bow_tie, "particle 1 piece 1: zero volume"),
    ("rhomboid", _lopsided_bow_tie, "particle 1 piece 1: inside-out or self-intersecting"),
    ("rhomboid", lambda s: _piece(s)["vertices_um"].__setitem__(0, [1.0, 2.0]), "vertices_um.0: List should have at least 3"),
    ("powder", lambda s: _convex_powder(s).__setitem__("outline_um", [_convex_powder(s)["outline_um"][i] for i in (0, 2, 1, 3)]),
     "outline_um is self-intersecting"),
    ("powder", lambda s: _convex_powder(s).__setitem__("outline_um", _convex_powder(s)["outline_um"][::-1]),
     "outline_um is degenerate or clockwise"),
    ("powder", lambda s: _convex_powder(s).__setitem__("area_um2", 2 * _convex_powder(s)["area_um2"]),
     "area_um2 = "),
]


@pytest.mark.parametrize("base, change, expected", SAMPLE_CASES, ids=[c[2][:40] for c in SAMPLE_CASES])
def test_bad_sample_records_name_the_particle_and_field(base, change, expected):
    sample = _rhomboid_sample() if base == "rhomboid" else _powder_sample()
    parse_sample(json.dumps(sample), "s.json")                     # the unbroken one loads
    with pytest.raises(SampleError) as info:
        parse_sample(json.dumps(_break(sample, change)), "s.json")
    assert expected in str(info.value)
    assert str(info.value).startswith("s.json")


def _leaves(obj, path=()):
    if isinstance(obj, dict):
        for k, v in obj.items():
            yield from _leaves(v, path + (k,))
    elif isinstance(obj, list):
        for i, v in enumerate(obj[:3]):
            yield from _leaves(v, path + (i,))
    else:
        yield path


FUZZ_BASE = _rhomboid_sample()
FUZZ_LEAVES = list(_leaves(FUZZ_BASE))


@settings(max_examples=300, deadline=None)
@given(st.sampled_from(FUZZ_LEAVES),
       st.none() | st.booleans() | st.integers() | st.floats() | st.text(max_size=20) | st.lists(st.floats(), max_size=4))
def test_any_changed_sample_field_gives_a_sample_or_a_sample_error(path, value):
    s = copy.deepcopy(FUZZ_BASE)
    node = s
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value
    try:
        parse_sample(json.dumps(s), "fuzz.json")
    except SampleError:
        pass


@pytest.mark.parametrize("text, expected", [
    ('{"schema_version": NaN}', "NaN is not a number a sample may hold"),
    ('{"schema_version": Infinity}', "Infinity is not a number a sample may hold"),
    ('{"n": 1, "n": 2}', "key 'n' appears twice"),
    ('{"schema_version": 1,', "not valid JSON"),
    ("[1, 2]", "holds one JSON object, not list"),
])
def test_bad_sample_text(text, expected):
    with pytest.raises(SampleError, match=expected):
        parse_sample(text, "s.json")


def test_nan_vertex_in_a_written_sample(tmp_path):
    text = json.dumps(_rhomboid_sample()).replace("100.0, ", "NaN, ", 1)
    with pytest.raises(SampleError, match="NaN is not a number"):
        parse_sample(text)


def test_bad_sample_files(tmp_path):
    path = tmp_path / "s.json"
    for content, expected in ((b"", "is empty"), (b'{"kind": "\xff"}', r"not UTF-8 text \(byte 10\)")):
        path.write_bytes(content)
        with pytest.raises(SampleError, match=expected):
            load_sample(path)
    with open(path, "wb") as fh:
        fh.truncate(64_000_001)
    with pytest.raises(SampleError, match="larger than the 64000000"):
        load_sample(path)
    with pytest.raises(SampleError, match="not found"):
        load_sample(tmp_path / "missing.json")


def test_generated_samples_load_back(tmp_path):
    for kind, extra in (("alumina", []), ("rhomboid", []), ("sphere", ["--diameter-um", "100"])):
        out = tmp_path / f"{kind}.json"
        assert cli(["sample", kind, "-n", "5", "--seed", "3", "-o", str(out)] + extra) == 0
        sample = load_sample(out)
        assert len(sample.particles) == 5 and sample.seed == 3


# ------------------------------------------------------------------ meshes for `erosim sample polyhedron`

CUBE_V = ["v 0 0 0", "v 1 0 0", "v 1 1 0", "v 0 1 0", "v 0 0 1", "v 1 0 1", "v 1 1 1", "v 0 1 1"]
CUBE_F = ["f 1 4 3 2", "f 5 6 7 8", "f 1 2 6 5", "f 2 3 7 6", "f 3 4 8 7", "f 4 1 5 8"]


def _obj(vertices=CUBE_V, faces=CUBE_F):
    return "\n".join(vertices + faces) + "\n"


@pytest.mark.parametrize("name, content, expected", [
    ("inside_out.obj", _obj(faces=["f " + " ".join(f.split()[1:][::-1]) for f in CUBE_F]), "inside-out"),
    ("degenerate.obj", _obj(faces=["f 1 1 2"] + CUBE_F), "face 0 is degenerate"),
    ("flat.obj", _obj(vertices=[v[:-1] + "0" for v in CUBE_V]), "zero volume"),
    ("nan.obj", _obj(vertices=["v nan 0 0"] + CUBE_V[1:]), "non-finite vertex coordinates"),
    ("short.obj", _obj(vertices=["v 0 0"] + CUBE_V[1:]), "short.obj:1: bad vertex line"),
    ("missing_vertex.obj", _obj(faces=CUBE_F[:-1] + ["f 4 1 5 9"]), "refers to a vertex that does not exist"),
    ("empty.obj", "", "the mesh file is empty"),
    ("latin1.obj", "# caf\xe9\n" + _obj(), "not UTF-8 text"),
    ("cube.ply", _obj(), "unknown mesh format '.ply'"),
    ("cut.stl", b"\0" * 80 + (12).to_bytes(4, "little") + b"\0" * 100, "binary STL truncated (12 triangles announced)"),
    ("cut_ascii.stl", "solid c\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nendloop\nendfacet\nendsolid\n",
     "not a whole number of triangles"),
])
def test_bad_meshes_stop_erosim_sample_and_write_nothing(tmp_path, capsys, name, content, expected):
    mesh = tmp_path / name
    if isinstance(content, bytes):
        mesh.write_bytes(content)
    else:
        mesh.write_text(content, encoding="latin-1" if name.startswith("latin1") else "utf-8")
    out = tmp_path / "out"
    code = cli(["sample", "polyhedron", "--mesh", str(mesh), "-n", "2", "--seed", "1", "-o", str(out / "s.json")])
    assert code == 2
    err = capsys.readouterr().err
    assert err.startswith("erosim sample: error: ") and expected in err and name.split(".")[0] in err
    assert not out.exists() or list(out.iterdir()) == []


# ------------------------------------------------------------------ erodent files and fix erodent arguments

POS = " density 7800\n position 4e-4 4e-4 1e-3\n"
BOX = " shape box 1e-4 1e-4 1e-4\n"


def _bow_tie_piece(top=2e-4):
    # an outline whose edges cross (0,0)-(2,2)-(2,0)-(0,2), extruded: self-intersecting
    q = [(0, 0), (2e-4, 2e-4), (2e-4, 0), (0, top)]
    verts = [f" {x} {y} {z}" for z in (0, 1e-4) for x, y in q]
    faces = [" 4 3 2 1 0", " 4 4 5 6 7"] + [f" 4 {k} {(k + 1) % 4} {4 + (k + 1) % 4} {4 + k}" for k in range(4)]
    return " piece 8 6\n" + "\n".join(verts + faces) + "\n"


ERODENT_CASES = [
    ("erodent 1\n" + POS + BOX + "end\nerodent 1\n" + POS + BOX + "end\n", "erodent id 1 is used twice"),
    ("erodent 1\n density 7800\n position nan 4e-4 1e-3\n" + BOX + "end\n", "not a finite number"),
    ("erodent 1\n density 7800\n position 4e-4 4e-4 1e-3\n velocity 0 0 -inf\n" + BOX + "end\n", "not a finite number"),
    ("erodent 1\n" + POS + BOX, "erodent 1: missing 'end'"),
    ("erodent 1\n" + POS + " colour red\n" + BOX + "end\n", "unknown keyword 'colour'"),
    ("erodent 1\n density 7800 kg/m3\n position 4e-4 4e-4 1e-3\n" + BOX + "end\n", "unknown keyword 'kg/m3'"),
    ("erodent 1\n" + POS + " shape box 1e-4 -1e-4 1e-4\nend\n", "box sizes must be > 0"),
    ("erodent 1\n" + POS + _bow_tie_piece() + "end\n", "erodent 1 piece 1: zero volume"),
    ("erodent 1\n" + POS + _bow_tie_piece(top=1e-4) + "end\n", "erodent 1 piece 1"),
    ("erodent 1\n" + POS + " shape hull 4\n 0 0 0\n 1e-4 0 0\n 0 1e-4 0\n 1e-4 1e-4 0\nend\n", "coplanar or degenerate"),
    ("erodent 1\n" + POS + " piece 4 4\n 0 0 0\n 1e-4 0 0\n 0 1e-4 0\n 0 0 1e-4\n"
     " 3 0 0 1\n 3 0 1 3\n 3 0 3 2\n 3 1 2 3\nend\n", "erodent 1 piece 1: face 0 repeats vertex 0"),
    ("erodent 1\n" + POS + " shape sphere 1e-4\nend\n", "shape 'sphere' unknown"),
    ("", "no erodent defined"),
    ("# only a comment\n", "no erodent defined"),
]


@pytest.mark.parametrize("definition, expected", ERODENT_CASES, ids=[c[1][:40] for c in ERODENT_CASES])
def test_bad_erodent_files_are_named(lammps, tmp_path, definition, expected):
    script = _script(tmp_path, f"fix ero all erodent file {tmp_path / 'erodents.txt'} radius 5e-5\nrun 5\n",
                     {"erodents.txt": definition})
    result = lammps(script, check=False)
    assert not result.ok
    message = result.error_message()
    assert expected in message and "erodents.txt" in message
    assert [p.name for p in result.workdir.iterdir()] == ["log.lammps"]      # stopped before any output


def test_non_utf8_and_missing_erodent_files(lammps, tmp_path):
    (tmp_path / "bytes.txt").write_bytes(b"\xff\xfe erodent 1\n")
    script = _script(tmp_path, f"fix ero all erodent file {tmp_path / 'bytes.txt'} radius 5e-5\nrun 5\n")
    assert "expected 'erodent <id>'" in lammps(script, check=False).error_message()
    script = _script(tmp_path, f"fix ero all erodent file {tmp_path / 'none.txt'} radius 5e-5\nrun 5\n")
    assert "cannot open erodent file" in lammps(script, check=False, subdir="b").error_message()


BODY = "fix ero all erodent body 1 density 7800 position 4e-4 4e-4 1e-3 shape box 1e-4 1e-4 1e-4 end"


@pytest.mark.parametrize("args, expected", [
    ("radius -5e-5", "radius = -5e-05 must be > 0"),
    ("radius 5e-5 friction 3", "friction = 3 must be in [0, 2]"),
    ("radius 5e-5 damping 2", "damping = 2 (fraction of critical) must be in [0, 1]"),
    ("radius 5e-5 stiffness_factor 0", "stiffness_factor = 0 must be in (0, 100]"),
    ("radius 5e-5 stiffness -1", "stiffness = -1 must be > 0"),
    ("radius 5e-5 trajectory 0 t.txt", "trajectory interval = 0 must be >= 1"),
    ("radius 5e-5 erodent_substeps 0", "erodent_substeps = 0 must be in [1, 1000] or auto"),
    ("radius 5e-5 substep_angle 1.5", "substep_angle = 1.5 must be in (0, 1] (radians a substep)"),
    ("radius 5e-5 up x", "up = x must be y or z (the target's outward normal)"),
    ("radius 5e-5 at_rest 1.5 1e-6", "at_rest fraction = 1.5 must be in (0, 1) (of the launch kinetic energy)"),
    ("radius 5e-5 at_rest 0.01 0", "at_rest time = 0 must be > 0 (seconds)"),
    ("radius 5e-5 at_rest 0.01", "keyword 'at_rest' needs 2 value(s)"),
    ("radius 5e-5 spring 3", "unknown keyword 'spring'"),
    ("radius", "keyword 'radius' needs 1 value(s)"),
])
def test_bad_fix_erodent_arguments_name_the_keyword(lammps, tmp_path, args, expected):
    result = lammps(_script(tmp_path, f"{BODY} {args}\nrun 1\n"), check=False)
    assert not result.ok and expected in result.error_message()


# ------------------------------------------------------------------ scenes through `erosim run`: nothing left behind

MINIMAL = '[scene]\nname = "t"\n[erodent]\nspeed_mps = 30\n'


@pytest.mark.parametrize("text, expected", [
    (MINIMAL + "[target]\nmaterial = 'alumina'\n", "alumina.shear_modulus: Field required"),
    (MINIMAL.replace('"t"', '"t"\nkind = "sequence_2d"'), "needs a [sequence] table"),
    (MINIMAL + "[sequence]\nn_erodents = 2\nimpact_width_um = 100\nseed = 1\n", "needs scene.kind"),
    (MINIMAL.replace('"t"', '"t"\nkind = "sequence_2d"') + "[sequence]\nn_erodents = 2\nimpact_width_um = 100\nseed = -1\n",
     "sequence.seed: Input should be greater than or equal to 0"),
    (MINIMAL.replace("speed_mps = 30", "speed_mps = 30\nalpha_deg = 120"), "erodent.alpha_deg"),
    (MINIMAL.replace("speed_mps = 30", "speed_mps = '30 m/s'"), "erodent.speed_mps: Input should be a valid number"),
    (MINIMAL.replace("speed_mps = 30", "speed_mps = 30\nmaterial = 'contact'"), "material 'contact': missing key 'density'"),
    (MINIMAL + "[run]\ndump_every = 0\n", "run.dump_every"),
    (MINIMAL + "[run]\nnprocs = 0\n", "run.nprocs"),
    (MINIMAL.replace("speed_mps = 30", "speed_mps = 30\nspeed_mps = 40"), "not valid TOML"),
    ('[scene]\nkind = "rhomboid_2d"\n[erodent]\nspeed_mps = 30\n', "scene.name: Field required"),
    (MINIMAL + "[target]\nwidth_um = -6000\n", "target.width_um"),
    (MINIMAL + "[physics]\nkernel = 'gauss'\n", "physics.kernel: Input should be 'wendland' or 'cubic' (got 'gauss')"),
    (MINIMAL + "[target]\nboundary = 'free'\n", "target.boundary: Input should be 'held' or 'absorbing' (got 'free')"),
    (MINIMAL.replace('"t"', '"t"\nkind = "sequence_2d"') + "[target]\nboundary = 'absorbing'\n"
     "[sequence]\nn_erodents = 2\nimpact_width_um = 100\nseed = 1\n",
     "target.boundary = \"absorbing\" is not available for scene.kind sequence_2d yet (allowed: held)"),
])
def test_bad_scenes_stop_erosim_run_before_any_directory(tmp_path, capsys, text, expected):
    scene = tmp_path / "s.toml"
    scene.write_text(text)
    out = tmp_path / "runs"
    assert cli(["run", str(scene), "--out", str(out), "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("erosim run: error: ") and expected in err
    assert not out.exists()


def test_resume_of_something_that_is_not_a_run(tmp_path, capsys):
    assert cli(["run", "--resume", str(tmp_path)]) == 2
    assert "not an erosim run directory (no scene.json)" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


def test_quaternion_norm_of_samples_is_checked_like_the_plugin():
    """The sample reader and fix erodent agree on the unit-norm tolerance (1e-6)."""
    s = _rhomboid_sample()
    q = np.array(s["particles"][0]["orientation_quaternion"])
    s["particles"][0]["orientation_quaternion"] = list(q * (1 + 5e-7))
    parse_sample(json.dumps(s))
    s["particles"][0]["orientation_quaternion"] = list(q * (1 + 5e-6))
    with pytest.raises(SampleError, match="quaternion norm"):
        parse_sample(json.dumps(s))
