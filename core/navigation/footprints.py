"""Where each object stands, seen from above: the union of its triangles projected on the
floor. Used to say which object a point is inside, and by the tests to check that paths
keep clear of furniture."""
from __future__ import annotations

from typing import Optional

import numpy as np
import shapely

from core.scene.model import Scene

# Parts higher than this above the floor (a lamp, a shelf over a bed) do not block walking.
BLOCKING_HEIGHT = 1.8


def mesh_footprint(mesh, floor_z: float = 0.0, max_height: float = BLOCKING_HEIGHT) -> shapely.Geometry:
    corners = mesh.vertices[mesh.faces]  # (F, 3, 3)
    low = corners[:, :, 2].min(axis=1) < floor_z + max_height
    xy = corners[low][:, :, :2]
    area = 0.5 * np.abs((xy[:, 1, 0] - xy[:, 0, 0]) * (xy[:, 2, 1] - xy[:, 0, 1])
                        - (xy[:, 2, 0] - xy[:, 0, 0]) * (xy[:, 1, 1] - xy[:, 0, 1]))
    xy = xy[area > 1e-10]  # vertical faces project to slivers that add nothing
    if len(xy) == 0:
        return shapely.Polygon()
    rings = np.concatenate([xy, xy[:, :1]], axis=1)
    return shapely.union_all(shapely.polygons(rings)).buffer(0)


class ObjectFootprints:
    """Footprints of every object of a scene except the floor."""

    def __init__(self, scene: Scene):
        floor_z = float(scene.floor.vertices[:, 2].max()) if scene.floor is not None and len(scene.floor.vertices) else 0.0
        self.names: list[str] = []
        self.categories: list[str] = []
        self.shapes: list[shapely.Geometry] = []
        for obj in scene.objects:
            if obj.category == "floor":
                continue
            shape = mesh_footprint(obj.mesh, floor_z)
            if shape.is_empty:
                continue
            shapely.prepare(shape)
            self.names.append(obj.name)
            self.categories.append(obj.category)
            self.shapes.append(shape)

    def object_at(self, point_xy) -> Optional[str]:
        """Name of the object whose footprint contains the point, None if it is in the open."""
        x, y = float(point_xy[0]), float(point_xy[1])
        for name, shape in zip(self.names, self.shapes):
            if shapely.contains_xy(shape, x, y):
                return name
        return None

    def category_of(self, name: str) -> str:
        return self.categories[self.names.index(name)]

    def inside_any(self, points_xy: np.ndarray) -> np.ndarray:
        points = np.asarray(points_xy, dtype=np.float64).reshape(-1, 2)
        hit = np.zeros(len(points), dtype=bool)
        for shape in self.shapes:
            hit |= shapely.contains_xy(shape, points[:, 0], points[:, 1])
        return hit

    def distance_to_nearest(self, points_xy: np.ndarray) -> np.ndarray:
        """Distance (m) from each point to the nearest footprint (0 inside one)."""
        points = shapely.points(np.asarray(points_xy, dtype=np.float64).reshape(-1, 2))
        if not self.shapes:
            return np.full(len(points), np.inf)
        return np.min([shapely.distance(shape, points) for shape in self.shapes], axis=0)
