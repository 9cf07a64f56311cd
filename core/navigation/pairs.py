"""Start/goal pairs for training locomotion, as in the DIMOS appendix (A.1): sample a start
and a goal on the path navmesh, plan the path, and use each pair of consecutive waypoints."""
from __future__ import annotations

import numpy as np

from core.errors import NavigationError
from core.navigation.paths import find_path

MAX_TRIES_PER_PAIR = 50


def sample_waypoint_pairs(nav, n_pairs: int, rng: np.random.Generator, min_distance: float = 0.3) -> np.ndarray:
    """(n_pairs, 2, 3) consecutive waypoints of paths between random points of the path navmesh.

    Start and goal are drawn uniformly by area on one island (chosen by area too), at least
    `min_distance` apart so that no pair is degenerate. Deterministic for a given rng state.
    """
    if n_pairs <= 0:
        return np.zeros((0, 2, 3))
    mesh = nav.path_mesh
    pairs: list[np.ndarray] = []
    tries = 0
    while len(pairs) < n_pairs:
        tries += 1
        if tries > MAX_TRIES_PER_PAIR * n_pairs:
            raise NavigationError(f"could not sample {n_pairs} waypoint pairs on scene '{nav.scene.name}': "
                                  f"its walkable floor is too small (area {mesh.area:.2f} m²)")
        start, start_tri = mesh.sample_points(1, rng)
        island = mesh.components[start_tri[0]]
        goal, _ = mesh.sample_points(1, rng, triangle_mask=mesh.components == island)
        if np.linalg.norm(goal[0, :2] - start[0, :2]) < min_distance:
            continue
        path = find_path(nav, start[0], goal[0])
        segments = np.stack([path[:-1], path[1:]], axis=1)
        long_enough = np.linalg.norm(segments[:, 1, :2] - segments[:, 0, :2], axis=1) > 1e-3
        pairs.extend(segments[long_enough])
    return np.array(pairs[:n_pairs])
