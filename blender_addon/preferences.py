"""Add-on preferences: which Python runs the core, and the buttons to set it up and check it."""
import bpy
from bpy.props import StringProperty

from .addon_paths import ADDON_ID
from . import runtime


def preferences(context=None):
    context = context or bpy.context
    addon = context.preferences.addons.get(ADDON_ID)
    return addon.preferences if addon is not None else None


def runtime_python(context=None) -> str:
    prefs = preferences(context)
    return runtime.resolve_python(prefs.runtime_python if prefs is not None else "")


class DimosPreferences(bpy.types.AddonPreferences):
    bl_idname = ADDON_ID

    runtime_python: StringProperty(
        name="Core Runtime Python", subtype="FILE_PATH",
        description="Python of the core runtime (empty: found automatically: the checkout's .venv, "
                    "else the runtime made by Set up runtime)")
    last_check: StringProperty(name="Last Check", options={"SKIP_SAVE"})

    def draw(self, context):
        from . import jobs
        layout = self.layout
        layout.prop(self, "runtime_python")
        found = runtime.resolve_python(self.runtime_python)
        layout.label(text=f"Using: {found or 'none found'}", icon="CHECKMARK" if found else "ERROR")
        row = layout.row()
        row.operator("dimos.runtime_check", icon="VIEWZOOM")
        row.operator("dimos.runtime_setup", icon="IMPORT")
        setup = jobs.latest("setup")
        if setup is not None:
            jobs.draw_job(layout, setup)
        if self.last_check:
            jobs._wrapped(layout, self.last_check, "INFO", width=90)


def register():
    bpy.utils.register_class(DimosPreferences)


def unregister():
    bpy.utils.unregister_class(DimosPreferences)
