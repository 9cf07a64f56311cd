"""Operators of the preferences: check the runtime, set it up in the background."""
import shutil
from pathlib import Path

import bpy

from ..core.errors import DimosError
from . import jobs, runtime
from .preferences import preferences, runtime_python


class DIMOS_OT_runtime_check(bpy.types.Operator):
    """Check that the core runtime has the right Python, its packages and the core"""
    bl_idname = "dimos.runtime_check"
    bl_label = "Check"

    def execute(self, context):
        result = runtime.check_runtime(runtime_python(context))
        prefs = preferences(context)
        if prefs is not None:
            prefs.last_check = result.summary()
        self.report({"INFO"} if result.ok else {"ERROR"}, result.summary())
        return {"FINISHED"} if result.ok else {"CANCELLED"}


class DIMOS_OT_runtime_setup(bpy.types.Operator):
    """Create the core runtime in the extension's user folder (a venv with Blender's Python, the
    pinned packages, the core); runs in the background with progress"""
    bl_idname = "dimos.runtime_setup"
    bl_label = "Set up runtime"

    def execute(self, context):
        if jobs.is_running("setup"):
            self.report({"WARNING"}, "the runtime is being set up already")
            return {"CANCELLED"}
        try:
            target = runtime.user_runtime_dir()
        except (ValueError, KeyError, RuntimeError):
            self.report({"ERROR"}, "Set up runtime works for the installed extension only: "
                                   "set the runtime's Python in the preferences instead")
            return {"CANCELLED"}
        if target.exists():
            shutil.rmtree(target)  # a half-made runtime from an interrupted setup
        target.parent.mkdir(parents=True, exist_ok=True)

        def finished(job):
            prefs = preferences()
            if prefs is not None and job.state == "ok":
                prefs.last_check = runtime.check_runtime(str(runtime.venv_python(target))).summary()

        try:
            jobs.start_command_job("setup", "Set up runtime", runtime.setup_steps(target),
                                   jobs.new_job_dir("setup"), on_finish=finished)
        except DimosError as exc:
            self.report({"ERROR"}, str(exc))
            return {"CANCELLED"}
        self.report({"INFO"}, f"setting up the core runtime in {target}")
        return {"FINISHED"}


_CLASSES = (DIMOS_OT_runtime_check, DIMOS_OT_runtime_setup)

register, unregister = bpy.utils.register_classes_factory(_CLASSES)
