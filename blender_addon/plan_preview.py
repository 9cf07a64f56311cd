"""Plan: ask the core for the navmesh path of the walk steps and show it as a curve in its
own preview collection (cleared with the plan); unreachable goals get their reason and the
nearest reachable point, with a button to snap the goal there."""
import json
from pathlib import Path

import bpy
from bpy.props import IntProperty

from ..core.errors import DimosError, InputError
from . import jobs
from .addon_paths import PREVIEW_COLLECTION, ROLE_KEY
from .markers import role_collection
from .preferences import runtime_python
from .scene_export import export_job_inputs

PATH_LIFT = 0.03  # draw the path just above the floor so it is not hidden in it
PLAN_OBJECT = "DIMOS Plan"


def clear_plan(scene) -> None:
    coll = bpy.data.collections.get(PREVIEW_COLLECTION)
    if coll is not None:
        for obj in list(coll.objects):
            data = obj.data
            bpy.data.objects.remove(obj, do_unlink=True)
            if data is not None and data.users == 0:
                bpy.data.curves.remove(data)
        bpy.data.collections.remove(coll)
    for step in scene.dimos.steps:
        step.problem, step.has_nearest, step.problem_goal = "", False, -1


def show_plan(scene, plan: dict) -> bpy.types.Object:
    """Replace the preview with the plan's paths (one spline per goal segment)."""
    clear_plan(scene)
    walks = plan.get("walks")
    if not isinstance(walks, list):
        raise InputError("the plan result has no 'walks' list")
    curve = bpy.data.curves.new(PLAN_OBJECT, type="CURVE")
    curve.dimensions = "3D"
    curve.bevel_depth = 0.015
    for walk in walks:
        for segment in walk.get("segments", []):
            points = segment.get("points") or []
            if len(points) < 2:
                continue
            spline = curve.splines.new("POLY")
            spline.points.add(len(points) - 1)
            for p, (x, y, z) in zip(spline.points, points):
                p.co = (x, y, z + PATH_LIFT, 1.0)
    obj = bpy.data.objects.new(PLAN_OBJECT, curve)
    obj[ROLE_KEY] = "preview"
    obj.hide_select = True
    role_collection(scene, PREVIEW_COLLECTION, "preview").objects.link(obj)
    steps = scene.dimos.steps
    for problem in plan.get("problems", []):
        index = problem.get("step")
        if index is None or not 0 <= index < len(steps):
            continue  # the start: reported in the job message
        step = steps[index]
        step.problem = problem.get("message", "unreachable")
        step.problem_goal = int(problem.get("goal", -1))
        nearest = problem.get("nearest")
        if nearest:
            step.nearest = nearest
            step.has_nearest = True
    return obj


def plan_finished(job) -> None:
    """Runs in Blender's main thread when the plan job ends: draw the result."""
    if job.state != "ok":
        return
    path = Path(job.job_dir) / job.result.get("outputs", {}).get("plan", "plan.json")
    try:
        plan = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, json.JSONDecodeError) as exc:
        raise InputError(f"the plan result '{path}' is unreadable ({exc})") from None
    scene = bpy.data.scenes.get(job.scene_name) if getattr(job, "scene_name", None) else bpy.context.scene
    show_plan(scene, plan)
    problems = plan.get("problems", [])
    job.plan = plan
    if problems:
        job.state = "error"
        job.message = " · ".join(p.get("message", "") for p in problems)
    else:
        total = sum(s.get("length", 0.0) for w in plan["walks"] for s in w.get("segments", []))
        job.message = f"Plan: {sum(len(w.get('segments', [])) for w in plan['walks'])} paths, {total:.1f} m in all"


def start_plan(context, python: str = None):
    """Export the scene and directions and start the plan job (the UI keeps running)."""
    job_dir = jobs.new_job_dir("plan")
    export_job_inputs(context, job_dir)
    job = jobs.start_worker_job("plan", job_dir, {"directions": "directions.json"},
                                python or runtime_python(context), label="Plan", on_finish=plan_finished)
    job.scene_name = context.scene.name
    return job


class DIMOS_OT_plan(bpy.types.Operator):
    """Find the collision-free path of the walk steps and show it in the viewport"""
    bl_idname = "dimos.plan"
    bl_label = "Plan"

    def execute(self, context):
        if jobs.is_running("plan"):
            self.report({"WARNING"}, "a plan is being computed already")
            return {"CANCELLED"}
        try:
            start_plan(context)
        except DimosError as exc:
            self.report({"ERROR"}, str(exc))
            return {"CANCELLED"}
        self.report({"INFO"}, "planning in the background")
        return {"FINISHED"}


class DIMOS_OT_plan_clear(bpy.types.Operator):
    """Remove the plan preview"""
    bl_idname = "dimos.plan_clear"
    bl_label = "Clear Plan"
    bl_options = {"REGISTER", "UNDO"}

    def execute(self, context):
        clear_plan(context.scene)
        return {"FINISHED"}


class DIMOS_OT_goal_snap(bpy.types.Operator):
    """Move the unreachable goal (and its marker) to the nearest reachable point"""
    bl_idname = "dimos.goal_snap"
    bl_label = "Snap to Reachable"
    bl_options = {"REGISTER", "UNDO"}

    step: IntProperty()

    def execute(self, context):
        steps = context.scene.dimos.steps
        if not 0 <= self.step < len(steps):
            return {"CANCELLED"}
        step = steps[self.step]
        if not step.has_nearest or not 0 <= step.problem_goal < len(step.goals):
            self.report({"ERROR"}, f"step {self.step + 1} has no reachable point to snap to: plan first")
            return {"CANCELLED"}
        goal = step.goals[step.problem_goal]
        x, y = step.nearest[0], step.nearest[1]
        z = goal.marker.location.z if goal.marker is not None else goal.location[2]
        goal.location = (x, y, z)
        if goal.marker is not None:
            goal.marker.location = (x, y, z)
        step.problem, step.has_nearest, step.problem_goal = "", False, -1
        return {"FINISHED"}


class DIMOS_OT_generate(bpy.types.Operator):
    """Generate the motion of the directions (one job, the requested number of takes)"""
    bl_idname = "dimos.generate"
    bl_label = "Generate"

    def execute(self, context):
        try:
            job_dir = jobs.new_job_dir("generate")
            export_job_inputs(context, job_dir)
            jobs.start_worker_job("generate", job_dir, {"directions": "directions.json",
                                                        "takes": context.scene.dimos.takes},
                                  runtime_python(context), label="Generate")
        except DimosError as exc:
            self.report({"ERROR"}, str(exc))
            return {"CANCELLED"}
        self.report({"INFO"}, f"generating {context.scene.dimos.takes} take(s) in the background")
        return {"FINISHED"}


_CLASSES = (DIMOS_OT_plan, DIMOS_OT_plan_clear, DIMOS_OT_goal_snap, DIMOS_OT_generate)

register, unregister = bpy.utils.register_classes_factory(_CLASSES)
