"""Builds an object's SDF grid (value and gradient over its box plus a margin) and caches it.

Default backend: "igl" with sign="auto" (exact distance, generalized-winding-number sign).
Chosen by the numbers in docs/BENCHMARKS.md (section "SDF grids", benchmarks/bench_sdf.py),
measured against a brute-force exact reference on generated furniture and on open, holed,
non-manifold and partly flipped meshes, 4000 points each:
- igl agrees with the reference to float rounding (0.0 mm mean and max, no sign errors) on
  every mesh whose faces are consistently oriented, open and non-manifold ones included; a
  128^3 grid of procedural furniture (40-200 faces) took 1.0-2.0 s wall on two shared cores,
  inside the 5 s target. From 2000 faces on the grid takes the fast path of
  core.geometry.sdf_backends ("Grids": exact coarse sub-grid, an upper bound for nodes
  beyond the 0.5 m band, sign by connected components on closed surfaces), with the same
  numbers as one query per node wherever the distance is within 0.5 m plus a cell diagonal
  (measured difference 0, value and gradient) and at most 4.1 mm over beyond it. In one run:
  a sofa subdivided to 24,576 faces 2.3 s (per node: 2.6 s), to 98,304 faces 3.7 s (4.8 s);
  an icosphere of 20,480 faces 10.7 s (20.6 s), still over the target: next to a smooth,
  finely tessellated surface each exact libigl query costs 10-20 us (grids are cached);
- mesh_to_sdf's "sample" method (the one that needs no OpenGL context) had 0.2-5 mm mean and
  up to 0.27 m maximum error on closed furniture, 5-10 % sign errors on armchairs, sofas and
  beds, 1-2.4 m errors on open and non-manifold meshes (its vote of the nearest samples' normals is fooled by the
  faces hidden where parts overlap: no sign error on one box, 7 % on two overlapping), and took
  15 s for one 128^3 grid; "scan" needs EGL or OSMesa (it runs here on Mesa's EGL) and took
  11 s for a 64^3 grid.
Trilinear sampling of the default 128^3 grid adds 0.1-0.35 mm mean error (under 1 % of the
node spacing) and at most about half a node spacing, except where the winding number's 1/2
level crosses free space (the mouths of open parts): the field jumps there and interpolation
smears the jump over one cell. Neither backend can recover the inside of a mesh whose faces
are flipped at random (igl: 21 % sign errors on such an armchair, mesh_to_sdf: 39 %).
So mesh_to_sdf stays available as the seed's behaviour and igl is what everything uses.

Cache: `cache_dir()/"sdf"/<name>-<key>.npz`, the key hashing the mesh's vertices and
triangles and every parameter that changes the result, so an edited object or a changed
parameter never reads a stale grid.
"""
from __future__ import annotations

import hashlib
import json
import re
from pathlib import Path

import numpy as np
import trimesh

from core.errors import InputError
from core.geometry.mesh_checks import mesh_arrays
from core.geometry.sdf_backends import BACKENDS, GRID_ALGORITHM, signed_distance_grid
from core.geometry.sdf_grid import FORMAT_VERSION, SDFGrid
from core.paths import cache_dir

DEFAULT_BACKEND = "igl"
DEFAULT_RESOLUTION = 128
# Half a metre matches the +-0.5 m clip of the interaction observation: within the margin every
# value that survives clipping is computed, beyond it the outside extension is exact after clipping.
DEFAULT_MARGIN = 0.5


def _object_name(mesh: trimesh.Trimesh, name: str | None) -> str:
    if name:
        return name
    metadata = getattr(mesh, "metadata", None) or {}
    return str(metadata.get("name") or "mesh")


def _check_parameters(name: str, resolution, margin, backend) -> None:
    if backend not in BACKENDS:
        raise InputError(f"object '{name}': unknown SDF backend '{backend}' (use one of {BACKENDS})")
    if not isinstance(resolution, (int, np.integer)) or resolution < 2:
        raise InputError(f"object '{name}': SDF resolution must be an integer >= 2, got {resolution!r}")
    if not np.isfinite(margin) or margin <= 0:
        raise InputError(f"object '{name}': SDF margin must be a positive number of metres, got {margin!r}")


def compute_sdf_grid(mesh: trimesh.Trimesh, resolution: int = DEFAULT_RESOLUTION, margin: float = DEFAULT_MARGIN,
                     backend: str = DEFAULT_BACKEND, include_floor: bool = True, name: str | None = None,
                     progress: bool = True, **backend_options) -> SDFGrid:
    """Signed distance and gradient of `mesh` (world frame, Z up, floor at z = 0) on a
    resolution^3 grid over its bounding box grown by `margin` on every side.

    `backend_options` go to core.geometry.sdf_backends.signed_distance_grid (e.g. sign= or
    exact_band= for igl, surface_point_method= or sample_point_count= for mesh_to_sdf).
    """
    name = _object_name(mesh, name)
    _check_parameters(name, resolution, margin, backend)
    vertices, _ = mesh_arrays(mesh, name)
    box_min = vertices.min(axis=0) - margin
    box_max = vertices.max(axis=0) + margin
    values, gradients = signed_distance_grid(mesh, box_min, box_max, int(resolution), backend=backend,
                                             include_floor=include_floor, name=name, progress=progress,
                                             **backend_options)
    r = int(resolution)
    return SDFGrid(values=values.reshape(r, r, r), gradients=gradients.reshape(r, r, r, 3),
                   box_min=box_min, box_max=box_max, include_floor=include_floor, backend=backend, name=name)


def sdf_cache_key(mesh: trimesh.Trimesh, name: str, **parameters) -> str:
    vertices, faces = mesh_arrays(mesh, name)
    digest = hashlib.sha256()
    digest.update(vertices.tobytes())
    digest.update(faces.tobytes())
    digest.update(json.dumps({"format": FORMAT_VERSION, "algorithm": GRID_ALGORITHM, **parameters}, sort_keys=True, default=str).encode())
    return digest.hexdigest()[:20]


def sdf_cache_path(mesh: trimesh.Trimesh, name: str, **parameters) -> Path:
    safe = re.sub(r"[^A-Za-z0-9_.-]+", "_", name)[:60] or "mesh"
    return cache_dir() / "sdf" / f"{safe}-{sdf_cache_key(mesh, name, **parameters)}.npz"


def cached_sdf_grid(mesh: trimesh.Trimesh, resolution: int = DEFAULT_RESOLUTION, margin: float = DEFAULT_MARGIN,
                    backend: str = DEFAULT_BACKEND, include_floor: bool = True, name: str | None = None,
                    progress: bool = True, **backend_options) -> SDFGrid:
    """compute_sdf_grid, read from the disk cache when the same mesh and parameters were done before."""
    name = _object_name(mesh, name)
    _check_parameters(name, resolution, margin, backend)
    path = sdf_cache_path(mesh, name, resolution=int(resolution), margin=float(margin), backend=backend,
                          include_floor=bool(include_floor), **backend_options)
    if path.exists():
        try:
            return SDFGrid.load(path)
        except InputError:
            path.unlink(missing_ok=True)  # a damaged cache entry is rebuilt, not reported
    grid = compute_sdf_grid(mesh, resolution, margin, backend, include_floor, name, progress, **backend_options)
    grid.save(path)
    return grid


def object_sdf_grid(obj, **options) -> SDFGrid:
    """The cached SDF grid of a core.scene.model.SceneObject, named after it."""
    return cached_sdf_grid(obj.mesh, name=obj.name, **options)
