"""The headless command: plan a directions file on a .blend, bake a motion file, save,
render with the scene camera; failures exit non-zero with one clear line."""
import json
import math
import subprocess
import sys

import bpy
import numpy as np
import pytest

from conftest import REPO_ROOT, addon_module, build_room, clear_scene


def _directions(tmp_path, steps, start=(-1.5, 1.0), name="directions.json"):
    path = tmp_path / name
    path.write_text(json.dumps({"format": "dimos-directions", "version": 1,
                                "character": {"start": list(start), "heading": 0.0},
                                "steps": steps, "takes": 1, "seed": 0}))
    return path


def _add_camera(scene):
    camera = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    camera.location = (0.0, -5.5, 4.5)
    camera.rotation_euler = (math.radians(50), 0.0, 0.0)
    scene.collection.objects.link(camera)
    scene.camera = camera
    scene.render.resolution_x, scene.render.resolution_y = 160, 120
    scene.render.resolution_percentage = 100


def test_run_plans_bakes_saves_and_renders(room, runtime_python, tmp_path, capsys):
    scene, _ = room
    commands = addon_module("blender_addon.commands")
    motion_io = addon_module("core.body.motion_io")
    _add_camera(scene)
    frames = 12
    motion = motion_io.Motion(trans=np.column_stack([np.linspace(-1.5, -1.0, frames), np.full(frames, 1.0),
                                                     np.full(frames, 0.9)]),
                              root_orient=np.tile([math.pi / 2, 0.0, 0.0], (frames, 1)),
                              pose_body=np.zeros((frames, 63)), fps=30.0)
    motion_path = motion_io.save_motion(motion, tmp_path / "walk.npz")
    directions = _directions(tmp_path, [{"kind": "walk", "points": [[1.5, -1.0, 0.0]]},
                                        {"kind": "sit", "object": "Chair"}])
    out, png = tmp_path / "baked.blend", tmp_path / "frame.png"
    code = commands.main(["run", str(directions), "--runtime", runtime_python, "--motion", str(motion_path),
                          "--out", str(out), "--render", "PNG", "--render-out", str(png)])
    captured = capsys.readouterr()
    assert code == 0, captured.err
    assert "Plan: 1 paths" in captured.out and "baked walk.npz" in captured.out
    assert png.stat().st_size > 1000 and out.is_file()
    armatures = [o for o in bpy.data.objects if o.type == "ARMATURE"]
    assert armatures and armatures[0].animation_data.action is not None
    # The saved file holds the plan preview and the baked character.
    bpy.ops.wm.open_mainfile(filepath=str(out))
    assert "DIMOS Plan" in bpy.data.objects
    assert any(o.type == "ARMATURE" for o in bpy.data.objects)
    clear_scene()


@pytest.mark.parametrize("steps, extra, message", [
    ([{"kind": "sit", "object": "Sofa"}], ["--plan-only"], "steps[0].object 'Sofa' is not an object"),
    ([{"kind": "walk", "points": [[0.0, 0.0, 0.0]]}], ["--plan-only"], "inside object 'Table'"),
    ([{"kind": "walk", "points": [[1.5, -1.0, 0.0]]}], [], "motion models are not installed"),
    ([{"kind": "walk", "points": [[1.5, -1.0, 0.0]]}], ["--plan-only", "--render", "PNG", "--render-out", "x.png"],
     "has no camera"),
    ([{"kind": "wait", "seconds": 0}], [], "steps[0].seconds must be a positive number"),
])
def test_failures_exit_non_zero_with_one_clear_line(room, runtime_python, tmp_path, capsys, steps, extra, message):
    commands = addon_module("blender_addon.commands")
    directions = _directions(tmp_path, steps)
    code = commands.main(["run", str(directions), "--runtime", runtime_python] + extra)
    err = capsys.readouterr().err
    assert code == 1
    assert message in err and "Traceback" not in err


def test_bad_arguments_and_missing_files(addon, tmp_path, capsys):
    commands = addon_module("blender_addon.commands")
    assert commands.main(["run"]) == 2
    assert "required" in capsys.readouterr().err
    assert commands.main(["run", str(tmp_path / "missing.json")]) == 1
    assert "does not exist" in capsys.readouterr().err


def test_the_script_entry_runs_the_same_command_on_several_files(addon, runtime_python, tmp_path):
    blends = []
    for i, goal in enumerate([(1.5, -1.0), (1.2, 0.8)]):
        build_room()
        path = tmp_path / f"room{i}.blend"
        bpy.ops.wm.save_as_mainfile(filepath=str(path), copy=True)
        blends.append((path, goal))
    clear_scene()
    for path, goal in blends:
        directions = _directions(tmp_path, [{"kind": "walk", "points": [[goal[0], goal[1], 0.0]]}], name=f"{path.stem}.json")
        out = tmp_path / f"{path.stem}_planned.blend"
        done = subprocess.run([sys.executable, str(REPO_ROOT / "scripts" / "dimos_headless.py"), str(path), "run",
                               str(directions), "--plan-only", "--runtime", runtime_python, "--out", str(out)],
                              capture_output=True, text=True, timeout=120)
        assert done.returncode == 0, done.stderr
        assert out.is_file()
    done = subprocess.run([sys.executable, str(REPO_ROOT / "scripts" / "dimos_headless.py"), str(tmp_path / "nope.blend"),
                           "run", "x.json"], capture_output=True, text=True, timeout=60)
    assert done.returncode == 1 and "does not exist" in done.stderr
