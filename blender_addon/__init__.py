"""The Blender side of DIMOS Director: preferences, the directing panel, goal markers, the
background job runner, the plan preview and the headless command. It never imports torch,
trimesh or numpy 2: it talks to the core runtime through job folders and a worker process.
"""
import importlib
import importlib.util
import sys

from . import (commands, core_link, directing_ops, jobs, panel, plan_preview, preferences, properties,
               runtime_ops, walk_click)

# Order matters: property groups before the operators and panels that use them.
_MODULES = (preferences, properties, directing_ops, walk_click, runtime_ops, jobs,
            plan_preview, panel, commands)


# Why the bake operators are missing, if they are (shown in the panel and the console).
BAKE_UNAVAILABLE = ""


def _bake_module():
    global BAKE_UNAVAILABLE
    # The bake subpackage registers its own operators when it provides register().
    if importlib.util.find_spec(__name__ + ".bake") is None:
        BAKE_UNAVAILABLE = "the bake module is not part of this build"
        return None
    try:
        module = importlib.import_module(__name__ + ".bake")
    except ImportError as exc:
        # Planning and jobs do not need the bake; keep them usable and say what is wrong.
        BAKE_UNAVAILABLE = f"baking is unavailable: {exc}"
        print(f"DIMOS Director: {BAKE_UNAVAILABLE}", file=sys.stderr)
        return None
    return module if hasattr(module, "register") and hasattr(module, "unregister") else None


def register():
    core_link.link_core()
    for module in _MODULES:
        module.register()
    bake = _bake_module()
    if bake is not None:
        bake.register()


def unregister():
    bake = _bake_module()
    if bake is not None:
        bake.unregister()
    for module in reversed(_MODULES):
        module.unregister()
    core_link.unlink_core()
