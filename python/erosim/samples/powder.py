"""Angular alumina powder samples matching measured shape statistics (data/powder_*.toml).

The reference algorithm, in the order of its [generator] table: draw an in-plane area; draw an
outer (enclosing) diameter; place three vertices at random in that circle and the x of a fourth,
and solve the fourth's y for the drawn area; reject self-intersecting quadrilaterals; accept a
particle only while its roundness bin still has room; extrude to a lognormal thickness; give it
a uniformly random 3D orientation.  Concave quadrilaterals are split into two convex prisms.

Every statistic reported is computed from the written vertices, not from the drawn targets.
Area and circular diameter are tied by D = 2 sqrt(A/pi) for every particle, so their measured
means cannot both be met unless the measured statistics agree with each other
(:func:`implied_circular_diameter` says what the areas imply).  By default the generator matches
the measured area distribution, which sets the mass, and reports the circular diameter that
follows; ``match="circular_diameter"`` matches the diameter distribution instead (the areas then
follow from D and miss their measured mean).  The 150 um alumina data are such a case: their
areas imply a mean D of about 190 um against the measured 172 um.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .geometry import convex_parts, polygon_area, polygon_perimeter, prism, random_rotation

DEFAULT_POWDER = Path(__file__).resolve().parents[3] / "data" / "powder_alumina_150um.toml"
ALUMINA_DENSITY = 3800.0


@dataclass(frozen=True)
class PowderStats:
    area_mean: float
    area_sd: float
    roundness_mean: float
    roundness_sd: float
    diameter_mean: float
    diameter_sd: float
    thickness_mean: float
    thickness_sd: float
    outer_mean: float
    outer_sd: float
    roundness_bins: tuple[tuple[float, float, int], ...]

    @classmethod
    def from_toml(cls, path: str | Path = DEFAULT_POWDER) -> "PowderStats":
        with open(path, "rb") as fh:
            d = tomllib.load(fh)
        m = d["measured"]
        return cls(m["area_um2"]["mean"], m["area_um2"]["sd"], m["roundness"]["mean"], m["roundness"]["sd"],
                   m["circular_diameter_um"]["mean"], m["circular_diameter_um"]["sd"],
                   m["thickness_um"]["mean"], m["thickness_um"]["sd"],
                   m["outer_diameter_um"]["mean"], m["outer_diameter_um"]["sd"],
                   tuple(tuple(b) for b in d["histograms"]["roundness"]))


def mean_particle_mass_kg(stats: PowderStats | None = None, density: float = ALUMINA_DENSITY) -> float:
    """The measured powder's mean particle mass: density x mean area x mean thickness, area and
    thickness being independent in the measured powder (a prism's volume is its area times its
    thickness).  What the mean mass of a generated sample estimates; the known mean of
    :func:`erosim.analysis.sampling.ratio_estimate` for crater volumes per unit erodent mass."""
    stats = stats or PowderStats.from_toml()
    return density * stats.area_mean * stats.thickness_mean * 1e-18


def implied_circular_diameter(area_mean: float, area_sd: float, n: int = 200000, seed: int = 0) -> float:
    """Mean D = 2 sqrt(A/pi) of a Gaussian area distribution with this mean and sd."""
    a = np.random.default_rng(seed).normal(area_mean, area_sd, n)
    a = a[a > 0]
    return float(np.mean(2.0 * np.sqrt(a / math.pi)))


def _cross(a, b, c):
    return (b[..., 0] - a[..., 0]) * (c[..., 1] - a[..., 1]) - (b[..., 1] - a[..., 1]) * (c[..., 0] - a[..., 0])


def _simple_positive(q: np.ndarray) -> np.ndarray:
    """Mask of quadrilaterals (k x 4 x 2) that are simple (opposite edges do not cross) and
    counter-clockwise (positive area)."""
    def crossing(p1, p2, p3, p4):
        return (np.sign(_cross(p1, p2, p3)) * np.sign(_cross(p1, p2, p4)) < 0) & \
               (np.sign(_cross(p3, p4, p1)) * np.sign(_cross(p3, p4, p2)) < 0)
    v = [q[:, k] for k in range(4)]
    area2 = sum(v[k][:, 0] * v[(k + 1) % 4][:, 1] - v[(k + 1) % 4][:, 0] * v[k][:, 1] for k in range(4))
    return ~crossing(v[0], v[1], v[2], v[3]) & ~crossing(v[1], v[2], v[3], v[0]) & (area2 > 0.0)


MATCHES = ("area", "circular_diameter")


def _area_range(stats: PowderStats, match: str) -> tuple[float, float]:
    """Areas the candidate pool spans: the measured mean +- 3.5 sd of the matched quantity."""
    lo = max(0.05 * stats.area_mean, stats.area_mean - 3.5 * stats.area_sd)
    hi = stats.area_mean + 3.5 * stats.area_sd
    if match == "circular_diameter":
        d_lo = max(0.0, stats.diameter_mean - 3.5 * stats.diameter_sd)
        lo = max(0.05 * stats.area_mean, 0.25 * math.pi * d_lo ** 2)
        hi = 0.25 * math.pi * (stats.diameter_mean + 3.5 * stats.diameter_sd) ** 2
    return lo, hi


def _target_density(areas: np.ndarray, stats: PowderStats, match: str) -> np.ndarray:
    """Measured density (unnormalised) at each area: the area Gaussian, or the circular-diameter
    Gaussian carried over to areas (D = 2 sqrt(A/pi), so p_A = p_D(D) dD/dA = p_D / sqrt(pi A))."""
    if match == "area":
        return np.exp(-0.5 * ((areas - stats.area_mean) / stats.area_sd) ** 2)
    d = 2.0 * np.sqrt(areas / math.pi)
    return np.exp(-0.5 * ((d - stats.diameter_mean) / stats.diameter_sd) ** 2) / np.sqrt(math.pi * areas)


def _candidate_pool(rng, stats: PowderStats, m: int, tries: int = 64,
                    area_range: tuple[float, float] | None = None) -> tuple[np.ndarray, np.ndarray]:
    """m (area, outer diameter) pairs, each given up to `tries` placements of the reference
    construction; returns the first valid quadrilateral of each pair that has one (k x 4 x 2,
    centred, counter-clockwise) and its drawn area.

    Areas are drawn uniformly over the measured range (mean +- 3.5 sd, above 5 % of the mean) so
    that the tail of large areas, which fits its enclosing circle rarely, is tried as often as
    the centre; :func:`generate` then re-weights the pool to the measured Gaussian."""
    lo, hi = area_range or _area_range(stats, "area")
    area = rng.uniform(lo, hi, m)
    # the enclosing circle comes from the measured outer-diameter Gaussian, but is never smaller
    # than a circle of 1.6 times the particle's area: random vertices practically never fill more
    # of their circle, so without the floor the large areas of the measured tail would not occur
    outer = np.maximum(rng.normal(stats.outer_mean, stats.outer_sd, m), 2.0 * np.sqrt(1.6 * area / np.pi))
    ok_pair = area > 0.05 * stats.area_mean
    area, outer = area[ok_pair], outer[ok_pair]
    k = len(area)
    radius = np.repeat(0.5 * outer, tries)
    target = np.repeat(area, tries)
    r = radius[:, None] * np.sqrt(rng.random((k * tries, 3)))
    t = np.sort(2 * np.pi * rng.random((k * tries, 3)), axis=1)    # counter-clockwise about the centre
    px, py = r * np.cos(t), r * np.sin(t)
    x4 = rng.uniform(-1.0, 1.0, k * tries) * radius
    # A = 1/2 [x0 y1 - x1 y0 + x1 y2 - x2 y1 + x2 y4 - x4 y2 + x4 y0 - x0 y4], linear in y4
    c0 = (px[:, 0] * py[:, 1] - px[:, 1] * py[:, 0] + px[:, 1] * py[:, 2] - px[:, 2] * py[:, 1]
          - x4 * py[:, 2] + x4 * py[:, 0])
    slope = 0.5 * (px[:, 2] - px[:, 0])
    with np.errstate(divide="ignore", invalid="ignore"):
        y4 = (target - 0.5 * c0) / slope
    quads = np.stack([np.column_stack([px[:, 0], py[:, 0]]), np.column_stack([px[:, 1], py[:, 1]]),
                      np.column_stack([px[:, 2], py[:, 2]]), np.column_stack([x4, y4])], axis=1)
    valid = np.isfinite(y4) & (x4 * x4 + y4 * y4 <= radius * radius)
    valid[valid] = _simple_positive(quads[valid])
    valid = valid.reshape(k, tries)
    has = valid.any(axis=1)
    first = np.argmax(valid, axis=1)
    pick = (np.arange(k) * tries + first)[has]
    q = quads[pick]
    return q - q.mean(axis=1, keepdims=True), area[has]


def _pick(rng, members: np.ndarray, weights: np.ndarray, k: int, areas: np.ndarray, stratified: bool) -> np.ndarray:
    """k of the candidates ``members``, drawn with replacement in proportion to ``weights``.
    Stratified: systematic re-sampling along the area, one uniform offset and k equally spaced
    points of the weights' cumulative sum over the members sorted by area, so that one pick falls
    in each k-th of the weighted area distribution (a sample's mean area is then the target's up
    to the width of a stratum, not up to the luck of k independent draws)."""
    if not stratified:
        return rng.choice(members, size=k, replace=True, p=weights / weights.sum())
    order = np.argsort(areas[members], kind="stable")
    cumulative = np.cumsum(weights[order])
    cumulative /= cumulative[-1]
    points = (rng.random() + np.arange(k)) / k
    return members[order[np.minimum(np.searchsorted(cumulative, points), len(order) - 1)]]


def stratified_lognormal(rng, n: int, mu: float, sigma: float) -> np.ndarray:
    """n lognormal draws, one in each n-th of the distribution (a uniform point in each of the n
    equal-probability strata, through the lognormal's quantile function), in random order."""
    from scipy.special import ndtri

    return np.exp(mu + sigma * ndtri((rng.permutation(n) + rng.random(n)) / n))


def uncorrelated_order(rng, areas: np.ndarray, thicknesses: np.ndarray, max_tries: int = 1000) -> np.ndarray:
    """The thicknesses in a random order whose sample correlation with the areas is within
    0.25 / sqrt(n - 1) of zero (a quarter of its sd under random pairing): random pairings are
    drawn until one is that close (re-randomisation; about one in five is), the closest of
    ``max_tries`` otherwise.  Area and thickness are uncorrelated in the measured powder, and the
    sample's mean area x thickness, its mean particle volume, is then the product of the two
    means within about 0.5 %, where a pairing left to chance moves it by about 2 % at 124."""
    n = len(areas)
    if n < 3 or np.std(areas) == 0 or np.std(thicknesses) == 0:
        return thicknesses
    limit = 0.25 / math.sqrt(n - 1)
    best, best_r = thicknesses, abs(float(np.corrcoef(areas, thicknesses)[0, 1]))
    for _ in range(max_tries):
        if best_r <= limit:
            break
        trial = rng.permutation(thicknesses)
        r = abs(float(np.corrcoef(areas, trial)[0, 1]))
        if r < best_r:
            best, best_r = trial, r
    return best


def generate(n: int, seed: int, stats: PowderStats | None = None, density: float = ALUMINA_DENSITY,
             match: str = "area", stratified: bool = False) -> dict:
    """A sample of n particles; the dict is what `erosim sample` writes as JSON (micrometres).

    A pool of candidates from the reference construction is re-sampled (importance weights on
    the area) into the roundness-bin quotas of the measured histogram, so that the accepted
    areas follow the measured Gaussian and the roundness the histogram.  Large areas are rare in
    the pool, so the re-sampling draws with replacement: a rare outline may appear more than once
    (about 7 % of 1000 particles), always with its own thickness and orientation.

    ``match`` names the measured size distribution the sample follows: "area" (default) or
    "circular_diameter"; both cannot be met when the measured statistics disagree.

    ``stratified``: the areas and thicknesses fill their distributions evenly instead of being
    drawn independently (:func:`_pick` in each roundness bin, :func:`stratified_lognormal` for
    the thickness, paired at random but uncorrelated, :func:`uncorrelated_order`), so that the
    sample's mean particle mass, which sets much of its mean crater volume, is the powder's far
    more closely than the luck of n draws gives (tests/test_samples.py).  Outlines and
    orientations stay random.  The default draws exactly as before the option existed."""
    if match not in MATCHES:
        raise ValueError(f"match = {match!r}: allowed values are {', '.join(MATCHES)}")
    if n < 1:
        raise ValueError(f"n = {n}: a sample needs at least one particle")
    stats = stats or PowderStats.from_toml()
    rng = np.random.default_rng(seed)
    total = sum(c for _, _, c in stats.roundness_bins)
    quota = np.array([round(n * c / total) for _, _, c in stats.roundness_bins])
    while quota.sum() != n:                          # largest bins absorb the rounding
        k = int(np.argmax([c for _, _, c in stats.roundness_bins]))
        quota[k] += 1 if quota.sum() < n else -1
    quads, _ = _candidate_pool(rng, stats, max(40000, 80 * n), area_range=_area_range(stats, match))
    areas = polygon_area(quads)
    rounds = 4 * math.pi * areas / polygon_perimeter(quads) ** 2
    # importance weights: the measured area density over the pool's area density within the same
    # roundness bin (area and roundness are taken as independent in the measured powder)
    target = _target_density(areas, stats, match)
    edges = np.linspace(areas.min(), areas.max() * (1 + 1e-12), 41)
    chosen = []
    for k, (lo, hi, _) in enumerate(stats.roundness_bins):
        if quota[k] == 0:
            continue
        members = np.nonzero((rounds >= lo) & (rounds < hi))[0]
        if len(members) < 3 * quota[k]:
            raise RuntimeError(f"roundness bin [{lo}, {hi}) has {len(members)} candidates for {quota[k]} particles")
        hist, _ = np.histogram(areas[members], bins=edges)
        idx = np.clip(np.digitize(areas[members], edges) - 1, 0, len(hist) - 1)
        w = target[members] / np.maximum(hist[idx], 1)
        chosen.extend(_pick(rng, members, w, int(quota[k]), areas, stratified))
    rng.shuffle(chosen)
    s2 = math.log(1.0 + (stats.thickness_sd / stats.thickness_mean) ** 2)
    mu_t = math.log(stats.thickness_mean) - 0.5 * s2
    strata = (uncorrelated_order(rng, areas[np.array(chosen)], stratified_lognormal(rng, n, mu_t, math.sqrt(s2)))
              if stratified else None)
    particles = []
    for pid, i in enumerate(chosen, start=1):
        q = quads[i]
        a = float(areas[i])
        thickness = float(strata[pid - 1]) if stratified else float(rng.lognormal(mu_t, math.sqrt(s2)))
        quat = random_rotation(rng)
        pieces = []
        for part in convex_parts(q):
            verts, faces = prism(part, thickness)
            pieces.append({"vertices_um": verts.round(6).tolist(), "faces": faces})
        verts, faces = prism(q, thickness)
        particles.append({
            "id": pid,
            "outline_um": q.round(6).tolist(),
            "vertices_um": verts.round(6).tolist(),
            "faces": faces,
            "pieces": pieces,
            "thickness_um": thickness,
            "area_um2": a,
            "perimeter_um": polygon_perimeter(q),
            "roundness": float(rounds[i]),
            "circular_diameter_um": 2.0 * math.sqrt(a / math.pi),
            "mass_kg": density * a * thickness * 1e-18,
            "orientation_quaternion": quat.round(12).tolist(),
            "convex": len(pieces) == 1,
        })
    return {"kind": "alumina_powder", "seed": int(seed), "n": int(n), "density_kg_m3": density,
            "algorithm": "reference construction + area importance re-sampling into roundness quotas",
            "matched": match, "stratified": bool(stratified),
            "particles": particles}


def measured_statistics(sample: dict) -> dict:
    """Means and standard deviations recomputed from the written outlines and thicknesses."""
    areas, rounds, diams, thick = [], [], [], []
    for p in sample["particles"]:
        q = np.array(p["outline_um"])
        a = polygon_area(q)
        areas.append(a)
        rounds.append(4 * math.pi * a / polygon_perimeter(q) ** 2)
        diams.append(2.0 * math.sqrt(a / math.pi))
        verts = np.array(p["vertices_um"])
        thick.append(float(verts[:, 2].max() - verts[:, 2].min()))
    out = {}
    for name, v in (("area_um2", areas), ("roundness", rounds), ("circular_diameter_um", diams),
                    ("thickness_um", thick)):
        v = np.array(v)
        out[name] = {"mean": float(v.mean()), "sd": float(v.std(ddof=1)), "values": v}
    return out
