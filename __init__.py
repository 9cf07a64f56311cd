"""Blender extension entry point: the add-on itself lives in blender_addon/.

The imports happen inside register/unregister so that importing this folder as a package
outside Blender (a test runner collecting the repository does) needs no bpy.
"""


def register():
    from .blender_addon import register as register_addon
    register_addon()


def unregister():
    from .blender_addon import unregister as unregister_addon
    unregister_addon()
