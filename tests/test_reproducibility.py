"""Reproducibility: the same scene (and seed) run twice gives identical results; 1 and 2 MPI
ranks give the same crater within a stated tolerance."""

import json

import numpy as np
import pytest

import datafiles
from erosim.analysis.dumps import read_dump
from erosim.cli import main as cli

# 1 vs 2 ranks: SPH sums run in another order on two ranks, so round-off differs and grows
# through plasticity; measured on tests/scenes/square_60um.toml (see docs/reliability.md)
# the crater depth and lip agree to well under a micrometre.  Tolerances: 0.5 um (1/120 of
# the spacing) on depth and lip, 1 % on areas and volumes, 1e-3 relative on the rebound.
LENGTH_TOL_UM = 0.5
AREA_REL = 0.01
REBOUND_REL = 1e-3


def _run(scene, out, nprocs=1):
    assert cli(["run", str(scene), "--out", str(out), "--np", str(nprocs), "--no-progress"]) == 0
    (run_dir,) = [p for p in out.iterdir() if p.is_dir()]
    return run_dir


def _numbers(summary):
    return {k: v for k, v in summary.items() if k not in ("wall_seconds", "cpu_seconds")}


def test_same_scene_twice_gives_identical_results(square_run, tmp_path):
    first, summary = square_run
    second = _run(datafiles.SQUARE_60UM, tmp_path / "again")
    assert _numbers(json.loads((second / "summary.json").read_text())) == _numbers(summary)
    assert (second / "target_final.dump").read_bytes() == (first / "target_final.dump").read_bytes()
    assert (second / "erodent.txt").read_bytes() == (first / "erodent.txt").read_bytes()


def _profile(run_dir):
    import h5py

    with h5py.File(run_dir / "results.h5") as h5:
        return h5["profile/x"][()], h5["profile/z"][()]


@pytest.mark.mpi
def test_one_and_two_ranks_give_the_same_crater(square_run, tmp_path):
    """The surfaces agree point by point, and so do the crater's measures.  The pile-up volume
    is compared as the raised part of the whole profile: the summary's pile-up counts only the
    raised stretches near the crater that rise above a tolerance (0.02 spacings), so a cell
    within nanometres of that threshold moves a stretch in or out (measured: profiles within
    2 nm, the summary's pile-up 3.3 % apart)."""
    first, one = square_run
    run_two = _run(datafiles.SQUARE_60UM, tmp_path / "np2", nprocs=2)
    two = json.loads((run_two / "summary.json").read_text())
    diff = {k: two[k] - one[k] for k in ("depth_um", "lip_um", "crater_area_um2", "pileup_volume_mm3",
                                         "rebound_speed_mps")}
    print("1 vs 2 ranks:", {k: f"{v:+.3g}" for k, v in diff.items()})
    assert abs(diff["depth_um"]) <= LENGTH_TOL_UM and abs(diff["lip_um"]) <= LENGTH_TOL_UM
    (x1, z1), (x2, z2) = _profile(first), _profile(run_two)
    np.testing.assert_array_equal(x1, x2)
    assert np.nanmax(np.abs(z2 - z1)) * 1e6 <= LENGTH_TOL_UM
    surface = float(np.nanmedian(z1[:10]))      # the far field, the same level for both
    raised1, raised2 = (np.nansum(np.clip(z - surface, 0.0, None)) for z in (z1, z2))
    assert raised2 == pytest.approx(raised1, rel=AREA_REL)
    assert two["crater_area_um2"] == pytest.approx(one["crater_area_um2"], rel=AREA_REL)
    assert two["crater_volume_mm3"] == pytest.approx(one["crater_volume_mm3"], rel=AREA_REL)
    assert two["rebound_speed_mps"] == pytest.approx(one["rebound_speed_mps"], rel=REBOUND_REL)
    assert (two["tumbling"], two["mechanism"], two["particles"]) == (one["tumbling"], one["mechanism"], one["particles"])


def test_same_sequence_and_seed_twice_identical_another_seed_differs(tmp_path):
    a = _run(datafiles.TINY_SEQUENCE, tmp_path / "a")
    b = _run(datafiles.TINY_SEQUENCE, tmp_path / "b")
    assert (a / "erodents.txt").read_text() == (b / "erodents.txt").read_text()
    assert json.loads((a / "dose.json").read_text()) == json.loads((b / "dose.json").read_text())
    for g in (1, 2, 3):
        name = f"target_group_{g}.dump"
        np.testing.assert_array_equal(read_dump(a / name), read_dump(b / name))
    other = tmp_path / "other.toml"
    other.write_text(datafiles.TINY_SEQUENCE.read_text().replace("seed = 17", "seed = 18"))
    c = _run(other, tmp_path / "c")
    assert (c / "erodents.txt").read_text() != (a / "erodents.txt").read_text()
    assert not np.array_equal(read_dump(c / "target_group_3.dump"), read_dump(a / "target_group_3.dump"))
