"""Jobs in the background with the real core runtime: plan (navmesh paths around the
furniture), unreachable goals and snapping, cancel, a crashed worker, a bad result, a
missing runtime, motion generation not installed yet, and the runtime check."""
import json
import os
import signal
import subprocess
import sys
import time

import bpy
import numpy as np
import pytest

from conftest import addon_module, runtime_python_path, top_down_ray

# Footprints (x0, x1, y0, y1) of the room's furniture (see conftest.build_room).
FURNITURE = {"Table": (-0.5, 0.5, -0.4, 0.4), "Chair": (-1.425, -0.975, -1.425, -0.975), "Bed": (0.0, 2.0, 1.05, 1.95)}


def _walk(scene, points, start=(-1.5, 1.0, 0.0)):
    directing_ops = addon_module("blender_addon.directing_ops")
    scene.dimos.character.start_location = start
    step = scene.dimos.steps.add()
    step.kind = "walk"
    for p in points:
        directing_ops.add_goal(scene, len(scene.dimos.steps) - 1, p)
    return step


def _run_plan(runtime_python):
    jobs = addon_module("blender_addon.jobs")
    job = addon_module("blender_addon.plan_preview").start_plan(bpy.context, runtime_python)
    return jobs.wait(job, timeout=120)


def _distance_to_box(points, box):
    x0, x1, y0, y1 = box
    dx = np.maximum(np.maximum(x0 - points[:, 0], points[:, 0] - x1), 0)
    dy = np.maximum(np.maximum(y0 - points[:, 1], points[:, 1] - y1), 0)
    return np.hypot(dx, dy)


def _dense(points, step=0.02):
    out = [points[0]]
    for a, b in zip(points[:-1], points[1:]):
        n = max(int(np.linalg.norm(b - a) / step), 1)
        out += [a + (b - a) * t for t in np.linspace(0, 1, n + 1)[1:]]
    return np.array(out)


def test_plan_finds_a_path_around_the_furniture_and_shows_it(room, runtime_python):
    scene, _ = room
    _walk(scene, [(1.5, -1.0, 0.0), (-1.6, -0.4, 0.0)])
    job = _run_plan(runtime_python)
    assert job.state == "ok", job.message
    assert job.message.startswith("Plan: 2 paths")
    curve = bpy.data.objects["DIMOS Plan"]
    assert curve.users_collection[0].name == "DIMOS Plan Preview"
    splines = curve.data.splines
    assert len(splines) == 2
    first = np.array([p.co[:3] for p in splines[0].points])
    assert first[0, :2] == pytest.approx([-1.5, 1.0], abs=1e-3)
    assert first[-1, :2] == pytest.approx([1.5, -1.0], abs=1e-3)
    # The straight line crosses the table; the path goes around it, keeping the agent radius.
    assert len(first) > 2
    dense = _dense(np.vstack([np.array([p.co[:3] for p in s.points]) for s in splines]))
    for name, box in FURNITURE.items():
        assert _distance_to_box(dense, box).min() > 0.15, name
    # Clearing the plan removes the preview and nothing else.
    assert bpy.ops.dimos.plan_clear() == {"FINISHED"}
    assert "DIMOS Plan" not in bpy.data.objects and "DIMOS Plan Preview" not in bpy.data.collections
    assert "Table" in bpy.data.objects


def test_an_unreachable_goal_says_why_and_can_be_snapped(room, runtime_python):
    scene, _ = room
    step = _walk(scene, [(0.0, 0.0, 0.0)])  # inside the table
    job = _run_plan(runtime_python)
    assert job.state == "error"
    assert "inside object 'Table'" in job.message and "nearest reachable point" in job.message
    assert "Table" in step.problem and step.has_nearest and step.problem_goal == 0
    assert bpy.ops.dimos.goal_snap(step=0) == {"FINISHED"}
    marker = step.goals[0].marker
    assert _distance_to_box(np.array([marker.location[:2]]), FURNITURE["Table"])[0] >= 0.19
    assert step.problem == ""
    job = _run_plan(runtime_python)
    assert job.state == "ok", job.message


def test_a_goal_inside_a_wall_and_a_start_inside_furniture_are_explained(room, runtime_python):
    scene, _ = room
    _walk(scene, [(2.05, 0.0, 0.0)], start=(-1.2, -1.2, 0.0))
    job = _run_plan(runtime_python)
    assert job.state == "error"
    assert "character's start" in job.message and "'Chair'" in job.message
    assert "goal (2.05, 0.00)" in job.message and "Wall E" in job.message


def test_cancel_stops_a_running_job(room, runtime_python):
    scene, _ = room
    jobs = addon_module("blender_addon.jobs")
    _walk(scene, [(1.4, -1.3, 0.0)])
    scene.objects["Table"].location.x += 0.013  # new geometry: no navmesh in the cache
    bpy.context.view_layer.update()
    job = addon_module("blender_addon.plan_preview").start_plan(bpy.context, runtime_python)
    deadline = time.monotonic() + 60
    while job.stage != "navmesh" and time.monotonic() < deadline:
        jobs.poll()
        time.sleep(0.05)
    assert job.stage == "navmesh"  # cancelled in the middle of the navmesh bake
    started = time.monotonic()
    jobs.cancel(job)
    jobs.wait(job, timeout=30)
    assert job.state == "cancelled" and job.message == "Plan cancelled"
    assert time.monotonic() - started < 3.0
    assert job._process.returncode == 3  # the worker's own clean exit, not a kill
    assert json.loads((job.job_dir / "result.json").read_text())["status"] == "cancelled"
    assert "DIMOS Plan" not in bpy.data.objects


def test_a_crashed_worker_and_a_bad_result_give_clear_messages(room, runtime_python):
    scene, _ = room
    jobs = addon_module("blender_addon.jobs")
    _walk(scene, [(1.5, -1.0, 0.0)])
    job = addon_module("blender_addon.plan_preview").start_plan(bpy.context, runtime_python)
    os.killpg(job._process.pid, signal.SIGKILL)
    jobs.wait(job, timeout=30)
    assert job.state == "error"
    assert "worker was killed by signal 9 before writing a result" in job.message
    assert "Traceback" not in job.message

    job = addon_module("blender_addon.plan_preview").start_plan(bpy.context, runtime_python)
    job._process.wait(timeout=120)
    (job.job_dir / "plan.json").write_text("{ not json")
    jobs.wait(job)
    assert job.state == "error" and "plan result" in job.message and "unreadable" in job.message


def test_a_missing_runtime_is_reported_by_the_operator(room, runtime_python):
    scene, _ = room
    prefs = bpy.context.preferences.addons["bl_ext.user_default.dimos_director"].preferences
    _walk(scene, [(1.5, -1.0, 0.0)])
    prefs.runtime_python = "/nonexistent/python"
    try:
        with pytest.raises(RuntimeError, match="core runtime's Python was not found"):
            bpy.ops.dimos.plan()
    finally:
        prefs.runtime_python = runtime_python


def test_generate_says_the_motion_models_are_not_installed(room, runtime_python):
    scene, _ = room
    jobs = addon_module("blender_addon.jobs")
    _walk(scene, [(1.5, -1.0, 0.0)])
    scene.dimos.takes = 3
    assert bpy.ops.dimos.generate() == {"FINISHED"}
    job = jobs.latest("generate")
    # The UI polls from a timer (timers do not fire in background mode: call it as Blender would).
    assert bpy.app.timers.is_registered(jobs._timer)
    deadline = time.monotonic() + 60
    while jobs._timer() == jobs.POLL_SECONDS and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not job.running and jobs._timer() is None  # the timer ends itself when idle
    assert job.state == "error"
    assert "motion models are not installed" in job.message
    assert json.loads((job.job_dir / "job.json").read_text())["inputs"]["takes"] == 3


def _worker(runtime_python, job_dir):
    env = addon_module("blender_addon.jobs").worker_env()
    return subprocess.run([runtime_python, "-m", "core.jobs.worker", str(job_dir)], capture_output=True,
                          text=True, env=env, timeout=120)


@pytest.mark.parametrize("job, code, message", [
    ({"kind": "dance", "inputs": {}}, 5, "unknown job kind 'dance'"),
    (None, 1, "has no job.json"),
    ({"kind": "plan", "inputs": {"directions": "d.json"}}, 1, "steps[0].seconds must be a positive number"),
    ({"kind": "body", "inputs": {"betas": [0.0] * 4}}, 1, "inputs.betas must be a list of 10 numbers"),
])
def test_worker_failures_are_messages_not_tracebacks(runtime_python, tmp_path, job, code, message):
    if job is not None:
        (tmp_path / "job.json").write_text(json.dumps(job))
    (tmp_path / "d.json").write_text(json.dumps({"steps": [{"kind": "wait", "seconds": -1}]}))
    done = _worker(runtime_python, tmp_path)
    assert done.returncode == code
    assert message in done.stderr and "Traceback" not in done.stderr
    assert json.loads((tmp_path / "result.json").read_text())["message"] == done.stderr.strip()


def test_body_job_writes_the_body_asset(runtime_python, tmp_path):
    (tmp_path / "job.json").write_text(json.dumps({"kind": "body", "inputs": {"betas": [0.5] + [0.0] * 9}}))
    done = _worker(runtime_python, tmp_path)
    assert done.returncode == 0, done.stderr
    result = json.loads((tmp_path / "result.json").read_text())
    assert (tmp_path / result["outputs"]["body"]).stat().st_size > 100_000
    lines = [json.loads(l) for l in done.stdout.splitlines()]
    assert lines[-1]["stage"] == "done" and lines[-1]["fraction"] == 1.0


def test_runtime_check_says_exactly_what_is_missing(addon, runtime_python, tmp_path):
    runtime = addon_module("blender_addon.runtime")
    assert runtime.check_runtime(runtime_python).ok
    assert "does not exist" in runtime.check_runtime(str(tmp_path / "nope" / "python")).summary()
    assert "no core runtime found" in runtime.check_runtime("").summary()
    # A bare environment made with Blender's Python: the right version, none of the packages.
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(tmp_path / "bare")], check=True)
    check = runtime.check_runtime(str(runtime.venv_python(tmp_path / "bare")))
    assert not check.ok and "package 'torch' is missing" in check.summary()
    assert "package 'pynavmesh' is missing" in check.summary()
    not_python = tmp_path / "fake-python"
    not_python.write_text("#!/bin/sh\necho hello\n")
    not_python.chmod(0o755)
    assert "is not a working Python" in runtime.check_runtime(str(not_python)).summary()
    old = tmp_path / "old-python"
    old.write_text("#!/bin/sh\necho '{\"version\": [3, 9, 1], \"missing\": [], \"core_error\": null}'\n")
    old.chmod(0o755)
    assert "Python is 3.9.1, but the core needs 3.11" in runtime.check_runtime(str(old)).summary()


def test_runtime_setup_steps_use_blenders_python_and_the_lock_file(addon, tmp_path):
    runtime = addon_module("blender_addon.runtime")
    steps = runtime.setup_steps(tmp_path / "runtime")
    assert steps[0].argv[:3] == [sys.executable, "-m", "venv"]
    assert steps[1].argv[-1].endswith("requirements/core.lock") and steps[2].argv[-1] == str(runtime.EXTENSION_ROOT)
    # The first step is cheap enough to run for real through the job runner.
    jobs = addon_module("blender_addon.jobs")
    job = jobs.start_command_job("setup-test", "Venv", [runtime.setup_steps(tmp_path / "venv")[0]], tmp_path)
    jobs.wait(job, timeout=120)
    assert job.state == "ok", job.message
    assert runtime.venv_python(tmp_path / "venv").is_file()
