"""Shared by the bake tests: the core runtime's half of a test (bake_core_side.py: body assets,
a real retargeted corpus clip, the expected joint positions from core.body FK), computed once
per test run, a reset of what the bake adds to a .blend, and the fixtures `bake` and `data`
(a test module imports them to use them)."""
import atexit
import json
import shutil
import subprocess
import tempfile
from pathlib import Path

import bpy
import numpy as np
import pytest

from conftest import addon_module

REPO_ROOT = Path(__file__).resolve().parents[2]
CORE_PYTHON = REPO_ROOT / ".venv" / "bin" / "python"
CORE_SIDE = Path(__file__).resolve().parent / "bake_core_side.py"

# The corpus clip: a normal walk of the Bandai Namco dataset, its first CLIP_SECONDS seconds.
CLIP_BVH = Path("bandai") / "dataset-2" / "data" / "dataset-2_walk_normal_001.bvh"
CLIP_SECONDS = 4.0
CLIP_FPS = 30.0
# Another body shape, for the character built from a file's own betas.
OTHER_BETAS = [1.0, -0.5, 0.3, 0.0, 0.2, 0.0, 0.0, -0.1, 0.0, 0.0]
RESAMPLED_FPS = (24, 60)

_CACHE: dict = {}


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


def frame_count(num_samples: int, source_fps: float, scene_fps: float) -> int:
    """Scene frames covered by a motion: every frame whose time is within its duration."""
    return int(np.floor((num_samples - 1) / source_fps * scene_fps + 1e-9)) + 1


def core_data(mocap_dir: Path) -> dict:
    """Paths of the files the core runtime made for the bake tests (made on first use)."""
    if "paths" in _CACHE:
        return _CACHE["paths"]
    workdir = Path(tempfile.mkdtemp(prefix="dimos-bake-test-"))
    atexit.register(shutil.rmtree, workdir, ignore_errors=True)
    paths = {name: workdir / f"{name}.npz" for name in
             ("asset", "asset_other", "clip", "clip_other", "fk_clip", "fk_clip_other")}
    samples = int(round(CLIP_SECONDS * CLIP_FPS)) + 1
    tasks = [
        {"kind": "asset", "betas": [0.0] * 10, "out": str(paths["asset"])},
        {"kind": "asset", "betas": OTHER_BETAS, "out": str(paths["asset_other"])},
        {"kind": "clip", "bvh": str(mocap_dir / CLIP_BVH), "seconds": CLIP_SECONDS,
         "out": str(paths["clip"])},
        {"kind": "reshape", "motion": str(paths["clip"]), "betas": OTHER_BETAS, "out": str(paths["clip_other"])},
        {"kind": "fk", "motion": str(paths["clip"]), "times": None, "out": str(paths["fk_clip"])},
        {"kind": "fk", "motion": str(paths["clip_other"]), "times": None, "out": str(paths["fk_clip_other"])},
    ]
    for fps in RESAMPLED_FPS:
        paths[f"fk_clip_{fps}"] = workdir / f"fk_clip_{fps}.npz"
        times = (np.arange(frame_count(samples, CLIP_FPS, fps)) / fps).tolist()
        tasks.append({"kind": "fk", "motion": str(paths["clip"]), "times": times, "out": str(paths[f"fk_clip_{fps}"])})
    run_core_side(tasks, workdir)
    paths["workdir"] = workdir
    _CACHE["paths"] = paths
    return paths


def expected_joints(path: Path) -> tuple:
    """(positions (T, J, 3), joint names) from an 'fk' task's file."""
    with np.load(path) as data:
        return data["positions"], [str(n) for n in data["joint_names"]]


def armature_joints(armature, names, frame: int) -> np.ndarray:
    """World positions of the pose-bone heads of `names` at `frame` (what the viewport shows)."""
    bpy.context.scene.frame_set(frame)
    world = armature.matrix_world
    return np.array([tuple(world @ armature.pose.bones[n].head) for n in names])


def clear_bake_data() -> None:
    """Remove every object, armature, mesh and action, leaving preferences and add-ons alone."""
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj, do_unlink=True)
    for blocks in (bpy.data.actions, bpy.data.armatures, bpy.data.meshes):
        for block in list(blocks):
            blocks.remove(block)
    scene = bpy.context.scene
    scene.render.fps, scene.render.fps_base = 30, 1.0
    scene.frame_start, scene.frame_end = 1, 250
    scene.frame_set(1)


@pytest.fixture
def bake(addon):
    """The add-on's bake package, with what a bake adds to the .blend removed before and after."""
    clear_bake_data()
    yield addon_module("blender_addon.bake")
    clear_bake_data()


@pytest.fixture
def data(mocap_dir):
    """The core runtime's files for the bake tests (core_data)."""
    return core_data(mocap_dir)
