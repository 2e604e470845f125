"""Scene files and HPC job scripts: validation messages, injection attempts, reference scripts."""

from pathlib import Path

import pytest
from hypothesis import given, settings, strategies as st

import datafiles
from erosim.launch.schedulers import JobError, JobRequest, job_script
from erosim.spec.scene import SceneError, load_scene, parse_scene

REFERENCE = Path(__file__).parent / "reference" / "jobs"
ROW2 = datafiles.WORKFLOWS / "rhomboid_2d" / "row2.toml"
MINIMAL = '[scene]\nname = "t"\n[erodent]\nspeed_mps = 30\n'

REFERENCE_JOBS = {
    "slurm_single.sh": JobRequest(name="rhomboid_row2", workdir="/scratch/erosim/runs/rhomboid_row2", scheduler="slurm",
                                  nodes=2, tasks_per_node=16, walltime="12:00:00", partition="compute",
                                  account="proj01"),
    "slurm_array.sh": JobRequest(name="isolated", workdir="/scratch/erosim/runs/isolated", scheduler="slurm",
                                 tasks_per_node=4, walltime="02:00:00", array=124),
    "pbs_single.sh": JobRequest(name="rhomboid_row2", workdir="/scratch/erosim/runs/rhomboid_row2", scheduler="pbs",
                                nodes=2, tasks_per_node=16, walltime="12:00:00", partition="workq"),
    "pbs_array.sh": JobRequest(name="isolated", workdir="/scratch/erosim/runs/isolated", scheduler="pbs",
                               tasks_per_node=4, walltime="02:00:00", array=124),
}


@pytest.mark.parametrize("name", sorted(REFERENCE_JOBS))
def test_job_scripts_match_the_reference(name):
    assert job_script(REFERENCE_JOBS[name]) == (REFERENCE / name).read_text()


@pytest.mark.parametrize("field, value", [
    ("name", "x; rm -rf ~"), ("name", "$(id)"), ("partition", "a b"), ("account", "`id`"),
    ("walltime", "1h"), ("walltime", "01:00:00; id"), ("workdir", "/tmp/a b"), ("workdir", "/tmp/$HOME"),
    ("nodes", 0), ("tasks_per_node", 2000), ("lmp", "lmp && id"),
])
def test_job_fields_cannot_inject_shell(field, value):
    req = JobRequest(**{**REFERENCE_JOBS["slurm_single.sh"].__dict__, field: value})
    with pytest.raises(JobError, match=field):
        job_script(req)


def test_the_ready_scene_loads_and_maps_to_si():
    scene = load_scene(ROW2)
    spec = scene.impact()
    assert spec.speed_mps == 46.0 and spec.long_diagonal_m == pytest.approx(4.75e-3)
    assert spec.spacing_m == pytest.approx(40e-6) and spec.erodent_density == 7800.0
    assert spec.rest_fraction == 0.01             # at rest: under 1 % of the launch energy, by default


@pytest.mark.parametrize("text, expected", [
    (MINIMAL.replace("speed_mps = 30", "speed_mps = -3"), "erodent.speed_mps: Input should be greater than 0"),
    (MINIMAL + "colour = 'red'\n", "erodent.colour: unknown key"),
    (MINIMAL + "[run]\nrest_fraction = 1.0\n", "run.rest_fraction: Input should be less than 1"),
    (MINIMAL.replace("speed_mps = 30", "speed_mps = 'fast'"), "erodent.speed_mps"),
    (MINIMAL.replace("speed_mps = 30", "speed_mps = nan"), "erodent.speed_mps"),
    (MINIMAL.replace("speed_mps = 30", "speed_mps = inf"), "erodent.speed_mps"),
    ('[scene]\nname = "t"\n', "needs an [erodent] table"),
    (MINIMAL.replace('name = "t"', 'name = "a b;shell id"'), "scene.name"),
    (MINIMAL + "[target]\nmaterial = 'unobtainium'\n", "material 'unobtainium' not in"),
    (MINIMAL + "[target]\nmaterial = 'x; shell id'\n", "target.material"),
    (MINIMAL + "[physics]\nrate_model = 'magic'\n", "physics.rate_model"),
    (MINIMAL + "[physics]\nkernel = 'Wendland'\n", "physics.kernel: Input should be 'wendland' or 'cubic'"),
    (MINIMAL + "[physics]\nkernel = 'cubic; shell id'\n", "physics.kernel"),
    (MINIMAL + "[target]\nspacing_um = 0\n", "target.spacing_um"),
    (MINIMAL + "[run]\nnprocs = 1.5\n", "run.nprocs"),
    (MINIMAL + "[erodent]\n", "not valid TOML"),
    ("[scene\nname=", "not valid TOML"),
    (MINIMAL + "[bogus]\nx = 1\n", "bogus: unknown key"),
])
def test_bad_scenes_name_the_item(text, expected):
    with pytest.raises(SceneError, match=None) as info:
        parse_scene(text, "s.toml")
    assert expected in str(info.value)


SAMPLE_3D = ('[scene]\nname = "s"\nkind = "sample_3d"\n[target]\nspacing_um = 20\ndimension = 3\n'
             "[sample]\nn_particles = 1\nspeed_mps = 100\n")


def test_the_kernel_is_refused_where_no_template_renders_it():
    parse_scene(SAMPLE_3D, "s.toml")                                   # the default kernel is fine
    with pytest.raises(SceneError, match='physics.kernel = "cubic" is not available for scene.kind sample_3d yet '
                                         r'\(allowed: wendland\)'):
        parse_scene(SAMPLE_3D + "[physics]\nkernel = 'cubic'\n", "s.toml")


SAMPLE_SCENES = {"isolated_3d.lmp.j2": SAMPLE_3D, "sequence_3d.lmp.j2": datafiles.OVERLAPPING_TINY.read_text()}
RHOMBOID_TEMPLATES = ["rhomboid_2d.lmp.j2", "rhomboid_slice_3d.lmp.j2", "sequence_2d.lmp.j2"]


def _rendered(template: str, extra: str) -> str:
    """The script `template` renders for a small scene of its kind with the TOML `extra` added:
    the 60 um square (2D, or the slice), the tiny sequence, or a sample scene whose particles are
    all one 40 um cube (generating the alumina sample takes seconds)."""
    from erosim.inputs.render import render
    from erosim.workflow.sample_impacts import member_specs, overlapping_spec

    if template in SAMPLE_SCENES:
        scene = parse_scene(SAMPLE_SCENES[template] + extra, "s.toml")
        cube = {"vertices_um": [[x, y, z] for z in (0, 40) for x, y in ((0, 0), (40, 0), (40, 40), (0, 40))],
                "faces": [[0, 3, 2, 1], [4, 5, 6, 7], [0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6], [3, 0, 4, 7]]}
        sample = {"particles": [{"id": k, "pieces": [cube], "orientation_quaternion": [1.0, 0.0, 0.0, 0.0]}
                                for k in range(scene.sample.n_particles)]}
        spec = member_specs(scene, sample)[0] if template == "isolated_3d.lmp.j2" else overlapping_spec(scene, sample)
        values = spec.template_values()
    elif template == "sequence_2d.lmp.j2":
        scene_file = datafiles.TINY_SEQUENCE
        values = parse_scene(scene_file.read_text() + extra, str(scene_file)).sequence_spec().template_values()
    else:
        scene_file = datafiles.SQUARE_60UM
        impact = parse_scene(scene_file.read_text() + extra, str(scene_file)).impact()
        impact = impact.model_copy(update={"dimension": 3 if "slice" in template else 2})
        assert impact.template_name() == template
        values = impact.template_values()
    return render(template, values)


@pytest.mark.parametrize("template", RHOMBOID_TEMPLATES)
@pytest.mark.parametrize("kernel", [None, "wendland", "cubic"])
def test_every_rhomboid_template_puts_the_kernel_on_the_pair_style(template, kernel):
    """2D, the thin 3D slice and the sequence: KERNEL is a variable the pair style uses; no
    kernel in the scene renders wendland, the pair style's own default (the runs as before)."""
    script = _rendered(template, "" if kernel is None else f"[physics]\nkernel = '{kernel}'\n")
    assert f"variable KERNEL index {kernel or 'wendland'}\n" in script
    (pair_style,) = [line for line in script.splitlines() if line.startswith("pair_style sph/solid")]
    assert " kernel ${KERNEL} " in pair_style


@pytest.mark.parametrize("template", RHOMBOID_TEMPLATES + sorted(SAMPLE_SCENES))
@pytest.mark.parametrize("surface", [None, "exact", "planes"])
def test_every_erodent_template_puts_the_contact_surface_on_fix_erodent(template, surface):
    """contact.surface reaches fix erodent's surface keyword in every template; no surface in
    the scene renders exact, the fix's own default."""
    script = _rendered(template, "" if surface is None else f"[contact]\nsurface = '{surface}'\n")
    assert f"variable SURFACE index {surface or 'exact'}\n" in script
    fix_at = script.index("fix ero all erodent ")
    fix_command = script[fix_at:script.index("\nfix_modify ero", fix_at)]
    assert " surface ${SURFACE} " in fix_command


def test_a_contact_surface_other_than_exact_or_planes_is_refused_by_name():
    with pytest.raises(SceneError) as info:
        parse_scene(MINIMAL + "[contact]\nsurface = 'round'\n", "s.toml")
    assert "contact.surface: Input should be 'exact' or 'planes'" in str(info.value)


def test_bad_scene_files(tmp_path):
    for content, expected in ((b"", "empty"), (b"\xff\xfe[scene]", "not UTF-8"), (b"x" * 1_000_001, "larger than")):
        path = tmp_path / "s.toml"
        path.write_bytes(content)
        with pytest.raises(SceneError, match=expected):
            load_scene(path)
    with pytest.raises(SceneError, match="not found"):
        load_scene(tmp_path / "missing.toml")


@settings(max_examples=300, deadline=None)
@given(st.text(max_size=300))
def test_any_text_gives_a_scene_or_a_scene_error(text):
    try:
        parse_scene(text, "fuzz.toml")
    except SceneError:
        pass


values = st.recursive(st.none() | st.booleans() | st.integers() | st.floats() | st.text(max_size=20),
                      lambda c: st.lists(c, max_size=3) | st.dictionaries(st.text(max_size=8), c, max_size=3),
                      max_leaves=10)


@settings(max_examples=300, deadline=None)
@given(st.dictionaries(st.sampled_from(["scene", "target", "physics", "erodent", "contact", "run", "x"]),
                       st.dictionaries(st.text(max_size=12), values, max_size=4), max_size=6))
def test_any_structure_gives_a_scene_or_a_scene_error(data):
    import tomllib

    def toml_value(v):
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, (int, float)):
            return repr(v).replace("inf", "inf").replace("nan", "nan")
        if isinstance(v, str):
            return '"' + v.encode("unicode_escape").decode().replace('"', '\\"') + '"'
        return '"x"'

    lines = []
    for table, body in data.items():
        lines.append(f"[{table}]")
        for k, v in body.items():
            lines.append(f'"{k.encode("unicode_escape").decode()}" = {toml_value(v)}')
    text = "\n".join(lines)
    try:
        tomllib.loads(text)
    except tomllib.TOMLDecodeError:
        return
    try:
        parse_scene(text, "fuzz.toml")
    except SceneError:
        pass
