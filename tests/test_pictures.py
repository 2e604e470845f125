"""Pictures: the erodent outline drawn at a known time (geometry, not pixels), checked by hand
and against fix erodent's own VTK geometry; snapshot and GIF files with the right frames."""

import math
import textwrap

import numpy as np
import pytest
from PIL import Image

import datafiles
from erosim.analysis.dumps import DumpFrame
from erosim.analysis.erodents import (COL, TRAJECTORY_COLUMNS, ErodentShape, outline_at, parse_erodent_file,
                                      read_trajectories, rhomboid_outline)
from erosim.analysis.pictures import animate_2d, erodent_outlines, field_column, snapshot_2d, snapshot_3d


def _spinning_rows(psi0, omega, times, x0=(0.0, 0.0), v=(0.0, 0.0), active=1.0):
    """Trajectory rows of an erodent whose principal frame starts at angle psi0 (arbitrary, as
    for a square) and turns at omega."""
    rows = np.zeros((len(times), len(TRAJECTORY_COLUMNS)))
    rows[:, COL["time"]] = times
    rows[:, COL["step"]] = np.arange(len(times)) * 20
    rows[:, COL["id"]] = 1
    rows[:, COL["x"]] = x0[0] + v[0] * np.asarray(times)
    rows[:, COL["y"]] = x0[1] + v[1] * np.asarray(times)
    psi = psi0 + omega * np.asarray(times)
    rows[:, COL["qw"]], rows[:, COL["qz"]] = np.cos(0.5 * psi), np.sin(0.5 * psi)
    rows[:, COL["wz"]] = omega
    rows[:, COL["active"]] = active
    return rows


def test_square_outline_after_a_quarter_turn_by_hand():
    """A square of diagonal 2 (vertices (+-1, 0), (0, +-1)) launched at phi0 = 0 whose principal
    frame happens to start at 1 rad: after a quarter turn and a shift of (3, -1) its vertices
    are the same four points rotated 90 deg, about (3, -1)."""
    square = ErodentShape(rhomboid_outline(45.0, 2.0), 0.0)
    rows = _spinning_rows(1.0, 0.5 * math.pi, [0.0, 1.0, 2.0], x0=(0.0, 0.0), v=(3.0, -1.0))
    np.testing.assert_allclose(outline_at(square, rows, 1.0), [[3, 0], [2, -1], [3, -2], [4, -1]], atol=1e-12)
    # half-way between rows: an eighth of a turn, interpolated
    c = math.sqrt(0.5)
    np.testing.assert_allclose(outline_at(square, rows, 0.5)[0], [1.5 + c, -0.5 + c], atol=1e-12)


def test_erodent_file_gives_the_launch_angle_and_a_centred_rhombus():
    text = textwrap.dedent("""\
        # erosim sequence
        erodent 4
          density 7800.0
          position 0.1 0.2 0.0
          quaternion 0.7071067811865476 0 0 -0.7071067811865475
          shape rhomboid 60.0 0.002 1.0
        end
        """)
    shapes = parse_erodent_file(text)
    assert list(shapes) == [4]
    assert shapes[4].phi0 == pytest.approx(-0.5 * math.pi)
    half_short = 0.001 * math.tan(math.radians(30.0))
    np.testing.assert_allclose(shapes[4].vertices, [[1e-3, 0], [0, half_short], [-1e-3, 0], [0, -half_short]],
                               atol=1e-15)


def test_inactive_erodents_are_not_drawn():
    square = ErodentShape(rhomboid_outline(45.0, 2.0), 0.0)
    traj = {1: _spinning_rows(0.0, 0.0, [0.0, 1.0]), 2: _spinning_rows(0.0, 0.0, [0.0, 1.0], active=0.0)}
    assert list(erodent_outlines(traj, {1: square, 2: square}, 0.5)) == [1]


SPIN_2D = f"""\
include {datafiles.HELD_BLOCK_2D}
fix ero all erodent &
  body 1 density 7800 position 0.0 1.5e-3 0 velocity 2.0 1.0 0 omega 0 0 3.0e3 &
    quaternion ${{QW}} 0 0 ${{QZ}} shape rhomboid ${{A}} 6e-4 1.0 end &
  body 2 density 7800 position -1e-3 1.5e-3 0 velocity 0 0 0 omega 0 0 -2.0e3 &
    shape rhomboid 45 6e-4 1.0 end &
  trajectory 10 erodent.txt vtk 100 erodent
fix integrate all sph/solid/integrate cfl 0.3
run 300
"""


def _vtk_outlines(path):
    lines = path.read_text().splitlines()
    k = next(i for i, ln in enumerate(lines) if ln.startswith("POINTS"))
    pts = np.array([[float(w) for w in ln.split()] for ln in lines[k + 1:k + 1 + int(lines[k].split()[1])]])
    return pts[:, :2]


@pytest.mark.parametrize("angularity, phi_deg", [(60.0, 35.0), (45.0, -90.0)])
def test_outline_matches_fix_erodents_own_geometry(lammps, tmp_path, angularity, phi_deg):
    """Two freely spinning rhombi (one a square, whose principal frame is not unique): the outline
    placed from the trajectory agrees with the vertices fix erodent writes to VTK."""
    script = tmp_path / "in.spin"
    script.write_text(SPIN_2D)
    half = math.radians(phi_deg) / 2
    run = lammps(script, {"QW": math.cos(half), "QZ": math.sin(half), "A": angularity})
    traj = read_trajectories([run / "erodent.txt"])
    shapes = {1: ErodentShape(rhomboid_outline(angularity, 6e-4), math.radians(phi_deg)),
              2: ErodentShape(rhomboid_outline(45.0, 6e-4), 0.0)}
    for step in (100, 300):
        vtk = _vtk_outlines(run / f"erodent.{step}.vtk")
        t = float(traj[1][traj[1][:, COL["step"]] == step, COL["time"]][0])
        mine = np.vstack([outline_at(shapes[1], traj[1], t), outline_at(shapes[2], traj[2], t)])
        # every drawn vertex is one of fix erodent's (a prism lists each outline vertex twice)
        gap = np.min(np.linalg.norm(mine[:, None, :] - vtk[None, :, :], axis=2), axis=1)
        assert gap.max() < 1e-9 * 6e-4 + 1e-12
    assert abs(traj[1][-1, COL["wz"]]) > 0     # it did turn: 3000 rad/s


def _frame(step, n=6, dx=1.0):
    x, y = np.meshgrid(np.arange(n) * dx, -np.arange(3) * dx)
    x, y = x.ravel(), y.ravel()
    cols = {"id": np.arange(1, len(x) + 1.0), "x": x, "y": y, "z": np.zeros_like(x),
            "d_sph_ep": np.linspace(0, 0.3, len(x)) + 0.01 * step}
    return DumpFrame(step, len(x), np.zeros((3, 2)), tuple(cols), cols)


def test_gif_has_one_image_per_frame_and_pngs_are_written(tmp_path):
    frames = [_frame(s) for s in range(4)]
    square = ErodentShape(rhomboid_outline(45.0, 2.0), 0.0)
    rows = _spinning_rows(0.0, 1.0, [0.0, 3.0], x0=(0.0, 2.0), v=(1.0, 0.0))
    outlines = [erodent_outlines({1: rows}, {1: square}, float(t)) for t in range(4)]
    gif = animate_2d(frames, "d_sph_ep", tmp_path / "seq.gif", 1.0, outlines, [0.0, 1.0, 2.0, 3.0])
    with Image.open(gif) as im:
        assert im.n_frames == 4
    png = snapshot_2d(frames[2], field_column("ep"), tmp_path / "snap.png", 1.0, outlines[2], 2.0)
    with Image.open(png) as im:
        assert im.format == "PNG" and im.size[0] > 300
    png3 = snapshot_3d(frames[0], "d_sph_ep", tmp_path / "snap3d.png")
    assert png3.stat().st_size > 1000
    with pytest.raises(ValueError, match="allowed: .*ep"):
        field_column("strain")


def test_snapshot_option_parses_field_and_microseconds():
    from erosim.cli.analyze import parse_snapshots

    column, times = parse_snapshots("ep,10,20.5")
    assert column == "d_sph_ep" and times == [pytest.approx(1e-5), pytest.approx(2.05e-5)]
    assert parse_snapshots("damage") == ("d_sph_D", [])
    with pytest.raises(ValueError, match="must be a finite number of microseconds >= 0"):
        parse_snapshots("T,-1")


def test_impact_and_rebound_from_the_first_active_and_the_last_row():
    from erosim.analysis.erodents import impact_states

    rows = _spinning_rows(0.0, 0.0, [0.0, 1.0, 2.0, 3.0], active=1.0)
    rows[:, COL["vx"]] = [3.0, 3.0, 2.0, 2.0]
    rows[:, COL["vy"]] = [-3.0, -3.0, 0.5, 2.0]              # in at 45 deg, out at 45 deg up
    rows[:, COL["contacts"]] = [0, 4, 2, 0]
    rows[0, COL["active"]] = 0.0                              # not yet launched at t = 0
    s = impact_states(rows)
    assert s["impact_speed_mps"] == pytest.approx(math.sqrt(18.0))
    assert s["impact_angle_deg"] == pytest.approx(45.0) and s["rebound_angle_deg"] == pytest.approx(45.0)
    assert s["rebound_speed_mps"] == pytest.approx(math.sqrt(8.0))
    assert (s["first_contact_time_s"], s["last_contact_time_s"]) == (1.0, 2.0)
