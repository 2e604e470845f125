"""Reading a sample file back: every field checked, every piece a closed convex polyhedron.

A sample passed between colleagues is data only: numbers and a few checked words.  The file
must be UTF-8 JSON without NaN or infinities or repeated keys; particles have unique ids,
outlines that are simple polygons of non-zero area, pieces that are closed, outward oriented,
convex and of positive volume, and masses that agree with volume x density (a unit slip, such
as grams for kilograms, shows there).  Errors name the file, the particle and the field.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Annotated, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError

from ..inputs.textfile import read_user_text
from .geometry import polygon_area
from .shapes import GeometryError, check_closed

MAX_SAMPLE_BYTES = 64_000_000          # about 20000 powder particles
# lists, not tuples: strict mode takes JSON arrays as lists only
Coordinate = Annotated[float, Field(ge=-1e6, le=1e6)]        # um: an erodent within a metre
Point2 = Annotated[list[Coordinate], Field(min_length=2, max_length=2)]
Point3 = Annotated[list[Coordinate], Field(min_length=3, max_length=3)]


class SampleError(ValueError):
    """A sample file that cannot be used, naming the file and what is wrong where."""


class _Strict(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid", strict=True, allow_inf_nan=False)


class Piece(_Strict):
    vertices_um: list[Point3] = Field(min_length=4, max_length=100000)
    faces: list[list[int]] = Field(min_length=4, max_length=100000)


class Particle(_Strict):
    id: int = Field(ge=1, le=10**9)
    pieces: list[Piece] = Field(min_length=1, max_length=64)
    vertices_um: list[Point3] = Field(min_length=4)
    faces: list[list[int]] | None = None
    outline_um: list[Point2] | None = Field(None, min_length=3, max_length=1000)
    thickness_um: float = Field(gt=0.0, le=1e5)
    area_um2: float = Field(gt=0.0)
    perimeter_um: float | None = Field(None, gt=0.0)
    roundness: float | None = Field(None, gt=0.0, le=1.0 + 1e-9)
    circular_diameter_um: float = Field(gt=0.0)
    volume_um3: float | None = Field(None, gt=0.0)
    mass_kg: float = Field(gt=0.0)
    orientation_quaternion: Annotated[list[float], Field(min_length=4, max_length=4)]
    convex: bool


class SampleFile(_Strict):
    schema_version: Literal[1]
    kind: Literal["alumina_powder", "rhomboid", "sphere", "polyhedron"]
    seed: int = Field(ge=0)
    n: int = Field(ge=1, le=10**6)
    density_kg_m3: float = Field(gt=0.0, le=30000.0)
    algorithm: str | None = Field(None, max_length=2000)
    matched: Literal["area", "circular_diameter"] | None = None
    stratified: bool | None = Field(None, description="generated alumina: areas and thicknesses stratified "
                                                     "(erosim sample --stratified)")
    particles: list[Particle] = Field(min_length=1)


def _no_constants(word: str):
    raise ValueError(f"{word} is not a number a sample may hold")


def _no_repeated_keys(pairs):
    seen = {}
    for key, value in pairs:
        if key in seen:
            raise ValueError(f"key '{key}' appears twice in one object")
        seen[key] = value
    return seen


def load_sample(path: str | Path, max_bytes: int = MAX_SAMPLE_BYTES) -> SampleFile:
    text = read_user_text(path, "sample", max_bytes, SampleError)
    return parse_sample(text, str(path))


def parse_sample(text: str, source: str = "sample") -> SampleFile:
    try:
        data = json.loads(text, parse_constant=_no_constants, object_pairs_hook=_no_repeated_keys)
    except json.JSONDecodeError as exc:
        raise SampleError(f"{source}: not valid JSON: {exc.msg} (line {exc.lineno}, column {exc.colno})") from None
    except ValueError as exc:
        raise SampleError(f"{source}: {exc}") from None
    if not isinstance(data, dict):
        raise SampleError(f"{source}: a sample file holds one JSON object, not {type(data).__name__}")
    try:
        sample = SampleFile(**data)
    except ValidationError as exc:
        raise SampleError(_format(exc, source, data)) from None
    except TypeError as exc:                           # keys that are not identifiers
        raise SampleError(f"{source}: {exc}") from None
    _check_consistency(sample, source)
    return sample


def _format(exc: ValidationError, source: str, data: dict) -> str:
    lines = []
    for err in exc.errors()[:20]:
        loc = list(err["loc"])
        where = ".".join(str(p) for p in loc) or "(top level)"
        if len(loc) >= 2 and loc[0] == "particles" and isinstance(loc[1], int):
            try:
                where = f"particle {data['particles'][loc[1]]['id']!r} (entry {loc[1]}): " + ".".join(
                    str(p) for p in loc[2:])
            except (KeyError, IndexError, TypeError):
                pass
        got = err.get("input")
        shown = "" if isinstance(got, (dict, list)) or err["type"] in ("missing", "extra_forbidden") else f" (got {got!r})"
        msg = "unknown key" if err["type"] == "extra_forbidden" else err["msg"]
        lines.append(f"  {where}: {msg}{shown}")
    return f"{source}: invalid sample\n" + "\n".join(lines)


def _check_consistency(sample: SampleFile, source: str) -> None:
    if sample.n != len(sample.particles):
        raise SampleError(f"{source}: n = {sample.n} but {len(sample.particles)} particles are listed")
    ids = set()
    for p in sample.particles:
        who = f"{source}: particle {p.id}"
        if p.id in ids:
            raise SampleError(f"{who}: id used twice")
        ids.add(p.id)
        q = np.array(p.orientation_quaternion)
        if abs(np.linalg.norm(q) - 1.0) > 1e-6:
            raise SampleError(f"{who}: orientation_quaternion norm {np.linalg.norm(q):.9g} must be 1 (within 1e-6)")
        if p.outline_um is not None:
            _check_outline(np.array(p.outline_um), p.area_um2, who)
        volume = 0.0
        for k, piece in enumerate(p.pieces):
            volume += _check_piece(piece, f"{who} piece {k + 1}")
        if p.volume_um3 is not None and not math.isclose(volume, p.volume_um3, rel_tol=1e-6):
            raise SampleError(f"{who}: volume_um3 = {p.volume_um3:.9g} but the pieces enclose {volume:.9g} um^3")
        expected = sample.density_kg_m3 * volume * 1e-18
        if not math.isclose(p.mass_kg, expected, rel_tol=1e-6):
            raise SampleError(f"{who}: mass_kg = {p.mass_kg:.9g} but density x volume of the pieces = {expected:.9g} kg "
                              "(units: kg, um)")


def _check_outline(pts: np.ndarray, area: float, who: str) -> None:
    m = len(pts)
    for i in range(m):
        for j in range(i + 1, m):
            if j == i + 1 or (i == 0 and j == m - 1):
                continue                                # neighbouring edges share a vertex
            if _cross(pts[i], pts[(i + 1) % m], pts[j], pts[(j + 1) % m]):
                raise SampleError(f"{who}: outline_um is self-intersecting (edge {i + 1} crosses edge {j + 1})")
    signed = polygon_area(pts)
    scale = np.ptp(pts, axis=0).max() ** 2 if m else 0.0
    if not signed > 1e-9 * scale:
        raise SampleError(f"{who}: outline_um is degenerate or clockwise (signed area {signed:.6g} um^2; "
                          "give distinct vertices counter-clockwise)")
    if not math.isclose(signed, area, rel_tol=1e-6):
        raise SampleError(f"{who}: area_um2 = {area:.9g} but the outline encloses {signed:.9g} um^2")


def _cross(p1, p2, p3, p4) -> bool:
    """Segments p1-p2 and p3-p4 cross or touch (collinear overlap included)."""
    def orient(a, b, c):
        return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])

    def on(a, b, c):
        return min(a[0], b[0]) <= c[0] <= max(a[0], b[0]) and min(a[1], b[1]) <= c[1] <= max(a[1], b[1])

    d1, d2, d3, d4 = orient(p3, p4, p1), orient(p3, p4, p2), orient(p1, p2, p3), orient(p1, p2, p4)
    if d1 * d2 < 0 and d3 * d4 < 0:
        return True
    return any(d == 0 and on(a, b, c) for d, a, b, c in
               ((d1, p3, p4, p1), (d2, p3, p4, p2), (d3, p1, p2, p3), (d4, p1, p2, p4)))


def _check_piece(piece: Piece, who: str) -> float:
    v = np.array(piece.vertices_um, float)
    for fi, face in enumerate(piece.faces):
        if len(face) < 3 or any(not 0 <= i < len(v) for i in face):
            raise SampleError(f"{who}: face {fi} {face} needs >= 3 indices in [0, {len(v) - 1}]")
    try:
        volume = check_closed(v, piece.faces, who)
    except GeometryError as exc:
        raise SampleError(str(exc)) from None
    # convex: every vertex on or behind every face plane (fix erodent needs convex pieces)
    extent = float(np.ptp(v, axis=0).max())
    tol = 1e-7 * extent + 2e-6            # coordinates are written rounded to 1e-6 um
    for fi, face in enumerate(piece.faces):
        n = np.cross(v[face[1]] - v[face[0]], v[face[2]] - v[face[0]])
        norm = np.linalg.norm(n)
        if norm <= 1e-12 * extent**2:
            raise SampleError(f"{who}: face {fi} is degenerate (its first three vertices are collinear)")
        if np.max((v - v[face[0]]) @ (n / norm)) > tol:
            raise SampleError(f"{who}: not convex or face {fi} not planar (a vertex lies outside its plane); "
                              "split concave shapes into convex pieces")
    return volume
