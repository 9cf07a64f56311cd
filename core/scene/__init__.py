"""Scenes: loading rooms, the add-on's export format, procedural furniture, synthetic rooms.

Importing this package loads nothing heavy: the Blender add-on imports
core.scene.export_format inside Blender's Python, which has no trimesh. The functions below
that need trimesh are imported on first use.
"""
from pathlib import Path

_LAZY = {
    "load_scene": "core.scene.loading",
    "category_from_name": "core.scene.loading",
    "generate_room": "core.scene.synthetic",
    "free_space_map": "core.scene.free_space",
    "sample_furniture": "core.scene.furniture",
    "Scene": "core.scene.model",
    "SceneObject": "core.scene.model",
    "Surface": "core.scene.model",
}

DEFAULT_ROOM_FILE = "default_room.glb"


def default_room_path() -> Path:
    """The bundled default room (examples/rooms/default_room.glb), a furnished 7 x 5 m room."""
    from core.paths import REPO_ROOT
    return REPO_ROOT / "examples" / "rooms" / DEFAULT_ROOM_FILE


def __getattr__(name):
    if name in _LAZY:
        import importlib
        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'core.scene' has no attribute '{name}'")


__all__ = ["default_room_path", *_LAZY]
