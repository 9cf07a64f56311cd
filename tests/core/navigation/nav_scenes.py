"""Hand-built rooms with known answers for the navigation tests (boxes on a floor, walls)."""
import numpy as np
import trimesh

from core.scene.model import Scene, SceneObject


def box_object(name: str, category: str, extents, center) -> SceneObject:
    mesh = trimesh.creation.box(extents=extents)
    mesh.apply_translation(center)
    return SceneObject(name=name, mesh=mesh, category=category)


def floor_quad(x0, y0, x1, y1) -> trimesh.Trimesh:
    return trimesh.Trimesh(vertices=[[x0, y0, 0], [x1, y0, 0], [x1, y1, 0], [x0, y1, 0]],
                           faces=[[0, 1, 2], [0, 2, 3]], process=False)


def walls(x0, y0, x1, y1, height=2.5, thickness=0.1) -> list[SceneObject]:
    w, d, t = x1 - x0, y1 - y0, thickness
    return [box_object("Wall.south", "wall", [w + 2 * t, t, height], [(x0 + x1) / 2, y0 - t / 2, height / 2]),
            box_object("Wall.north", "wall", [w + 2 * t, t, height], [(x0 + x1) / 2, y1 + t / 2, height / 2]),
            box_object("Wall.west", "wall", [t, d, height], [x0 - t / 2, (y0 + y1) / 2, height / 2]),
            box_object("Wall.east", "wall", [t, d, height], [x1 + t / 2, (y0 + y1) / 2, height / 2])]


def hand_room() -> Scene:
    """A 6 x 4 m room (x 0..6, y 0..4):
    - Table, 1.2 x 1.6 x 0.75 m at (3, 2): blocks the straight line from (1, 2) to (5, 2);
    - Bed, 2.0 x 1.4 x 0.5 m at (1.2, 3.2): its top is a walkable island Recast finds;
    - Chair, a 0.45 m cube at (1, 0.8);
    - Shelf.A / Shelf.B, 1 m high, close off the corner x 4.8..6, y 0..1.2: a floor pocket
      nobody can reach from the rest of the room.
    """
    objects = [
        box_object("Table", "table", [1.2, 1.6, 0.75], [3.0, 2.0, 0.375]),
        box_object("Bed", "bed", [2.0, 1.4, 0.5], [1.2, 3.2, 0.25]),
        box_object("Chair", "chair", [0.45, 0.45, 0.45], [1.0, 0.8, 0.225]),
        box_object("Shelf.A", "other", [0.2, 1.4, 1.0], [4.7, 0.7, 0.5]),
        box_object("Shelf.B", "other", [1.4, 0.2, 1.0], [5.3, 1.3, 0.5]),
    ] + walls(0, 0, 6, 4)
    return Scene(objects=objects, floor=floor_quad(0, 0, 6, 4), name="hand_room")


def empty_room(size=3.0) -> Scene:
    return Scene(objects=walls(0, 0, size, size), floor=floor_quad(0, 0, size, size), name="empty_room")


def dense_segment_points(path: np.ndarray, step: float = 0.01) -> np.ndarray:
    """XY points every `step` metres along a polyline (K, 2+), ends included."""
    points = [path[:1, :2]]
    for a, b in zip(path[:-1, :2], path[1:, :2]):
        n = max(int(np.ceil(np.linalg.norm(b - a) / step)), 1)
        t = np.linspace(0, 1, n + 1)[1:, None]
        points.append(a + t * (b - a))
    return np.concatenate(points)
