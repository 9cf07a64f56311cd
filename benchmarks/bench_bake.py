"""Bake speed in Blender: building the character and baking 30 s of real motion (a Bandai
Namco walk retargeted to SMPL-X by the core, played forwards and backwards to fill 30 s at
30 fps) into scenes at 30, 24 and 60 fps, and exporting it again. Run it with each Blender
environment; each writes its own section of docs/BENCHMARKS.md.

    .venv-bpy50/bin/python -m benchmarks.bench_bake
    .venv-bpy42/bin/python -m benchmarks.bench_bake
"""
from __future__ import annotations

import importlib
import importlib.util
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import bpy
import numpy as np

from benchmarks.report import markdown_table, write_section

REPO_ROOT = Path(__file__).resolve().parent.parent
CORE_PYTHON = REPO_ROOT / ".venv" / "bin" / "python"
SECONDS = 30.0
MOTION_FPS = 30.0
REPEATS = 3

# Run by the core runtime: the body asset for the average shape and the retargeted clip.
_CORE_SCRIPT = """
import sys
import numpy as np
import torch
from core.body.blender_asset import export_body_asset
from core.body.model import BodyModel
from core.body.motion_io import Motion, save_motion
from core.mocap.corpus import ClipFile, process_clip
from core.paths import mocap_dir
torch.set_num_threads(1)
out = sys.argv[1]
export_body_asset(np.zeros(10), out + '/asset.npz')
body = BodyModel.load()
bvh = mocap_dir() / 'bandai' / 'dataset-2' / 'data' / 'dataset-2_walk_normal_001.bvh'
clip, dropped = process_clip(ClipFile(bvh, 'bandai', 'bandai', 'walk', 'normal', False), body, np.zeros(10))
assert clip is not None, dropped
save_motion(Motion(trans=clip['trans'], root_orient=clip['root_orient'], pose_body=clip['pose_body'],
                   betas=clip['betas'], fps=clip['fps']), out + '/clip.npz')
"""


def _import_bake():
    """The add-on package as the extension holds it (repository root = one package)."""
    spec = importlib.util.spec_from_file_location("dimos_director", REPO_ROOT / "__init__.py",
                                                  submodule_search_locations=[str(REPO_ROOT)])
    package = importlib.util.module_from_spec(spec)
    sys.modules["dimos_director"] = package
    spec.loader.exec_module(package)
    importlib.import_module("dimos_director.blender_addon.core_link").link_core()
    return (importlib.import_module("dimos_director.blender_addon.bake"),
            importlib.import_module("dimos_director.core.body.motion_io"))


def _thirty_seconds(motion_io, clip_path: Path):
    """The clip played forwards, backwards, forwards... until it lasts SECONDS."""
    clip = motion_io.load_motion(clip_path)
    samples = int(SECONDS * MOTION_FPS) + 1
    cycle = np.r_[np.arange(clip.num_frames), np.arange(clip.num_frames - 2, 0, -1)]
    index = np.resize(cycle, samples)
    return motion_io.Motion(trans=clip.trans[index], root_orient=clip.root_orient[index],
                            pose_body=clip.pose_body[index], betas=clip.betas, fps=MOTION_FPS)


def main() -> None:
    bake, motion_io = _import_bake()
    work = Path(tempfile.mkdtemp(prefix="dimos-bench-bake-"))
    subprocess.run([str(CORE_PYTHON), "-c", _CORE_SCRIPT, str(work)], cwd=REPO_ROOT, check=True)
    motion = _thirty_seconds(motion_io, work / "clip.npz")
    scene = bpy.context.scene
    build_times, rows = [], []
    for _ in range(REPEATS):
        start = time.perf_counter()
        armature = bake.build_character(bpy.context, work / "asset.npz", "Bench")
        build_times.append(time.perf_counter() - start)
        for obj in (bpy.data.objects["Bench_body"], armature):
            bpy.data.objects.remove(obj)
    armature = bake.build_character(bpy.context, work / "asset.npz", "Bench")
    for fps in (30, 24, 60):
        scene.render.fps = fps
        bake_times, export_times = [], []
        for _ in range(REPEATS):
            start = time.perf_counter()
            action = bake.bake_motion(armature, motion, start_frame=1, job=f"bench{fps}")
            bake_times.append(time.perf_counter() - start)
            start = time.perf_counter()
            bake.export_baked_motion(armature, action, work / "export.npz")
            export_times.append(time.perf_counter() - start)
        keys = len(bake.motion_bake.action_compat.action_fcurves(action, armature)) * action["dimos_frame_count"]
        rows.append([f"{SECONDS:.0f} s at 30 fps -> {fps} fps", action["dimos_frame_count"], keys,
                     statistics.median(bake_times), statistics.median(export_times)])
    version = bpy.app.version_string
    body = (f"Blender {version} (bpy module, headless). Building the character (52 bones, 24,256-vertex "
            f"skinned mannequin): median {statistics.median(build_times):.2f} s of {REPEATS}.\n\n"
            + markdown_table(["bake", "frames", "keys", "bake s (median)", "export s (median)"], rows))
    print(body)
    tag = "".join(ch for ch in version.split()[0] if ch.isdigit())[:2]
    write_section(f"bake_blender_{tag}", f"Bake on Blender {'.'.join(version.split('.')[:2])}", body,
                  command=f"{Path(sys.executable).parent.parent.name}/bin/python -m benchmarks.bench_bake")


if __name__ == "__main__":
    main()
