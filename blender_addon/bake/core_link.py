"""The core's numpy-only modules, reached the same way wherever the add-on runs.

Inside the installed extension the repository root is the extension package (e.g.
`bl_ext.user_default.dimos_director`), so `core` is a sibling of `blender_addon` in it; in the
tests and headless scripts both are top-level packages. Only bpy-free, torch-free core modules
may be imported here: Blender's Python has numpy < 2 and no torch."""
import importlib

# "" when blender_addon is top-level, "bl_ext.<repo>.<id>." inside the extension
_PREFIX = __package__.rpartition("blender_addon")[0]


def core_module(name: str):
    """Import `core.<name>` (e.g. 'body.motion_io') relative to where the add-on lives."""
    return importlib.import_module(f"{_PREFIX}core.{name}")


rotations = core_module("body.rotations")
