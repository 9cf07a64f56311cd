"""Where a person can stand, as a raster: the floor minus everything below head height,
grown by the body's radius. A quick check that a room's floor is one connected piece,
independent of the navigation mesh (which should agree with it)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import shapely
from scipy import ndimage

from core.scene.model import Scene


@dataclass
class FreeSpace:
    free: np.ndarray     # (ny, nx) bool, True where a body centre fits
    origin: np.ndarray   # world XY of cell (0, 0)'s centre
    cell: float
    labels: np.ndarray   # (ny, nx) int, connected component of each free cell (0: blocked)
    components: int

    def largest_fraction(self) -> float:
        """Share of the free cells that lie in the largest connected piece."""
        if not self.free.any():
            return 0.0
        sizes = np.bincount(self.labels[self.free])
        return float(sizes.max() / self.free.sum())


def obstacle_footprint(scene: Scene, below: float = 1.8):
    """Union of the XY shadows of every obstacle triangle that reaches below `below` metres."""
    mesh = scene.obstacle_mesh()
    if len(mesh.faces) == 0:
        return shapely.Polygon()
    tri = mesh.vertices[mesh.faces]
    low = tri[:, :, 2].min(axis=1) < below
    xy = tri[low][:, :, :2]
    area2 = np.abs((xy[:, 1, 0] - xy[:, 0, 0]) * (xy[:, 2, 1] - xy[:, 0, 1])
                   - (xy[:, 2, 0] - xy[:, 0, 0]) * (xy[:, 1, 1] - xy[:, 0, 1]))
    xy = xy[area2 > 1e-10]  # vertical faces cast no area; their edges belong to other faces
    polygons = shapely.polygons(np.concatenate([xy, xy[:, :1]], axis=1))
    return shapely.union_all(polygons)


def free_space_map(scene: Scene, agent_radius: float = 0.2, cell: float = 0.05) -> FreeSpace:
    """Rasterise the floor at `cell` metres: a cell is free when its centre lies on the floor
    and at least `agent_radius` from every obstacle footprint (4-connected components)."""
    floor_tri = scene.floor.vertices[scene.floor.faces][:, :, :2]
    floor = shapely.union_all(shapely.polygons(np.concatenate([floor_tri, floor_tri[:, :1]], 1)))
    blocked = obstacle_footprint(scene).buffer(agent_radius, quad_segs=4)
    walkable = floor.buffer(-agent_radius).difference(blocked)
    x0, y0, x1, y1 = floor.bounds
    xs = np.arange(x0 + cell / 2, x1, cell)
    ys = np.arange(y0 + cell / 2, y1, cell)
    gx, gy = np.meshgrid(xs, ys)
    free = shapely.contains_xy(walkable, gx, gy) if not walkable.is_empty \
        else np.zeros(gx.shape, bool)
    labels, count = ndimage.label(free)
    return FreeSpace(free=free, origin=np.array([xs[0], ys[0]]), cell=cell, labels=labels,
                     components=int(count))
