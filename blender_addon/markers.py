"""Goal markers: empties in their own collection, so they are easy to see, move and leave out
of the exported scene."""
import bpy

from .addon_paths import MARKER_COLLECTION, ROLE_KEY


def role_collection(scene, name: str, role: str) -> bpy.types.Collection:
    """The add-on's own collection `name` (made with ROLE_KEY `role` if missing), linked to the scene."""
    coll = bpy.data.collections.get(name)
    if coll is None:
        coll = bpy.data.collections.new(name)
        coll[ROLE_KEY] = role
    if coll.name not in scene.collection.children:
        scene.collection.children.link(coll)
    return coll


def marker_collection(scene) -> bpy.types.Collection:
    return role_collection(scene, MARKER_COLLECTION, "markers")


def add_marker(scene, location, step_index: int, goal_index: int) -> bpy.types.Object:
    marker = bpy.data.objects.new(f"Goal {step_index + 1}.{goal_index + 1}", None)
    marker.empty_display_type = "CONE"
    marker.empty_display_size = 0.15
    # A cone points along local +Y; lay it down so it points at the floor like a pin.
    marker.rotation_euler = (3.14159265 / 2, 0.0, 0.0)
    marker.location = location
    marker[ROLE_KEY] = "marker"
    marker.show_name = True
    marker_collection(scene).objects.link(marker)
    return marker


def remove_marker(marker) -> None:
    if marker is not None and marker.name in bpy.data.objects:
        bpy.data.objects.remove(marker, do_unlink=True)


def rename_markers(steps) -> None:
    """Keep marker names in step order after steps are moved or removed."""
    for i, step in enumerate(steps):
        for j, goal in enumerate(step.goals):
            if goal.marker is not None:
                goal.marker.name = f"Goal {i + 1}.{j + 1}"
