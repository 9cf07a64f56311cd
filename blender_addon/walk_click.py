"""The "Walk to" click operator: each left click on the floor adds a goal and its marker;
Enter or Esc finishes. The logic lives in raycast.ClickSession, so it runs without a window."""
import bpy
from bpy.props import BoolProperty

from . import markers
from .directing_ops import add_goal
from .raycast import ClickSession, region_ray

HEADER = "Walk to: click goals on the floor · Enter / Esc / right click to finish · middle mouse to orbit"


class DIMOS_OT_click_goals(bpy.types.Operator):
    """Click goal points on the floor for a Walk step (Enter or Esc to finish)"""
    bl_idname = "dimos.click_goals"
    bl_label = "Walk to (Click Goals)"
    bl_options = {"REGISTER", "UNDO"}

    extend: BoolProperty(name="Extend Active Step", default=False,
                         description="Add the goals to the active walk step instead of a new one")

    @classmethod
    def poll(cls, context):
        return context.area is not None and context.area.type == "VIEW_3D"

    def invoke(self, context, event):
        d = context.scene.dimos
        active = d.steps[d.active_step] if 0 <= d.active_step < len(d.steps) else None
        if self.extend and active is not None and active.kind == "walk":
            self._step_index, self._created = d.active_step, False
        else:
            step = d.steps.add()
            step.kind = "walk"
            self._step_index, self._created = len(d.steps) - 1, True
            d.active_step = self._step_index
        region = context.region
        rv3d = context.region_data
        scene = context.scene
        self._session = ClickSession(
            scene, context.evaluated_depsgraph_get(),
            ray_from_coord=lambda coord: region_ray(region, rv3d, coord),
            on_point=lambda hit: add_goal(scene, self._step_index, hit.location),
            character=d.character.placed)
        context.area.header_text_set(HEADER)
        context.window_manager.modal_handler_add(self)
        return {"RUNNING_MODAL"}

    def modal(self, context, event):
        state = self._session.handle(event.type, event.value, (event.mouse_region_x, event.mouse_region_y))
        if self._session.message:
            self.report({"WARNING"}, self._session.message)
            self._session.message = None
        if state in {"FINISHED", "CANCELLED"}:
            context.area.header_text_set(None)
            d = context.scene.dimos
            if self._created and not d.steps[self._step_index].goals:
                d.steps.remove(self._step_index)
                d.active_step = max(len(d.steps) - 1, 0)
            markers.rename_markers(d.steps)
            return {"FINISHED"} if self._session.points else {"CANCELLED"}
        return {state}


def register():
    bpy.utils.register_class(DIMOS_OT_click_goals)


def unregister():
    bpy.utils.unregister_class(DIMOS_OT_click_goals)
