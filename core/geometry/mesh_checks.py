"""Checks a mesh before any distance is computed from it, so that a bad object fails with a
message that names it instead of a crash (or silent NaNs) deep inside a native library."""
from __future__ import annotations

import numpy as np
import trimesh

from core.errors import InputError


def mesh_arrays(mesh: trimesh.Trimesh, name: str) -> tuple[np.ndarray, np.ndarray]:
    """Vertices (float64, C order) and triangles (int64) of `mesh`, after checks.

    Open, non-manifold, self-intersecting and partly degenerate meshes are accepted: the
    winding-number sign is meant for them. What cannot give a distance field is refused:
    no triangles, non-finite vertices, indices out of range, or zero total area.
    """
    if not isinstance(mesh, trimesh.Trimesh):
        raise InputError(f"object '{name}': expected a triangle mesh, got {type(mesh).__name__}")
    vertices = np.ascontiguousarray(np.asarray(mesh.vertices, dtype=np.float64))
    faces = np.ascontiguousarray(np.asarray(mesh.faces, dtype=np.int64))
    if faces.size == 0 or vertices.size == 0:
        raise InputError(f"object '{name}': the mesh is empty (no triangles), so it has no distance field")
    if vertices.ndim != 2 or vertices.shape[1] != 3 or faces.ndim != 2 or faces.shape[1] != 3:
        raise InputError(f"object '{name}': expected (N, 3) vertices and (M, 3) triangles, "
                         f"got {vertices.shape} and {faces.shape}")
    bad = ~np.isfinite(vertices).all(axis=1)
    if bad.any():
        raise InputError(f"object '{name}': {int(bad.sum())} of {len(vertices)} vertices are NaN or "
                         f"infinite (first at index {int(np.flatnonzero(bad)[0])})")
    if faces.min() < 0 or faces.max() >= len(vertices):
        raise InputError(f"object '{name}': triangle indices out of range 0..{len(vertices) - 1} "
                         f"(found {int(faces.min())}..{int(faces.max())})")
    corners = vertices[faces]
    area = 0.5 * np.linalg.norm(np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0]), axis=1)
    if not np.any(area > 1e-12):
        raise InputError(f"object '{name}': all {len(faces)} triangles have zero area")
    return vertices, faces
