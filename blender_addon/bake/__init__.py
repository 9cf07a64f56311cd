"""Baking SMPL-X motion in Blender: the character (armature + skinned body from the core's
body asset), motion baked as actions (one per take), AMASS-style .npz import and export.

Plain functions for scripts and the rest of the add-on; `register()`/`unregister()` add and
remove the operators (blender_addon/__init__.py calls them). Math and version notes:
docs/BAKE.md."""
from .character import build_character, is_character, joint_names_of
from .motion_bake import bake_asset_pose, bake_motion, scene_fps
from .motion_file_io import export_baked_motion, import_motion_file, read_baked_motion
from . import motion_bake
from .operators import CLASSES, active_character, draw_takes, register, unregister
from .takes import accept_take, list_takes, switch_take, take_action_name

__all__ = [
    "build_character", "joint_names_of", "bake_asset_pose", "scene_fps", "bake_motion",
    "export_baked_motion", "import_motion_file", "read_baked_motion", "CLASSES",
    "active_character", "draw_takes", "register", "unregister", "accept_take", "list_takes",
    "switch_take", "take_action_name",
]
