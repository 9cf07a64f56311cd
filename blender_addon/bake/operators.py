"""Operators of the bake: build a character from a body asset, import and export AMASS-style
.npz motion, switch and accept takes. Each one reports a user error (core.errors) as a plain
message in the status bar and cancels, instead of showing a traceback."""
import bpy
from bpy.props import BoolProperty, StringProperty
from bpy_extras.io_utils import ExportHelper, ImportHelper

from ...core.errors import DimosError
from . import character, motion_file_io, takes


def active_character(context):
    """The SMPL-X character the user points at: the active armature built by this add-on, or
    the armature its active body mesh is bound to; None otherwise."""
    obj = context.active_object
    if obj is not None and obj.type != "ARMATURE" and obj.parent is not None:
        obj = obj.parent
    return obj if character.is_character(obj) else None


class DIMOS_OT_build_character(bpy.types.Operator, ImportHelper):
    """Build an SMPL-X armature with its skinned body from a body asset file made by the core"""
    bl_idname = "dimos.build_character"
    bl_label = "Build SMPL-X Character"
    bl_options = {"REGISTER", "UNDO"}

    filename_ext = ".npz"
    filter_glob: StringProperty(default="*.npz", options={"HIDDEN"})
    character_name: StringProperty(name="Name", default="SMPLX")

    def execute(self, context):
        try:
            armature = character.build_character(context, self.filepath, self.character_name)
        except DimosError as error:
            self.report({"ERROR"}, str(error))
            return {"CANCELLED"}
        self.report({"INFO"}, f"Built character '{armature.name}'")
        return {"FINISHED"}


class DIMOS_OT_import_motion_npz(bpy.types.Operator, ImportHelper):
    """Import an AMASS-style SMPL-X motion (.npz) and bake it onto the active character,
    starting at the current frame"""
    bl_idname = "dimos.import_motion_npz"
    bl_label = "Import SMPL-X Motion (.npz)"
    bl_options = {"REGISTER", "UNDO"}

    filename_ext = ".npz"
    filter_glob: StringProperty(default="*.npz", options={"HIDDEN"})
    body_asset: StringProperty(
        name="Body asset", subtype="FILE_PATH",
        description="Build a new character from this body asset instead of using the active one")

    def execute(self, context):
        armature = active_character(context)
        if armature is None and not self.body_asset:
            self.report({"ERROR"}, "Select an SMPL-X character built by DIMOS Director, or give a body asset")
            return {"CANCELLED"}
        try:
            action = motion_file_io.import_motion_file(
                context, self.filepath, armature=None if self.body_asset else armature,
                body_asset_path=self.body_asset or None)
        except DimosError as error:
            self.report({"ERROR"}, str(error))
            return {"CANCELLED"}
        self.report({"INFO"}, f"Baked '{action.name}' ({action['dimos_frame_count']} frames)")
        return {"FINISHED"}


class DIMOS_OT_export_motion_npz(bpy.types.Operator, ExportHelper):
    """Export the active character's baked take as an AMASS-style SMPL-X motion (.npz)"""
    bl_idname = "dimos.export_motion_npz"
    bl_label = "Export SMPL-X Motion (.npz)"

    filename_ext = ".npz"
    filter_glob: StringProperty(default="*.npz", options={"HIDDEN"})

    @classmethod
    def poll(cls, context):
        armature = active_character(context)
        return armature is not None and armature.animation_data is not None \
            and armature.animation_data.action is not None

    def execute(self, context):
        armature = active_character(context)
        try:
            motion_file_io.export_baked_motion(armature, armature.animation_data.action, self.filepath)
        except DimosError as error:
            self.report({"ERROR"}, str(error))
            return {"CANCELLED"}
        self.report({"INFO"}, f"Exported '{armature.animation_data.action.name}' to {self.filepath}")
        return {"FINISHED"}


def _take_from_name(operator, context):
    armature = active_character(context)
    action = bpy.data.actions.get(operator.action_name)
    if armature is None or not takes.is_take(action):
        operator.report({"ERROR"}, f"'{operator.action_name}' is not a take of the active character")
        return None, None
    return armature, action


class DIMOS_OT_switch_take(bpy.types.Operator):
    """Show this take on the character"""
    bl_idname = "dimos.switch_take"
    bl_label = "Show Take"
    bl_options = {"REGISTER", "UNDO"}

    action_name: StringProperty(name="Take")

    def execute(self, context):
        armature, action = _take_from_name(self, context)
        if action is None:
            return {"CANCELLED"}
        takes.switch_take(armature, action)
        return {"FINISHED"}


class DIMOS_OT_accept_take(bpy.types.Operator):
    """Keep this take and delete the job's other takes (one undo step)"""
    bl_idname = "dimos.accept_take"
    bl_label = "Accept Take"
    bl_options = {"REGISTER", "UNDO"}

    action_name: StringProperty(name="Take")

    def execute(self, context):
        armature, action = _take_from_name(self, context)
        if action is None:
            return {"CANCELLED"}
        # Blender pushes the undo step of an UNDO operator itself
        takes.accept_take(armature, action, push_undo=False)
        return {"FINISHED"}


def draw_takes(layout, context) -> None:
    """Draw the active character's takes (for the directing panel): one row per take with a
    button to show it and one to accept it."""
    armature = active_character(context)
    if armature is None:
        layout.label(text="Select a character to see its takes")
        return
    shown = armature.animation_data.action if armature.animation_data else None
    all_takes = takes.list_takes(armature)
    if not all_takes:
        layout.label(text="No takes baked yet")
    for action in all_takes:
        row = layout.row(align=True)
        icon = "CHECKMARK" if action.get(takes.PROP_ACCEPTED) else ("PLAY" if action == shown else "ACTION")
        show = row.operator(DIMOS_OT_switch_take.bl_idname, text=action.name, icon=icon, depress=action == shown)
        show.action_name = action.name
        accept = row.operator(DIMOS_OT_accept_take.bl_idname, text="", icon="CHECKMARK")
        accept.action_name = action.name


def _menu_import(self, context):
    self.layout.operator(DIMOS_OT_import_motion_npz.bl_idname, text="SMPL-X Motion (.npz)")


def _menu_export(self, context):
    self.layout.operator(DIMOS_OT_export_motion_npz.bl_idname, text="SMPL-X Motion (.npz)")


CLASSES = (DIMOS_OT_build_character, DIMOS_OT_import_motion_npz, DIMOS_OT_export_motion_npz,
           DIMOS_OT_switch_take, DIMOS_OT_accept_take)


def register():
    for cls in CLASSES:
        bpy.utils.register_class(cls)
    bpy.types.TOPBAR_MT_file_import.append(_menu_import)
    bpy.types.TOPBAR_MT_file_export.append(_menu_export)


def unregister():
    bpy.types.TOPBAR_MT_file_export.remove(_menu_export)
    bpy.types.TOPBAR_MT_file_import.remove(_menu_import)
    for cls in reversed(CLASSES):
        bpy.utils.unregister_class(cls)
