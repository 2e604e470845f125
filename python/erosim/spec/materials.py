"""Target and erodent materials from data/materials.toml (or given inline in a scene).

The parameter names follow the TOML file; the plugin's `pair_coeff sph/solid` keywords are
filled from them by :meth:`TargetMaterial.template_values`, the only place the two meet.
"""

from __future__ import annotations

import copy
import math
import tomllib
from pathlib import Path
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from ..inputs.textfile import read_user_text

MATERIALS = Path(__file__).resolve().parents[3] / "data" / "materials.toml"


class _Frozen(BaseModel):
    # NaN and inf are refused everywhere (TOML can spell them: nan, inf)
    model_config = ConfigDict(frozen=True, extra="forbid", allow_inf_nan=False)


class JohnsonCook(_Frozen):
    A: float = Field(gt=0.0)
    B: float = Field(ge=0.0)
    n: float = Field(ge=0.0, le=1.0)
    C: float = Field(0.0, ge=0.0)
    m: float = Field(gt=0.0)
    reference_strain_rate: float = Field(1.0, gt=0.0)


class CowperSymonds(_Frozen):
    D: float = Field(gt=0.0)
    P: float = Field(gt=0.0)


class JohnsonCookFailure(_Frozen):
    D1: float
    D2: float
    D3: float
    D4: float = 0.0
    D5: float = 0.0

    @model_validator(mode="after")
    def _positive_at_zero_triaxiality(self):
        if self.D1 + self.D2 <= 0.0:
            raise ValueError(f"D1 + D2 = {self.D1 + self.D2} (failure strain at zero triaxiality) must be > 0")
        return self


class Gruneisen(_Frozen):
    rho0: float = Field(gt=0.0)
    sound_speed: float = Field(gt=0.0)
    S1: float = Field(ge=0.0, lt=2.0)
    gamma0: float = Field(ge=0.0, le=4.0)


class TargetMaterial(_Frozen):
    name: str = Field(pattern=r"^[A-Za-z0-9_]{1,64}$")
    density: float = Field(gt=0.0, le=30000.0)
    shear_modulus: float = Field(gt=0.0)
    bulk_modulus: float | None = Field(None, gt=0.0)
    melting_temperature: float = Field(gt=0.0)
    reference_temperature: float = Field(gt=0.0)
    specific_heat: float = Field(gt=0.0)
    taylor_quinney: float = Field(0.9, ge=0.0, le=1.0)
    johnson_cook: JohnsonCook
    cowper_symonds: CowperSymonds | None = None
    johnson_cook_failure: JohnsonCookFailure | None = None
    gruneisen: Gruneisen | None = None

    @model_validator(mode="after")
    def _has_an_eos(self):
        if self.gruneisen is None and self.bulk_modulus is None:
            raise ValueError("needs an EOS: a [gruneisen] table or a bulk_modulus")
        if self.melting_temperature <= self.reference_temperature:
            raise ValueError("melting_temperature must exceed reference_temperature")
        return self

    def sizing_hardness(self) -> float:
        """Three times the static flow stress at 10 % strain (Tabor): the dynamic hardness the
        automatic target sizes use (an estimate, not a model input)."""
        jc = self.johnson_cook
        return 3.0 * (jc.A + jc.B * 0.1 ** jc.n)

    def elastic_bulk_modulus(self) -> float:
        """K of the linear EOS, or rho0 c0^2 of the Mie-Grueneisen one (its slope at rest)."""
        if self.gruneisen is not None:
            return self.gruneisen.rho0 * self.gruneisen.sound_speed ** 2
        return float(self.bulk_modulus)

    def wave_speeds(self) -> tuple[float, float]:
        """Elastic P- and S-wave speeds sqrt((K + 4G/3)/rho), sqrt(G/rho) (m/s): the impedances
        of the absorbing boundaries and the echo times of a target."""
        k, g, rho = self.elastic_bulk_modulus(), self.shear_modulus, self.density
        return math.sqrt((k + 4.0 * g / 3.0) / rho), math.sqrt(g / rho)

    def template_values(self, rate_model: str, thermal: bool, damage: bool) -> dict:
        """Numbers for the material block of the input templates (SI)."""
        jc = self.johnson_cook
        if rate_model == "cowper_symonds" and self.cowper_symonds is None:
            raise ValueError(f"material {self.name}: rate_model cowper_symonds needs a [cowper_symonds] table")
        if damage and self.johnson_cook_failure is None:
            raise ValueError(f"material {self.name}: damage needs a [johnson_cook_failure] table")
        if rate_model == "cowper_symonds":
            r1, r2 = self.cowper_symonds.D, self.cowper_symonds.P
        else:
            r1, r2 = jc.C, jc.reference_strain_rate
        f = self.johnson_cook_failure or JohnsonCookFailure(D1=0.0, D2=1.0, D3=0.0)
        if self.gruneisen is not None:
            eos, e1, e2, e3 = "mie_gruneisen", self.gruneisen.sound_speed, self.gruneisen.S1, self.gruneisen.gamma0
        else:
            eos, e1, e2, e3 = "linear", self.bulk_modulus, 0.0, 0.0
        return {"RHO": self.density, "G": self.shear_modulus, "EOS": eos, "EOS1": e1, "EOS2": e2, "EOS3": e3,
                "JC_A": jc.A, "JC_B": jc.B, "JC_N": jc.n, "JC_M": jc.m, "TREF": self.reference_temperature,
                "TMELT": self.melting_temperature, "RATE": rate_model, "R1": r1, "R2": r2,
                "THERMAL": int(thermal), "CP": self.specific_heat, "CHI": self.taylor_quinney,
                "DAMAGE": int(damage), "D1": f.D1, "D2": f.D2, "D3": f.D3, "D4": f.D4, "D5": f.D5,
                "EPDOT0": jc.reference_strain_rate}


class RigidMaterial(_Frozen):
    name: str = Field(pattern=r"^[A-Za-z0-9_]{1,64}$")
    density: float = Field(gt=0.0, le=30000.0)


MAX_MATERIAL_BYTES = 10_000_000
TARGET_TABLES = ("johnson_cook", "cowper_symonds", "johnson_cook_failure", "gruneisen")
# keys of data/materials.toml that document a material but do not enter the models
INFORMATIONAL = {"description", "poisson_ratio", "tensile_failure_strain", "brinell_hardness", "vickers_hardness",
                 "youngs_modulus", "johnson_cook_alternatives", "element_erosion", "linear_eos",
                 "dnv_rp_o501"}   # read by the analytic erosion models (models.analytic), not by SPH


def _load(path: Path) -> dict:
    """The parsed file, a fresh copy each call; parsed again only when its text has changed (a
    scene of a hundred particles asks for its target material a few hundred times)."""
    text = read_user_text(path, "material", MAX_MATERIAL_BYTES)
    if text not in _PARSED:
        try:
            data = tomllib.loads(text)
        except tomllib.TOMLDecodeError as exc:
            raise ValueError(f"material file {path}: not valid TOML: {exc}") from None
        if len(_PARSED) >= 8:
            _PARSED.clear()
        _PARSED[text] = data
    return copy.deepcopy(_PARSED[text])


# file text -> parsed TOML (a few files: data/materials.toml and a calibration's fit)
_PARSED: dict[str, dict] = {}


def _entry(name: str, path: Path) -> dict:
    data = _load(path)
    if name not in data:
        raise ValueError(f"material '{name}' not in {path}; available: {', '.join(sorted(data))}")
    entry = data[name]
    if not isinstance(entry, dict):
        raise ValueError(f"material file {path}: '{name}' is a value, not a material table")
    return entry


def _validated(cls, name: str, path: Path, fields: dict):
    """cls(**fields), or a ValueError naming the file, the material and every bad field."""
    try:
        return cls(name=name, **fields)
    except ValidationError as exc:
        lines = []
        for err in exc.errors():
            where = ".".join(str(p) for p in err["loc"]) or "(table)"
            got = err.get("input")
            shown = "" if isinstance(got, dict) or err["type"] in ("missing", "extra_forbidden") else f" (got {got!r})"
            msg = "unknown key" if err["type"] == "extra_forbidden" else err["msg"]
            lines.append(f"  {name}.{where}: {msg}{shown}")
        raise ValueError(f"material file {path}, material '{name}':\n" + "\n".join(lines)) from None


def _informational(name: str, path: Path, entry: dict, keep: set) -> None:
    for key, value in entry.items():
        if key in keep:
            continue
        if key not in INFORMATIONAL:
            raise ValueError(f"material file {path}, material '{name}': unknown key '{key}' (check the spelling; "
                             f"model keys: {', '.join(sorted(keep))}; documentary keys: {', '.join(sorted(INFORMATIONAL))})")
        if isinstance(value, float) and not math.isfinite(value):
            raise ValueError(f"material file {path}, material '{name}': {key} = {value} is not a finite number")


def target_material(name: str, path: Path = MATERIALS) -> TargetMaterial:
    entry = _entry(name, path)
    keep = set(TargetMaterial.model_fields) - {"name"}
    _informational(name, path, entry, keep)
    fields = {k: v for k, v in entry.items() if k in keep}
    if "linear_eos" in entry:
        eos = entry["linear_eos"]
        if not isinstance(eos, dict) or set(eos) != {"bulk_modulus"}:
            raise ValueError(f"material file {path}, material '{name}': [linear_eos] must hold exactly bulk_modulus")
        fields.setdefault("bulk_modulus", eos["bulk_modulus"])
    return _validated(TargetMaterial, name, path, fields)


def material_file(name: str, extra: str | Path | None = None) -> Path:
    """The file a material is read from: the extra file (e.g. a calibration's fit.toml) when it
    has a table of that name, else data/materials.toml."""
    if extra is not None and name in _load(Path(extra)):
        return Path(extra)
    return MATERIALS


def rigid_material(name: str, path: Path = MATERIALS) -> RigidMaterial:
    entry = _entry(name, path)
    if "density" not in entry:
        raise ValueError(f"material file {path}, material '{name}': missing key 'density' (kg/m^3), needed for an erodent")
    return _validated(RigidMaterial, name, path, {"density": entry["density"]})
