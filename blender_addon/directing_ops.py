"""Operators that edit the directions: add, edit, reorder and remove steps; pick the object
to sit or lie on (checked for a plausible surface); set the character's start."""
import math

import bpy
from bpy.props import EnumProperty, FloatProperty, IntProperty

from . import markers
from .mesh_data import evaluated_world_mesh
from .surface_check import check_surface


def directing(context):
    return context.scene.dimos


def check_target(obj, kind, depsgraph):
    """SurfaceCheck of obj for a sit or lie step (ok False with the reason if not usable)."""
    from .surface_check import SurfaceCheck
    if obj is None:
        return SurfaceCheck(False, f"pick the object to {'sit' if kind == 'sit' else 'lie'} on first "
                                   "(select it so it is the active object)")
    if obj.type != "MESH":
        return SurfaceCheck(False, f"'{obj.name}' is a {obj.type.lower()}, not a mesh: pick a piece of furniture")
    vertices, triangles = evaluated_world_mesh(obj, depsgraph)
    return check_surface(obj.name, vertices, triangles, kind)


def add_goal(scene, step_index: int, location):
    """Append a goal (and its marker) to a walk step; shared by the click operator and scripts."""
    step = scene.dimos.steps[step_index]
    goal = step.goals.add()
    goal.location = location
    goal.marker = markers.add_marker(scene, location, step_index, len(step.goals) - 1)
    step.problem = ""
    return goal


def remove_step_markers(step):
    for goal in step.goals:
        markers.remove_marker(goal.marker)


class DIMOS_OT_step_add(bpy.types.Operator):
    """Add a step after the active one"""
    bl_idname = "dimos.step_add"
    bl_label = "Add Step"
    bl_options = {"REGISTER", "UNDO"}

    kind: EnumProperty(name="Kind", items=[
        ("sit", "Sit on", "Sit on the active object"), ("lie", "Lie on", "Lie on the active object"),
        ("stand_up", "Stand up", ""), ("wait", "Wait", "")])
    seconds: FloatProperty(name="Seconds", default=2.0, min=0.1, max=600.0)

    def execute(self, context):
        d = directing(context)
        target = None
        if self.kind in ("sit", "lie"):
            target = context.view_layer.objects.active
            found = check_target(target, self.kind, context.evaluated_depsgraph_get())
            if not found.ok:
                self.report({"ERROR"}, found.message)
                return {"CANCELLED"}
            self.report({"INFO"}, found.message)
        step = d.steps.add()
        step.kind = self.kind
        step.target = target
        step.seconds = self.seconds
        index = len(d.steps) - 1
        if d.steps and 0 <= d.active_step < index - 0:
            # Insert after the active step, not at the end.
            d.steps.move(index, d.active_step + 1)
            index = d.active_step + 1
        d.active_step = index
        markers.rename_markers(d.steps)
        return {"FINISHED"}


class DIMOS_OT_step_set_target(bpy.types.Operator):
    """Use the active object as the object of this sit or lie step"""
    bl_idname = "dimos.step_set_target"
    bl_label = "Use Active Object"
    bl_options = {"REGISTER", "UNDO"}

    index: IntProperty()

    def execute(self, context):
        d = directing(context)
        if not 0 <= self.index < len(d.steps) or d.steps[self.index].kind not in ("sit", "lie"):
            self.report({"ERROR"}, f"step {self.index + 1} is not a sit or lie step")
            return {"CANCELLED"}
        step = d.steps[self.index]
        obj = context.view_layer.objects.active
        found = check_target(obj, step.kind, context.evaluated_depsgraph_get())
        if not found.ok:
            self.report({"ERROR"}, found.message)
            return {"CANCELLED"}
        step.target = obj
        self.report({"INFO"}, found.message)
        return {"FINISHED"}


class DIMOS_OT_step_remove(bpy.types.Operator):
    """Remove the step (and its goal markers)"""
    bl_idname = "dimos.step_remove"
    bl_label = "Remove Step"
    bl_options = {"REGISTER", "UNDO"}

    index: IntProperty()

    def execute(self, context):
        d = directing(context)
        if not 0 <= self.index < len(d.steps):
            self.report({"ERROR"}, f"there is no step {self.index + 1}")
            return {"CANCELLED"}
        remove_step_markers(d.steps[self.index])
        d.steps.remove(self.index)
        d.active_step = min(d.active_step, max(len(d.steps) - 1, 0))
        markers.rename_markers(d.steps)
        return {"FINISHED"}


class DIMOS_OT_step_move(bpy.types.Operator):
    """Move the step up or down in the order"""
    bl_idname = "dimos.step_move"
    bl_label = "Move Step"
    bl_options = {"REGISTER", "UNDO"}

    index: IntProperty()
    direction: EnumProperty(items=[("UP", "Up", ""), ("DOWN", "Down", "")])

    def execute(self, context):
        d = directing(context)
        new = self.index + (-1 if self.direction == "UP" else 1)
        if not (0 <= self.index < len(d.steps) and 0 <= new < len(d.steps)):
            return {"CANCELLED"}
        d.steps.move(self.index, new)
        d.active_step = new
        markers.rename_markers(d.steps)
        return {"FINISHED"}


class DIMOS_OT_goal_remove(bpy.types.Operator):
    """Remove one goal of a walk step"""
    bl_idname = "dimos.goal_remove"
    bl_label = "Remove Goal"
    bl_options = {"REGISTER", "UNDO"}

    step: IntProperty()
    goal: IntProperty()

    def execute(self, context):
        d = directing(context)
        if not 0 <= self.step < len(d.steps) or not 0 <= self.goal < len(d.steps[self.step].goals):
            return {"CANCELLED"}
        step = d.steps[self.step]
        markers.remove_marker(step.goals[self.goal].marker)
        step.goals.remove(self.goal)
        if not step.goals:
            d.steps.remove(self.step)
            d.active_step = min(d.active_step, max(len(d.steps) - 1, 0))
        markers.rename_markers(d.steps)
        return {"FINISHED"}


def heading_of(matrix_world) -> float:
    """Facing direction of an object or the cursor: its local -Y axis (how an SMPL-X body
    imported Z-up faces), as radians counterclockwise from world +X."""
    forward = -matrix_world.col[1].xyz
    return math.atan2(forward.y, forward.x)


class DIMOS_OT_start_from_cursor(bpy.types.Operator):
    """Start the character at the 3D cursor, facing the cursor's -Y axis"""
    bl_idname = "dimos.start_from_cursor"
    bl_label = "Start at 3D Cursor"
    bl_options = {"REGISTER", "UNDO"}

    def execute(self, context):
        ch = directing(context).character
        cursor = context.scene.cursor
        ch.start_location = cursor.location
        ch.start_heading = heading_of(cursor.matrix)
        ch.placed = None
        return {"FINISHED"}


class DIMOS_OT_start_from_object(bpy.types.Operator):
    """Start the character where the active object (a placed character) stands, facing its -Y axis"""
    bl_idname = "dimos.start_from_object"
    bl_label = "Start at Active Character"
    bl_options = {"REGISTER", "UNDO"}

    def execute(self, context):
        obj = context.view_layer.objects.active
        if obj is None:
            self.report({"ERROR"}, "select the placed character first")
            return {"CANCELLED"}
        ch = directing(context).character
        ch.placed = obj
        ch.start_location = obj.matrix_world.translation
        ch.start_heading = heading_of(obj.matrix_world)
        return {"FINISHED"}


_CLASSES = (DIMOS_OT_step_add, DIMOS_OT_step_set_target, DIMOS_OT_step_remove, DIMOS_OT_step_move,
            DIMOS_OT_goal_remove, DIMOS_OT_start_from_cursor, DIMOS_OT_start_from_object)

register, unregister = bpy.utils.register_classes_factory(_CLASSES)
