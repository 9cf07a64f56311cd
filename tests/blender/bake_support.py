"""Shared by the bake tests: importing the add-on's bake package the way the installed
extension holds it, and running the core runtime's half of a test (bake_core_side.py)."""
import importlib
import json
import subprocess
import sys
import types
from pathlib import Path

import pytest

REPO_ROOT = Path(__file__).resolve().parents[2]
CORE_PYTHON = REPO_ROOT / ".venv" / "bin" / "python"
CORE_SIDE = Path(__file__).resolve().parent / "bake_core_side.py"
PACKAGE = "dimos_director_under_test"


def load_bake():
    """blender_addon.bake inside a package laid out as the extension is (the repository root
    as one package holding `core` and `blender_addon`), without running the rest of the add-on:
    these tests cover the bake on its own."""
    for name, path in ((PACKAGE, REPO_ROOT), (f"{PACKAGE}.blender_addon", REPO_ROOT / "blender_addon")):
        if name not in sys.modules:
            module = types.ModuleType(name)
            module.__path__ = [str(path)]
            sys.modules[name] = module
    # core modules import `core.errors` absolutely: the extension aliases its own core as `core`
    importlib.import_module(f"{PACKAGE}.blender_addon.core_link").link_core()
    return importlib.import_module(f"{PACKAGE}.blender_addon.bake")


def core_errors():
    return importlib.import_module(f"{PACKAGE}.core.errors")


def motion_io():
    return importlib.import_module(f"{PACKAGE}.core.body.motion_io")


def run_core_side(tasks: list, workdir: Path, timeout: float = 150.0) -> None:
    """Run tasks in the core runtime (skips where the core runtime is not set up)."""
    if not CORE_PYTHON.exists():
        pytest.skip(f"core runtime not found at {CORE_PYTHON} (scripts/setup.sh creates it)")
    spec = workdir / f"tasks_{len(list(workdir.glob('tasks_*.json')))}.json"
    spec.write_text(json.dumps(tasks))
    result = subprocess.run([str(CORE_PYTHON), str(CORE_SIDE), str(spec)], cwd=REPO_ROOT,
                            capture_output=True, text=True, timeout=timeout)
    if result.returncode != 0:
        raise RuntimeError(f"core runtime task failed:\n{result.stdout}\n{result.stderr}")
