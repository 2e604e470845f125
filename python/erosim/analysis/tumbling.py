"""Which way an erodent tumbled during its impact, from its trajectory.

An angular particle either rolls *forward* over its leading vertex (like a wheel rolling in the
direction of travel: it ploughs a lip) or rotates *backward* (its leading vertex swings forward and
up through the target: it machines a chip) -- the two modes of Hutchings and of Papini & Spelt.

The sense is the sign of the **angular impulse of the primary contact**: the change of the
erodent's spin over the contact that makes its crater.  Two things it is deliberately not:

- the final spin: a particle that rotates backward and cuts can have its trailing vertex strike
  the surface after the cut (the "second, smaller crater" of ``physics.md``, row 8 of the
  rhomboid data), which reverses its spin before it leaves; that strike is a later contact and
  does not decide the sense;
- the angle turned while loaded: its sign is set by whichever part of the contact lasts longer,
  not by the net torque.  Row 6 at 40 um turns back 1.7 deg in its first 6 us (the tip enters
  ahead of the centroid), then the crater's front wall spins it forward for the rest of the
  contact; it leaves the crater spinning forward (-956 rad/s).  The angle is reported
  (``rotation_deg``); the sense is not taken from it.

Contact episodes are runs of samples whose contact force exceeds ``LOAD_FRACTION`` of the impact's
peak (below it: debris carried on a face, a single lattice particle).  An episode with at least
``MIN_EPISODE_SHARE`` of the impact's loaded impulse is a strike; a smaller one is part of the
strike before it (the front wall springing back after a dip in the force, a chip pushed off) or,
before the first strike, contact noise.  The primary contact runs from the first strike's first
sample to the last loaded sample before the next strike (or the end of the record).

Sign convention (2D, target surface below, erodent moving along +x): a negative z spin turns the
leading bottom vertex backward under the body, i.e. forward rolling.  For motion along -x the
signs swap.
"""

from __future__ import annotations

import numpy as np

# Debris carried on a face pushes with about 1 % of the impact's peak force (row 8: one particle,
# 0.7 % at 40 um, 1.1-1.4 % at 20 um between the cut and the trailing-vertex strike); the cut,
# the front wall and the strike are far above it.
LOAD_FRACTION = 0.02
# A loaded episode with less than this share of the impact's loaded impulse is not a strike of its
# own: row 6's front wall springing back after a dip below 2 % at 13.9 us (40 um) holds about
# 2 %, row 8's chip pushed off between cut and strike 2-3 %, the trailing-vertex strike 30 %.
MIN_EPISODE_SHARE = 0.05
# A spin change that swings a vertex (2 x half_size from the opposite one) at less than this
# fraction of the impact speed is no tumbling: the square rows at normal incidence (40 um) pick up
# 0-12 rad/s from the lattice, 0.13 % of their speed at most; row 6 gets -898 rad/s, 9.5 % of it.
NEGLIGIBLE_SPIN = 1e-2


def _sense(rotation: float) -> str:
    return "forward" if rotation < 0.0 else "backward"


def contact_episodes(time: np.ndarray, force: np.ndarray, load_fraction: float = LOAD_FRACTION) -> list[dict]:
    """Runs of loaded samples (force above load_fraction of the peak), each with its first and
    last sample index, start and end time and impulse (trapezoid over its steps)."""
    time, force = np.asarray(time, dtype=float), np.asarray(force, dtype=float)
    peak = float(force.max()) if len(force) else 0.0
    if peak <= 0.0:
        return []
    loaded = force > load_fraction * peak
    edges = np.diff(np.concatenate(([0], loaded.astype(int), [0])))
    starts, ends = np.where(edges == 1)[0], np.where(edges == -1)[0] - 1
    episodes = []
    for a, b in zip(starts, ends):
        impulse = float(np.sum(0.5 * (force[a + 1:b + 1] + force[a:b]) * np.diff(time[a:b + 1])))
        episodes.append({"first": int(a), "last": int(b), "start_s": float(time[a]), "end_s": float(time[b]),
                         "impulse": impulse})
    return episodes


def strikes(episodes: list[dict]) -> list[dict]:
    """The episodes with at least MIN_EPISODE_SHARE of the loaded impulse, each extended over the
    smaller episodes that follow it up to the next strike (``last``/``end_s`` moved)."""
    total = sum(e["impulse"] for e in episodes)
    out = []
    for e in episodes:
        if total > 0.0 and e["impulse"] >= MIN_EPISODE_SHARE * total:
            out.append(dict(e))
        elif out:
            out[-1].update(last=e["last"], end_s=e["end_s"], impulse=out[-1]["impulse"] + e["impulse"])
    return out


def tumbling(time: np.ndarray, spin_z: np.ndarray, force: np.ndarray, velocity_x0: float, speed: float,
             half_size: float, load_fraction: float = LOAD_FRACTION) -> dict:
    """Rotation during the impact and its sense.

    time, spin_z (rad/s) and force (contact force magnitude) are the erodent's trajectory rows;
    velocity_x0 its incident velocity along the surface (sets the direction of travel), speed its
    incident speed and half_size the distance from its centroid to its farthest vertex.
    Returns ``tumbling`` (forward, backward or none: the sense of the primary contact's angular
    impulse, none below NEGLIGIBLE_SPIN), ``primary_spin_change_rad_per_s`` (that change of spin,
    negative = forward), ``primary_contact_s`` (its start and end), ``contact_episodes`` (the
    strikes), ``rotation_deg`` (the angle turned while loaded, negative = forward),
    ``rebound_tumbling`` (the sense of the final spin), ``peak_spin_rad_per_s`` and
    ``loaded_time_s``; every sense is made travel-independent.
    """
    time, spin_z, force = (np.asarray(a, dtype=float) for a in (time, spin_z, force))
    if not (len(time) == len(spin_z) == len(force)) or len(time) < 2:
        raise ValueError("tumbling: time, spin and force must be equal-length series of at least two rows")
    travel = 1.0 if velocity_x0 >= 0.0 else -1.0
    spin = travel * spin_z
    episodes = contact_episodes(time, force, load_fraction)
    # trapezoid over the steps whose both ends are loaded, i.e. the steps inside an episode
    turn = 0.5 * (spin[1:] + spin[:-1]) * np.diff(time)
    rotation = float(sum(turn[e["first"]:e["last"]].sum() for e in episodes))
    loaded_time = float(sum(e["end_s"] - e["start_s"] for e in episodes))
    hits = strikes(episodes)
    if hits:
        primary = hits[0]
        before = spin[primary["first"] - 1] if primary["first"] > 0 else 0.0
        change = float(spin[primary["last"]] - before)
        window = [primary["start_s"], primary["end_s"]]
    else:
        change, window = 0.0, None
    negligible = abs(change) * 2.0 * half_size < NEGLIGIBLE_SPIN * speed
    final_negligible = abs(spin[-1]) * 2.0 * half_size < NEGLIGIBLE_SPIN * speed
    return {
        "tumbling": "none" if negligible else _sense(change),
        "primary_spin_change_rad_per_s": change,
        "primary_contact_s": window,
        "contact_episodes": len(hits),
        "rotation_deg": float(np.degrees(rotation)),
        "rebound_tumbling": "none" if final_negligible else _sense(spin[-1]),
        "peak_spin_rad_per_s": float(spin_z[np.argmax(np.abs(spin_z))]),
        "loaded_time_s": loaded_time,
    }
