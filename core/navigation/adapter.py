"""The bridge to pynavmesh (imported as `pathfinder`), which is a y-up Recast port.

Our world is Z up. The rotation (x, y, z) -> (x, z, -y) has determinant +1, so it maps
upward-facing triangles to upward-facing ones without touching the winding; pynavmesh's
slope test (normal . +y) then sees the same floors and seats that we see.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np


def zup_to_yup(points: np.ndarray) -> np.ndarray:
    points = np.asarray(points, dtype=np.float64)
    return np.stack([points[..., 0], points[..., 2], -points[..., 1]], axis=-1)


def yup_to_zup(points: np.ndarray) -> np.ndarray:
    points = np.asarray(points, dtype=np.float64)
    return np.stack([points[..., 0], -points[..., 2], points[..., 1]], axis=-1)


@dataclass(frozen=True)
class BakeParams:
    """Recast settings in metres and degrees (pynavmesh converts them to cells).

    The erosion by `agent_radius` is done in whole cells (ceil(radius / cell_size)), so the
    cell size bounds how exactly the radius is honoured: 0.05 m cells give exactly 0.2 m for
    path finding, 0.03 m cells give 0.03 m for the tight mesh (finer cells cost bake time
    quadratically in this pure-Python baker). `agent_max_climb` is kept low so that seats,
    beds and table tops become separate islands instead of being joined to the floor.
    """
    agent_radius: float
    cell_size: float
    cell_height: float = 0.05
    agent_height: float = 1.8
    agent_max_climb: float = 0.1
    agent_max_slope: float = 30.0
    region_min_size: int = 8
    region_merge_size: int = 20
    edge_max_error: float = 1.0
    edge_max_len: float = 12.0

    def as_dict(self) -> dict:
        return asdict(self)


PATH_PARAMS = BakeParams(agent_radius=0.2, cell_size=0.05)
TIGHT_PARAMS = BakeParams(agent_radius=0.02, cell_size=0.03)


def bake_triangles(vertices: np.ndarray, faces: np.ndarray, params: BakeParams) -> tuple[np.ndarray, np.ndarray]:
    """Bake a triangle navmesh of the Z-up triangle soup; returns (vertices (N,3) Z-up, triangles (M,3))."""
    from pathfinder import navmesh_baker

    from core.errors import NavigationError

    baker = navmesh_baker.NavmeshBaker()
    baker.add_geometry(zup_to_yup(vertices).tolist(), np.asarray(faces, dtype=np.int64).tolist())
    ok = baker.bake(cell_size=params.cell_size, cell_height=params.cell_height,
                    agent_height=params.agent_height, agent_radius=params.agent_radius,
                    agent_max_climb=params.agent_max_climb, agent_max_slope=params.agent_max_slope,
                    region_min_size=params.region_min_size, region_merge_size=params.region_merge_size,
                    edge_max_len=params.edge_max_len, edge_max_error=params.edge_max_error,
                    verts_per_poly=3)
    out_vertices, polygons = baker.get_polygonization()
    if not ok or not polygons:
        raise NavigationError(
            f"the navmesh baker found no walkable floor (agent radius {params.agent_radius} m, "
            f"{len(faces)} input triangles): is there a floor, and is it wider than the agent?")
    triangles = np.array([p for p in polygons if len(p) == 3], dtype=np.int64)
    if len(triangles) != len(polygons):  # verts_per_poly=3 should make this impossible
        raise NavigationError("the navmesh baker returned polygons that are not triangles")
    return yup_to_zup(np.array(out_vertices, dtype=np.float64)), triangles
