"""The directing panel in the 3D viewport's sidebar (N panel, "DIMOS" tab)."""
import bpy

from . import jobs
from .properties import goal_location, step_label


class DIMOS_UL_steps(bpy.types.UIList):
    def draw_item(self, context, layout, data, item, icon, active_data, active_propname, index):
        icons = {"walk": "FORWARD", "sit": "EVENT_S", "lie": "EVENT_L", "stand_up": "TRIA_UP", "wait": "TIME"}
        row = layout.row(align=True)
        row.label(text=f"{index + 1}. {step_label(item)}", icon=icons.get(item.kind, "DOT"))
        if item.problem:
            row.label(text="", icon="ERROR")


class _Panel:
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "DIMOS"


class DIMOS_PT_character(_Panel, bpy.types.Panel):
    bl_label = "Character"
    bl_idname = "DIMOS_PT_character"

    def draw(self, context):
        ch = context.scene.dimos.character
        layout = self.layout
        layout.prop(ch, "shape_mode", expand=True)
        if ch.shape_mode == "PRESET":
            layout.prop(ch, "height")
            layout.prop(ch, "build")
        else:
            col = layout.column(align=True)
            for i in range(len(ch.betas)):
                col.prop(ch, "betas", index=i, text=f"Beta {i}")
        layout.prop(ch, "gender")
        layout.prop(ch, "style")
        box = layout.box()
        box.label(text="Start", icon="EMPTY_SINGLE_ARROW")
        if ch.placed is not None:
            box.label(text=f"at character '{ch.placed.name}'")
        else:
            box.prop(ch, "start_location", text="")
            box.prop(ch, "start_heading")
        row = box.row(align=True)
        row.operator("dimos.start_from_cursor", text="3D Cursor", icon="PIVOT_CURSOR")
        row.operator("dimos.start_from_object", text="Active Character", icon="ARMATURE_DATA")


class DIMOS_PT_steps(_Panel, bpy.types.Panel):
    bl_label = "Steps"
    bl_idname = "DIMOS_PT_steps"

    def draw(self, context):
        d = context.scene.dimos
        layout = self.layout
        row = layout.row()
        row.template_list("DIMOS_UL_steps", "", d, "steps", d, "active_step", rows=4)
        col = row.column(align=True)
        col.operator("dimos.click_goals", text="", icon="ADD")
        if 0 <= d.active_step < len(d.steps):
            op = col.operator("dimos.step_remove", text="", icon="REMOVE")
            op.index = d.active_step
            col.separator()
            for direction, icon in (("UP", "TRIA_UP"), ("DOWN", "TRIA_DOWN")):
                op = col.operator("dimos.step_move", text="", icon=icon)
                op.index, op.direction = d.active_step, direction
        grid = layout.grid_flow(columns=2, align=True)
        grid.operator("dimos.click_goals", text="Walk to", icon="FORWARD")
        for kind, text in (("sit", "Sit on"), ("lie", "Lie on"), ("stand_up", "Stand up"), ("wait", "Wait")):
            grid.operator("dimos.step_add", text=text).kind = kind
        if 0 <= d.active_step < len(d.steps):
            self.draw_step(layout, d.steps[d.active_step], d.active_step)

    def draw_step(self, layout, step, index):
        box = layout.box()
        box.label(text=f"Step {index + 1}: {step_label(step)}")
        if step.kind == "walk":
            for j, goal in enumerate(step.goals):
                row = box.row(align=True)
                x, y, _ = goal_location(goal)
                row.label(text=f"Goal {j + 1}: ({x:.2f}, {y:.2f})", icon="EMPTY_SINGLE_ARROW")
                op = row.operator("dimos.goal_remove", text="", icon="X")
                op.step, op.goal = index, j
            box.operator("dimos.click_goals", text="Add Goals", icon="ADD").extend = True
        elif step.kind in ("sit", "lie"):
            box.prop(step, "target")
            box.operator("dimos.step_set_target", icon="RESTRICT_SELECT_OFF").index = index
        elif step.kind == "wait":
            box.prop(step, "seconds")
        if step.problem:
            jobs._wrapped(box, step.problem, "ERROR")
            if step.has_nearest:
                box.operator("dimos.goal_snap", icon="SNAP_ON").step = index


class DIMOS_PT_jobs(_Panel, bpy.types.Panel):
    bl_label = "Plan and Generate"
    bl_idname = "DIMOS_PT_jobs"

    def draw(self, context):
        d = context.scene.dimos
        layout = self.layout
        row = layout.row(align=True)
        row.operator("dimos.plan", icon="CURVE_PATH")
        row.operator("dimos.plan_clear", text="", icon="TRASH")
        row = layout.row(align=True)
        row.prop(d, "takes")
        row.prop(d, "seed")
        layout.operator("dimos.generate", icon="PLAY")
        for job in jobs.JOBS[-3:]:
            if job.kind != "setup":
                jobs.draw_job(layout, job)


class DIMOS_PT_takes(_Panel, bpy.types.Panel):
    bl_label = "Takes"
    bl_idname = "DIMOS_PT_takes"

    def draw(self, context):
        from . import BAKE_UNAVAILABLE
        if BAKE_UNAVAILABLE:
            jobs._wrapped(self.layout, BAKE_UNAVAILABLE, "ERROR")
            return
        from . import bake
        bake.draw_takes(self.layout, context)


_CLASSES = (DIMOS_UL_steps, DIMOS_PT_character, DIMOS_PT_steps, DIMOS_PT_jobs, DIMOS_PT_takes)

register, unregister = bpy.utils.register_classes_factory(_CLASSES)
