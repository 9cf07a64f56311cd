"""Baking a scene's navmeshes: one for path finding (agent radius 0.2 m) and a tight one
(0.02 m) for walkability maps, with the walkable islands that are not floor (seat, bed and
table tops, wall tops) removed, and a disk cache keyed by the geometry and the settings."""
from __future__ import annotations

import hashlib
import json
import os
import tempfile
from importlib import metadata
from pathlib import Path

import numpy as np
import trimesh

from core.errors import NavigationError
from core.navigation.adapter import PATH_PARAMS, TIGHT_PARAMS, BakeParams, bake_triangles
from core.navigation.navmesh import NavMesh
from core.paths import cache_dir
from core.scene.model import Scene

# Bump when the baking or the island filter changes, so stale cache entries are not reused.
CACHE_FORMAT = 1


def scene_geometry(scene: Scene) -> trimesh.Trimesh:
    """The triangle soup the baker sees: the floor and every object, walls included."""
    meshes = [scene.floor] + [o.mesh for o in scene.objects if o.category != "floor"]
    meshes = [m for m in meshes if m is not None and len(m.faces)]
    if not meshes:
        raise NavigationError(f"scene '{scene.name}' has no geometry to bake a navmesh from")
    soup = trimesh.util.concatenate(meshes)
    if not np.all(np.isfinite(soup.vertices)):
        raise NavigationError(f"scene '{scene.name}' has NaN or infinite vertices; cannot bake a navmesh")
    return soup


def floor_height(scene: Scene) -> float:
    if scene.floor is None or len(scene.floor.vertices) == 0:
        raise NavigationError(f"scene '{scene.name}' has no floor mesh; cannot tell the floor from table tops")
    return float(scene.floor.vertices[:, 2].max())


def geometry_key(soup: trimesh.Trimesh, params: BakeParams, floor_z: float) -> str:
    digest = hashlib.sha256()
    digest.update(np.ascontiguousarray(soup.vertices, dtype=np.float64).tobytes())
    digest.update(np.ascontiguousarray(soup.faces, dtype=np.int64).tobytes())
    settings = {"params": params.as_dict(), "floor_z": round(floor_z, 6), "format": CACHE_FORMAT,
                "pynavmesh": _pynavmesh_version()}
    digest.update(json.dumps(settings, sort_keys=True).encode())
    return digest.hexdigest()[:32]


def keep_floor_islands(mesh: NavMesh, floor_z: float, tolerance: float) -> NavMesh:
    """Drop every island not lying at floor height: a chair seat or a bed is a flat walkable
    surface to Recast, but no one walks there. Pockets of floor enclosed by furniture stay
    (they are floor; the path search reports them unreachable from elsewhere)."""
    z = mesh.vertices[mesh.triangles][:, :, 2]
    per_island_max = np.zeros(mesh.n_components)
    np.maximum.at(per_island_max, mesh.components, np.abs(z - floor_z).max(axis=1))
    return mesh.subset(per_island_max[mesh.components] <= tolerance)


def bake_navmesh(scene: Scene, params: BakeParams, use_cache: bool = True) -> NavMesh:
    """The scene's floor navmesh for one set of settings, from the disk cache when possible."""
    soup = scene_geometry(scene)
    floor_z = floor_height(scene)
    key = geometry_key(soup, params, floor_z)
    path = cache_dir() / "navmesh" / f"{key}.npz"
    if use_cache and path.exists():
        try:
            with np.load(path) as data:
                return NavMesh(data["vertices"], data["triangles"], params.agent_radius, params.as_dict())
        except (OSError, ValueError, KeyError):
            pass  # a damaged entry (interrupted write on another system): bake it again
    vertices, triangles = bake_triangles(soup.vertices, soup.faces, params)
    raw = NavMesh(vertices, triangles, params.agent_radius, params.as_dict())
    mesh = keep_floor_islands(raw, floor_z, tolerance=max(2 * params.cell_height, 0.06))
    if len(mesh.triangles) == 0:
        raise NavigationError(
            f"scene '{scene.name}': no walkable floor at z = {floor_z:.2f} m for an agent of radius "
            f"{params.agent_radius} m (walkable surfaces found only on furniture)")
    if use_cache:
        _save_atomically(path, vertices=mesh.vertices, triangles=mesh.triangles)
    return mesh


def _save_atomically(path: Path, **arrays) -> None:
    # Written to a temporary name first so an interrupted bake never leaves a truncated entry.
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=".tmp.npz")
    os.close(fd)
    try:
        np.savez(tmp, **arrays)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)


def _pynavmesh_version() -> str:
    try:
        return metadata.version("pynavmesh")
    except metadata.PackageNotFoundError:
        return "unknown"


class SceneNavigation:
    """Both navmeshes of a scene, and the scene itself (to name the object a point is in)."""

    def __init__(self, scene: Scene, path_mesh: NavMesh, tight_mesh: NavMesh | None = None,
                 tight_params: BakeParams = TIGHT_PARAMS, use_cache: bool = True):
        self.scene = scene
        self.path_mesh = path_mesh
        self._tight_mesh = tight_mesh
        self._tight_params, self._use_cache = tight_params, use_cache
        self.floor_z = floor_height(scene)

    @classmethod
    def build(cls, scene: Scene, path_params: BakeParams = PATH_PARAMS, tight_params: BakeParams = TIGHT_PARAMS,
              use_cache: bool = True, tight: bool = True) -> "SceneNavigation":
        """Bake (or load from the cache) both navmeshes. tight=False defers the tight one, the
        slower bake, to the first use of `tight_mesh` (path planning alone does not need it)."""
        path_mesh = bake_navmesh(scene, path_params, use_cache)
        tight_mesh = bake_navmesh(scene, tight_params, use_cache) if tight else None
        return cls(scene, path_mesh, tight_mesh, tight_params, use_cache)

    @property
    def tight_mesh(self) -> NavMesh:
        if self._tight_mesh is None:
            self._tight_mesh = bake_navmesh(self.scene, self._tight_params, self._use_cache)
        return self._tight_mesh

    @property
    def footprints(self):
        from core.navigation.footprints import ObjectFootprints
        if not hasattr(self, "_footprints"):
            self._footprints = ObjectFootprints(self.scene)
        return self._footprints

    @property
    def path_finder(self):
        from core.navigation.paths import PathFinder
        if not hasattr(self, "_path_finder"):
            self._path_finder = PathFinder(self.path_mesh)
        return self._path_finder
