"""Blender extension entry point: the add-on itself lives in blender_addon/."""
from .blender_addon import register, unregister  # noqa: F401
