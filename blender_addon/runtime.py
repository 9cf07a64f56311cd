"""The core runtime: a Python environment with the core's dependencies (torch CPU, numpy 2,
navmesh, SDF, body model), started as the worker process. Finding it, checking it, and
the commands that set it up."""
import json
import os
import subprocess
import sys
from dataclasses import dataclass, field
from pathlib import Path

from .addon_paths import ADDON_ID, EXTENSION_ROOT

REQUIRED_PYTHON = (3, 11)
# Import names of the core's direct dependencies (pyproject.toml), and what to call them.
REQUIRED_MODULES = [("numpy", "numpy"), ("torch", "torch"), ("trimesh", "trimesh"),
                    ("pathfinder", "pynavmesh"), ("igl", "libigl"), ("mannequin", "mannequin-x"),
                    ("scipy", "scipy"), ("shapely", "shapely"), ("tqdm", "tqdm")]
LOCK_FILE = EXTENSION_ROOT / "requirements" / "core.lock"
CHECK_TIMEOUT = 120


def venv_python(folder: Path) -> Path:
    return folder / ("Scripts/python.exe" if os.name == "nt" else "bin/python")


def user_runtime_dir() -> Path:
    """Where Set up runtime creates the environment: the extension's user folder."""
    import bpy
    return Path(bpy.utils.extension_path_user(ADDON_ID, path="runtime", create=False))


def candidates(preference: str = "") -> list:
    """Where to look, first match wins: the preference, DIMOS_RUNTIME_PYTHON, the checkout's
    .venv (extension running from the repository), the runtime made by Set up runtime."""
    found = []
    if preference:
        found.append(("preferences", Path(bpy_abspath(preference))))
    if os.environ.get("DIMOS_RUNTIME_PYTHON"):
        found.append(("DIMOS_RUNTIME_PYTHON", Path(os.environ["DIMOS_RUNTIME_PYTHON"])))
    found.append(("checkout", venv_python(EXTENSION_ROOT / ".venv")))
    try:
        found.append(("set up by the add-on", venv_python(user_runtime_dir())))
    except (ValueError, KeyError, RuntimeError):
        pass
    return found


def bpy_abspath(path: str) -> str:
    try:
        import bpy
        return bpy.path.abspath(path)
    except ImportError:
        return path


def resolve_python(preference: str = "") -> str:
    """The runtime's Python to use: an explicit preference is used even if missing (the check
    then says so); otherwise the first candidate that exists, else ''."""
    options = candidates(preference)
    if preference:
        return str(options[0][1])
    for _, path in options:
        if path.is_file():
            return str(path)
    return ""


_CHECK_SCRIPT = r"""
import importlib, json, sys
out = {"version": list(sys.version_info[:3]), "missing": [], "core_error": None}
for module, package in json.loads(sys.argv[1]):
    try:
        importlib.import_module(module)
    except Exception as exc:
        out["missing"].append([package, f"{type(exc).__name__}: {exc}"])
try:
    import core.jobs.worker, core.jobs.plan_job, core.navigation
except Exception as exc:
    out["core_error"] = f"{type(exc).__name__}: {exc}"
print(json.dumps(out))
"""


@dataclass
class RuntimeCheck:
    python: str
    problems: list = field(default_factory=list)
    version: str = ""

    @property
    def ok(self) -> bool:
        return not self.problems

    def summary(self) -> str:
        if self.ok:
            return f"core runtime ready: Python {self.version} at {self.python}"
        return "; ".join(self.problems)


def check_runtime(python: str) -> RuntimeCheck:
    """Say exactly what is missing: no Python, a wrong version, a package, or the core itself."""
    check = RuntimeCheck(python=python)
    if not python:
        check.problems.append("no core runtime found: press Set up runtime, or set the runtime's Python "
                              "in the preferences")
        return check
    if not Path(python).is_file():
        check.problems.append(f"the runtime's Python '{python}' does not exist")
        return check
    from .jobs import worker_env
    try:
        done = subprocess.run([python, "-c", _CHECK_SCRIPT, json.dumps(REQUIRED_MODULES)], capture_output=True,
                              text=True, timeout=CHECK_TIMEOUT, env=worker_env(), stdin=subprocess.DEVNULL)
    except OSError as exc:
        check.problems.append(f"the runtime's Python '{python}' cannot be started: {exc.strerror}")
        return check
    except subprocess.TimeoutExpired:
        check.problems.append(f"the runtime's Python '{python}' did not answer within {CHECK_TIMEOUT} s")
        return check
    try:
        report = json.loads(done.stdout.strip().splitlines()[-1])
    except (json.JSONDecodeError, IndexError):
        check.problems.append(f"'{python}' is not a working Python (exit code {done.returncode})")
        return check
    check.version = ".".join(str(v) for v in report["version"])
    if tuple(report["version"][:2]) != REQUIRED_PYTHON:
        check.problems.append(f"the runtime's Python is {check.version}, but the core needs "
                              f"{REQUIRED_PYTHON[0]}.{REQUIRED_PYTHON[1]}")
        return check
    for package, reason in report["missing"]:
        check.problems.append(f"package '{package}' is missing or broken in the runtime ({reason})")
    if report["core_error"] and not report["missing"]:
        check.problems.append(f"the core does not import in the runtime ({report['core_error']})")
    return check


def setup_steps(target: Path, base_python: str = None):
    """The commands of Set up runtime: a venv made with Blender's Python (3.11), the pinned
    packages, then the core from the extension folder."""
    from .jobs import CommandStep
    base_python = base_python or sys.executable
    python = str(venv_python(target))
    packages = sum(1 for line in LOCK_FILE.read_text().splitlines() if line.strip() and not line.startswith("#"))

    def pip_fraction(line: str, _count: int, seen=set()):
        # pip prints one "Collecting" line per package it resolves; count them against the lock file.
        if line.startswith("Collecting "):
            seen.add(line.split()[1])
        return min(len(seen) / max(packages, 1), 0.95)

    return [
        CommandStep("creating the environment", [base_python, "-m", "venv", str(target)], weight=0.5),
        CommandStep("installing packages", [python, "-m", "pip", "install", "--progress-bar", "off",
                                            "-r", str(LOCK_FILE)], weight=8.0, line_fraction=pip_fraction),
        CommandStep("installing the core", [python, "-m", "pip", "install", "--no-deps", "--progress-bar", "off",
                                            str(EXTENSION_ROOT)], weight=0.5),
    ]
