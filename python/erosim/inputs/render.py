"""Render an input template with checked values (Jinja2, strict: every placeholder must be given)."""

from __future__ import annotations

from pathlib import Path
from typing import Mapping

import jinja2

from ..atomic import write_text_atomic
from .values import check_name, lammps_value

TEMPLATE_DIR = Path(__file__).resolve().parents[3] / "input_templates"


def environment() -> jinja2.Environment:
    if not TEMPLATE_DIR.is_dir():
        raise FileNotFoundError(f"input templates not found at {TEMPLATE_DIR}")
    return jinja2.Environment(loader=jinja2.FileSystemLoader(str(TEMPLATE_DIR)), undefined=jinja2.StrictUndefined,
                              autoescape=False, keep_trailing_newline=True)


def render(template: str, values: Mapping[str, object]) -> str:
    """Text of ``template`` with every value formatted by :func:`lammps_value`."""
    safe = {check_name(k): lammps_value(k, v) for k, v in values.items()}
    return environment().get_template(template).render(**safe)


def render_to(template: str, values: Mapping[str, object], path: str | Path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    return write_text_atomic(path, render(template, values))


def index_variable(script: str | Path, name: str) -> str | None:
    """The value of ``variable NAME index VALUE`` in a rendered input, as written; None where
    the script sets no such variable."""
    for line in Path(script).read_text(errors="replace").splitlines():
        words = line.split()
        if words[:3] == ["variable", name, "index"] and len(words) == 4:
            return words[3]
    return None
