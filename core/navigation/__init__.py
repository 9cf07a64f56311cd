"""Navigation: navmesh baking (pynavmesh, Z-up adapter), path search with clear errors,
training waypoint pairs, and body-centred walkability maps."""
from core.navigation.adapter import PATH_PARAMS, TIGHT_PARAMS, BakeParams
from core.navigation.baking import SceneNavigation, bake_navmesh
from core.navigation.navmesh import NavMesh
from core.navigation.pairs import sample_waypoint_pairs
from core.navigation.paths import find_path, path_length
from core.navigation.walkability import WalkabilityMapper

__all__ = ["BakeParams", "PATH_PARAMS", "TIGHT_PARAMS", "SceneNavigation", "bake_navmesh", "NavMesh",
           "sample_waypoint_pairs", "find_path", "path_length", "WalkabilityMapper"]
