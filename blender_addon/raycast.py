"""Clicking goals on the floor: a plain ray-cast onto the scene's geometry, usable without a
window (tests, scripts), and the click session the modal operator feeds with events."""
from dataclasses import dataclass
from typing import Callable, Optional

from mathutils import Vector

from .addon_paths import ROLE_KEY

# A goal must lie on a surface one can stand on: a face tilted at most ~35 degrees.
MIN_FLOOR_NORMAL_Z = 0.8
_SKIP_EPSILON = 1e-4


@dataclass
class FloorHit:
    location: Vector
    normal: Vector
    object_name: str


def excluded_from_picking(obj, character=None) -> bool:
    """Markers, previews and the character are not part of the room."""
    if obj is None:
        return True
    if obj.get(ROLE_KEY):
        return True
    while character is not None and obj is not None:
        if obj == character:
            return True
        obj = obj.parent
    return False


def ray_cast_scene(scene, depsgraph, origin, direction, character=None, max_hops: int = 16):
    """First hit of the ray on room geometry, or None. Returns (location, normal, object).

    Hits on markers or the character are stepped over, so clicking through a marker still
    lands on the floor behind it."""
    origin = Vector(origin)
    direction = Vector(direction).normalized()
    for _ in range(max_hops):
        hit, location, normal, _index, obj, _matrix = scene.ray_cast(depsgraph, origin, direction)
        if not hit:
            return None
        if excluded_from_picking(obj, character):
            origin = location + direction * _SKIP_EPSILON
            continue
        return location, normal, obj
    return None


def ray_cast_floor(scene, depsgraph, origin, direction, character=None):
    """The floor point under a ray: returns (FloorHit, None) or (None, reason)."""
    found = ray_cast_scene(scene, depsgraph, origin, direction, character)
    if found is None:
        return None, "nothing under the cursor: click on the floor"
    location, normal, obj = found
    if normal.z < MIN_FLOOR_NORMAL_Z:
        return None, (f"the click hit a steep face of '{obj.name}' (a wall or the side of an object): "
                      "click on the floor")
    return FloorHit(location.copy(), normal.copy(), obj.name), None


def region_ray(region, rv3d, coord):
    """The view ray through a pixel of a 3D viewport region: (origin, direction)."""
    from bpy_extras import view3d_utils
    origin = view3d_utils.region_2d_to_origin_3d(region, rv3d, coord)
    direction = view3d_utils.region_2d_to_vector_3d(region, rv3d, coord)
    return origin, direction


class ClickSession:
    """What the click operator does with each event, without needing a window.

    `ray_from_coord(coord)` gives the view ray of a mouse position; `on_point(hit)` stores a
    goal. Returns 'RUNNING_MODAL', 'PASS_THROUGH', 'FINISHED' or 'CANCELLED' like a modal
    operator; the reason for the last rejected click is kept in `message`."""

    NAVIGATION_EVENTS = {"MIDDLEMOUSE", "WHEELUPMOUSE", "WHEELDOWNMOUSE", "MOUSEMOVE",
                         "TRACKPADPAN", "TRACKPADZOOM", "NDOF_MOTION"}

    def __init__(self, scene, depsgraph, ray_from_coord: Callable, on_point: Callable, character=None):
        self.scene = scene
        self.depsgraph = depsgraph
        self.ray_from_coord = ray_from_coord
        self.on_point = on_point
        self.character = character
        self.points: list[FloorHit] = []
        self.message: Optional[str] = None

    def handle(self, event_type: str, value: str, coord=None) -> str:
        if event_type in {"ESC", "RET", "NUMPAD_ENTER", "RIGHTMOUSE"} and value == "PRESS":
            return "FINISHED" if self.points else "CANCELLED"
        if event_type == "LEFTMOUSE" and value == "PRESS":
            origin, direction = self.ray_from_coord(coord)
            hit, reason = ray_cast_floor(self.scene, self.depsgraph, origin, direction, self.character)
            if hit is None:
                self.message = reason
            else:
                self.message = None
                self.points.append(hit)
                self.on_point(hit)
            return "RUNNING_MODAL"
        if event_type in self.NAVIGATION_EVENTS:
            return "PASS_THROUGH"
        return "RUNNING_MODAL"
