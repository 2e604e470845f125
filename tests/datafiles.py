"""Every file the tests read, named in one place."""

from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
WORKFLOWS = ROOT / "workflows"
DATA = ROOT / "data"

WAVE_BAR = WORKFLOWS / "verification" / "in.wave_bar.lmp"
SIMPLE_SHEAR = WORKFLOWS / "verification" / "in.simple_shear.lmp"
EOS_COMPRESSION = WORKFLOWS / "verification" / "in.eos_compression.lmp"
TAYLOR_BAR = WORKFLOWS / "taylor_bar" / "in.taylor_bar.lmp"
RESTART_BLOCK = WORKFLOWS / "verification" / "in.restart_block.lmp"
ABSORBING_BAR = WORKFLOWS / "verification" / "in.absorbing_bar.lmp"
GRADED_BLOCK = WORKFLOWS / "verification" / "in.graded_block.lmp"   # fine band over coarse particles
GRADED_WAVE = WORKFLOWS / "verification" / "in.graded_wave.lmp"     # a pulse across the two spacings
GRADED_BLOCK_3D = WORKFLOWS / "verification" / "in.graded_block_3d.lmp"   # the graded block in 3D
GRADED_WAVE_3D = WORKFLOWS / "verification" / "in.graded_wave_3d.lmp"     # the pulse in 3D

MATERIALS = DATA / "materials.toml"
RHOMBOID_IMPACTS = DATA / "rhomboid_impacts_al6061.csv"
POWDER = DATA / "powder_alumina_150um.toml"
BLASTING = DATA / "blasting_conditions.toml"
ERODENT_BLOCK = WORKFLOWS / "verification" / "in.erodent_block.lmp"
SAMPLE_3D_SCENES = [WORKFLOWS / "sample_3d" / f"alumina_{a}deg{s}.toml" for a in (90, 30) for s in ("", "_10um")]
# the second and third independent samples of the 10 um scenes (seeds 2 and 3)
SAMPLE_3D_SEEDED = {a: [WORKFLOWS / "sample_3d" / f"alumina_{a}deg_10um_seed{k}.toml" for k in (2, 3)] for a in (90, 30)}
# the three 30 deg samples at the reference's 5 um (seed 1: the original scene), for shares set
# beside the 10 um records, and the 10 um scene of each
SAMPLE_3D_5UM = {1: WORKFLOWS / "sample_3d" / "alumina_30deg.toml",
                 **{k: WORKFLOWS / "sample_3d" / f"alumina_30deg_5um_seed{k}.toml" for k in (2, 3)}}
# the sample scenes on graded targets, each beside the uniform scene it grades
SAMPLE_3D_GRADED = {WORKFLOWS / "sample_3d" / f"{g}.toml": WORKFLOWS / "sample_3d" / f"{u}.toml" for g, u in [
    ("alumina_90deg_10um_graded", "alumina_90deg_10um"), ("alumina_30deg_10um_graded", "alumina_30deg_10um"),
    ("alumina_30deg_5um_graded", "alumina_30deg")]}
SAMPLE_3D_10UM_30DEG = {1: WORKFLOWS / "sample_3d" / "alumina_30deg_10um.toml",
                        **{k: WORKFLOWS / "sample_3d" / f"alumina_30deg_10um_seed{k}.toml" for k in (2, 3)}}
# the 30 deg validation records of the three seeds (docs/): the particles each member struck
DOCS = ROOT / "docs"
SAMPLE_RECORDS_30DEG = {k: DOCS / f"sample_alumina_30deg_10um{'' if k == 1 else f'_seed{k}'}.json" for k in (1, 2, 3)}
# the reference's erosion-rate scenes: four angles, and 30 deg without thermal softening
OVERLAPPING_3D_SCENES = [WORKFLOWS / "overlapping_3d" / f"alumina_{a}deg.toml" for a in (15, 30, 45, 60)]
OVERLAPPING_3D_NO_THERMAL = WORKFLOWS / "overlapping_3d" / "alumina_30deg_no_thermal.toml"
OVERLAPPING_TINY = WORKFLOWS / "overlapping_3d" / "tiny.toml"  # four particles, two groups, at 25 um

SCENES = Path(__file__).resolve().parent / "scenes"
SQUARE_60UM = SCENES / "square_60um.toml"      # 8 s impact, for faults and reproducibility
TINY_SCENE = SCENES / "tiny.toml"              # 1 s run, for disk and concurrency tests
TINY_SEQUENCE = SCENES / "tiny_sequence.toml"  # 3 launch groups in seconds, seeded
HELD_BLOCK_2D = SCENES / "held_block_2d.lmp"   # a held 2D elastic block to include before erodents
MICROBLASTER_90 = WORKFLOWS / "microblaster" / "plate_90deg.toml"
MICROBLASTER_30 = WORKFLOWS / "microblaster" / "plate_30deg.toml"
