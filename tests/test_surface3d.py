"""erosim surface on a hand-built 3D target dump: a spherical dimple of known depth and volume,
a detached chip that the profilometer must not see, and Sa of a flat surface."""

import json
import math

import numpy as np
import pytest

from erosim.cli import main as cli

DX = 1e-6          # 1 um particles


def _block(n, nz):
    g = (np.arange(n) + 0.5 - 0.5 * n) * DX
    X, Y, Z = np.meshgrid(g, g, -(np.arange(nz) + 0.5) * DX, indexing="ij")
    return np.column_stack([X.ravel(), Y.ravel(), Z.ravel()])


def _write(path, pos, damage=None):
    damage = np.zeros(len(pos)) if damage is None else damage
    ids = np.arange(1, len(pos) + 1)
    head = (f"ITEM: TIMESTEP\n100\nITEM: NUMBER OF ATOMS\n{len(pos)}\nITEM: BOX BOUNDS ss ss ss\n"
            "-1 1\n-1 1\n-1 1\nITEM: ATOMS id x y z d_sph_D\n")
    with open(path, "w") as fh:
        fh.write(head)
        np.savetxt(fh, np.column_stack([ids, pos, damage]), fmt=["%d", "%.9g", "%.9g", "%.9g", "%.3g"])


def _measured(tmp_path, initial, final):
    """`erosim surface` of the final positions against the initial ones (1 um spacing): the
    surface.json it writes, and its output folder."""
    _write(tmp_path / "initial.dump", initial)
    _write(tmp_path / "final.dump", final)
    out = tmp_path / "out"
    assert cli(["surface", str(tmp_path / "final.dump"), "--initial", str(tmp_path / "initial.dump"),
                "--spacing-um", "1", "--out", str(out)]) == 0
    return json.loads((out / "surface.json").read_text()), out


def test_dimple_with_a_flying_chip(tmp_path, capsys):
    """Cap of radius 20 um and depth 6 um carved from a 80 x 80 x 10 um block: volume
    pi d^2 (3R - d) / 3 = 2035.8 um^3 (the carved 1 um cubes hold 2040: 0.2 %).  The carved
    particles keep their ids; 27 of them form a chip 30 um above the surface (detached, not a
    lip), the rest fly far off."""
    R, d = 20e-6, 6e-6
    full = _block(80, 10)
    inside = np.linalg.norm(full - np.array([0.0, 0.0, R - d]), axis=1) <= R
    final = full.copy()
    chip = np.nonzero(inside)[0][:27]
    final[chip] = _block(3, 3)[:27] + np.array([0.0, 0.0, 30e-6])
    rest = np.setdiff1d(np.nonzero(inside)[0], chip)
    final[rest] = final[rest] + np.array([0.0, 0.0, 200e-6]) + 3 * DX * np.arange(len(rest))[:, None] * [1, 0, 0]
    r, out = _measured(tmp_path, full, final)
    exact_um3 = math.pi * (d * 1e6) ** 2 * (3 * R * 1e6 - d * 1e6) / 3.0
    assert r["crater_volume_mm3"] * 1e9 == pytest.approx(exact_um3, rel=0.01)
    assert r["depth_um"] == pytest.approx(6.0, abs=1.0)
    assert r["lip_um"] == 0.0 and r["pileup_volume_mm3"] == 0.0                 # the chip is not seen
    assert r["removed_particles"] == int(inside.sum())
    assert r["evaluation_area_mm2"] == pytest.approx(79 * 79 * 1e-6)           # cell centres span 79 um
    assert (out / "surface_map.png").stat().st_size > 1000
    assert "depth" in capsys.readouterr().out


def test_flat_surface_has_zero_roughness_and_the_level_from_the_border(tmp_path):
    _write(tmp_path / "flat.dump", _block(30, 4))
    out = tmp_path / "o"
    assert cli(["surface", str(tmp_path / "flat.dump"), "--spacing-um", "1", "--out", str(out)]) == 0
    r = json.loads((out / "surface.json").read_text())
    assert r["Sa_um"] == pytest.approx(0.0, abs=1e-9) and r["depth_um"] == 0.0
    assert r["original_surface_m"] == pytest.approx(0.0, abs=1e-15)


def test_a_2d_dump_is_refused_with_the_missing_column(tmp_path, capsys):
    (tmp_path / "a.dump").write_text("ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n1\nITEM: BOX BOUNDS ss ss pp\n"
                                     "-1 1\n-1 1\n-1 1\nITEM: ATOMS id x y\n1 0 0\n")
    assert cli(["surface", str(tmp_path / "a.dump"), "--spacing-um", "1"]) == 2
    assert "missing z" in capsys.readouterr().err


def test_a_side_face_drawn_in_is_not_read_as_a_crater(tmp_path):
    """A flat 20 x 20 x 8 um block whose x = min face has drawn in by 1.3 um above the held
    base (the bottom two layers): the map over the original footprint would hold a row of cells
    with only the base, 6 um below the surface.  The map covers the top face as it stands: no
    crater, and the mapped width is one cell less."""
    full = _block(20, 8)
    final = full.copy()
    side = (full[:, 0] == full[:, 0].min()) & (full[:, 2] > -6 * DX)
    final[side, 0] += 1.3 * DX
    r, out = _measured(tmp_path, full, final)
    assert r["depth_um"] == pytest.approx(0.0, abs=1e-9)
    assert r["crater_volume_mm3"] == pytest.approx(0.0, abs=1e-18)
    assert r["evaluation_area_mm2"] == pytest.approx(18 * 19 * 1e-6, rel=0.02)
