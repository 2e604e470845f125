"""Self-describing run directories: unique names, the scene, versions, atomic writes."""

from __future__ import annotations

import datetime as _dt
import json
import subprocess
import uuid
from pathlib import Path

from .. import __version__
from ..atomic import write_text_atomic

ROOT = Path(__file__).resolve().parents[3]


def new_run_dir(root: str | Path, label: str) -> Path:
    """A fresh directory under root: label-YYYYmmdd-HHMMSS-<random>, never an existing one."""
    root = Path(root)
    root.mkdir(parents=True, exist_ok=True)
    stamp = _dt.datetime.now().strftime("%Y%m%d-%H%M%S")
    while True:
        path = root / f"{label}-{stamp}-{uuid.uuid4().hex[:6]}"
        try:
            path.mkdir()
            return path
        except FileExistsError:
            continue


def new_scene_run_dir(root: str | Path, scene_file: str | Path, scene) -> Path:
    """A fresh run directory holding the scene file as given and, with every default resolved,
    scene.resolved.json; its creation is recorded in root/index.jsonl (run_index)."""
    import shutil

    from .run_index import record

    run_dir = new_run_dir(root, scene.scene.name)
    shutil.copyfile(scene_file, run_dir / "scene.toml")
    write_json_atomic(run_dir / "scene.resolved.json", scene.model_dump())
    record(root, run_dir, "created", scene=scene.scene.name, kind=getattr(scene.scene, "kind", None) or getattr(scene.scene, "engine", None))
    return run_dir


def write_json_atomic(path: str | Path, data) -> Path:
    """Temporary file, then rename; on a failure (full disk) the old file stays and the
    temporary is removed (erosim.atomic)."""
    return write_text_atomic(path, json.dumps(data, indent=2, sort_keys=True) + "\n")


def git_hash() -> str | None:
    try:
        out = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "HEAD"], capture_output=True, text=True, timeout=10)
        return out.stdout.strip() or None
    except (OSError, subprocess.SubprocessError):
        return None


def plugin_sha256() -> str | None:
    """SHA-256 of the LAMMPS plugin the runs load (None before it is built): a checkpoint is
    continued only by the plugin that wrote it (erosim.workflow.checkpoint)."""
    import hashlib

    from ..plugin import plugin_path

    try:
        return hashlib.sha256(plugin_path().read_bytes()).hexdigest()
    except OSError:
        return None


def versions() -> dict:
    from importlib import metadata

    def version(pkg):
        try:
            return metadata.version(pkg)
        except metadata.PackageNotFoundError:
            return None

    return {"erosim": __version__, "erosim_git": git_hash(), "lammps_wheel": version("lammps"),
            "mpich": version("mpich"), "numpy": version("numpy"),
            "plugin_sha256": plugin_sha256()}
