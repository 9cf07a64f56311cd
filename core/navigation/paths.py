"""Path search on the path navmesh (agent radius 0.2 m) with pynavmesh, and the errors a
user sees when a start or goal cannot be used: inside furniture, off the navmesh, or on an
island that the start cannot reach, each with the nearest point that would work."""
from __future__ import annotations

from typing import Optional

import numpy as np

from core.errors import NavigationError, UnusablePointError
from core.navigation.adapter import yup_to_zup, zup_to_yup
from core.navigation.navmesh import NavMesh

# pynavmesh's A* runs over triangle centres, which on long thin triangles is not the shortest
# route; with a coefficient it also tries every route up to this factor longer and keeps the
# shortest after string-pulling. Measured on a 7 x 7 m room with 8 objects (200 queries):
# None: median 0.6 ms, worst 11 ms; 1.2: median 0.9 ms, worst 3 ms, paths 4% shorter in total;
# 1.5: 1.6% shorter still but a worst case of 7 ms, as the enumeration of routes blows up.
LENGTH_LIMIT_COEFFICIENT = 1.2


class PathFinder:
    """pynavmesh's navmesh built once from our (filtered) triangles, queried in Z-up."""

    def __init__(self, mesh: NavMesh):
        from pathfinder.navmesh import Navmesh

        self.mesh = mesh
        vertices = [tuple(v) for v in zup_to_yup(mesh.vertices).tolist()]
        self._navmesh = Navmesh(vertices, mesh.triangles.tolist())

    def search(self, start_xyz: np.ndarray, goal_xyz: np.ndarray,
               length_limit_coefficient: Optional[float] = LENGTH_LIMIT_COEFFICIENT) -> np.ndarray:
        """Waypoints (K, 3) from start to goal (both included), empty (0, 3) when no path."""
        start = tuple(zup_to_yup(np.asarray(start_xyz, dtype=np.float64)).tolist())
        goal = tuple(zup_to_yup(np.asarray(goal_xyz, dtype=np.float64)).tolist())
        raw = self._navmesh.search_path(start, goal, length_limit_coefficient)
        if not raw:
            return np.zeros((0, 3))
        path = yup_to_zup(np.array(raw, dtype=np.float64))
        keep = np.ones(len(path), dtype=bool)
        keep[1:] = np.linalg.norm(np.diff(path, axis=0), axis=1) > 1e-6
        return path[keep]


def _as_xy(point, role: str) -> np.ndarray:
    array = np.asarray(point, dtype=np.float64).reshape(-1)
    if array.shape[0] not in (2, 3) or not np.all(np.isfinite(array)):
        raise NavigationError(f"{role} must be finite (x, y) or (x, y, z) in metres, got {point!r}")
    return array[:2]


def _fmt(xy) -> str:
    return f"({xy[0]:.2f}, {xy[1]:.2f})"


class _Located:
    def __init__(self, xy: np.ndarray, triangle: int):
        self.xy, self.triangle = xy, triangle


def _resolve(nav, xy: np.ndarray, role: str, snap: bool, island: Optional[int]) -> _Located:
    """Check that a start (island None) or goal (on the start's island) is usable; snap or raise."""
    mesh: NavMesh = nav.path_mesh
    triangle = int(mesh.locate(xy)[0])
    if triangle >= 0 and (island is None or mesh.components[triangle] == island):
        return _Located(xy, triangle)
    mask = None if island is None else mesh.components == island
    nearest, nearest_tri = mesh.closest_points(xy, mask)
    if snap:
        return _Located(nearest[0], int(nearest_tri[0]))
    inside = nav.footprints.object_at(xy)
    where = f"{role} {_fmt(xy)}"
    if triangle >= 0:
        problem = (f"{where} is unreachable: it is on a walkable island that is not connected to the start "
                   f"(enclosed by furniture or walls)")
    elif inside is not None:
        problem = f"{where} is inside furniture: inside object '{inside}' ({nav.footprints.category_of(inside)})"
    else:
        problem = (f"{where} is off the navmesh: not on the walkable floor (outside the room, or closer "
                   f"than {mesh.agent_radius:.2f} m to a wall or object)")
    raise UnusablePointError(f"{problem}; the nearest reachable point is {_fmt(nearest[0])}. "
                             f"Move the {role} there.", role=role, point=xy, nearest=nearest[0])


def find_path(nav, start, goal, snap: bool = False,
              length_limit_coefficient: Optional[float] = LENGTH_LIMIT_COEFFICIENT) -> np.ndarray:
    """Collision-free waypoints (K, 3), Z up, from start to goal on `nav.path_mesh`.

    `nav` is a SceneNavigation; start and goal are (x, y) or (x, y, z) (z is ignored: the
    path lies on the floor). A start or goal inside furniture, off the navmesh, or (goal only)
    on an island the start cannot reach raises NavigationError naming the case, the point,
    the object it is inside and the nearest reachable point; snap=True moves it there instead.
    The first waypoint is the (snapped) start, the last the (snapped) goal.
    """
    start_at = _resolve(nav, _as_xy(start, "start"), "start", snap, island=None)
    island = int(nav.path_mesh.components[start_at.triangle])
    goal_at = _resolve(nav, _as_xy(goal, "goal"), "goal", snap, island=island)
    mesh = nav.path_mesh
    ends = np.array([start_at.xy, goal_at.xy])
    heights = mesh.height_at(np.array([start_at.triangle, goal_at.triangle]), ends)
    start_xyz = np.array([*start_at.xy, heights[0]])
    goal_xyz = np.array([*goal_at.xy, heights[1]])
    path = nav.path_finder.search(start_xyz, goal_xyz, length_limit_coefficient)
    if len(path) == 0:  # the island check above makes this a disagreement with pynavmesh
        raise NavigationError(f"no path found from start {_fmt(start_xyz)} to goal {_fmt(goal_xyz)} "
                              f"although both are on the same walkable island")
    path[0], path[-1] = start_xyz, goal_xyz
    return path


def path_length(path: np.ndarray) -> float:
    return float(np.linalg.norm(np.diff(np.asarray(path), axis=0), axis=1).sum()) if len(path) > 1 else 0.0
