"""The exact signed distance used to judge the backends: brute force in numpy, sharing no code
with either backend, slow (every point against every triangle) and only for checking.

- distance: the minimum over all triangles of the exact point-triangle distance (the
  distance to the plane where the point projects inside the triangle, else to the nearest
  of its three edges; degenerate triangles count by their edges);
- sign: the exact generalized winding number, the sum of the triangles' signed solid angles
  over 4 pi (Van Oosterom and Strackee's formula); inside where it exceeds 1/2. For a closed,
  consistently oriented mesh it is 1 inside and 0 outside; for open, self-intersecting or
  non-manifold meshes it is the accepted robust definition of inside (Jacobson et al. 2013);
- floor (optional): the half-space z < 0 joins the obstacle, as in the grids: min(d, z).
"""
from __future__ import annotations

import numpy as np
import trimesh

from core.geometry.mesh_checks import mesh_arrays

_PAIRS_PER_CHUNK = 2_000_000  # point-triangle pairs held in memory at once


def _dot(a, b):
    return np.einsum("...k,...k->...", a, b)


def _segment_distance(p, a, b):
    ab = b - a
    t = np.clip(_dot(p - a, ab) / np.maximum(_dot(ab, ab), 1e-300), 0.0, 1.0)
    return np.linalg.norm(p - (a + t[..., None] * ab), axis=-1)


def _point_triangle_distance(p, a, b, c):
    """p: (P, 1, 3); a, b, c: (1, F, 3). Returns (P, F) exact distances."""
    normal = np.cross(b - a, c - a)
    length = np.linalg.norm(normal, axis=-1)
    proper = length > 1e-14
    n = normal / np.where(proper, length, 1.0)[..., None]
    height = _dot(p - a, n)
    foot = p - height[..., None] * n
    inside = proper & (_dot(np.cross(b - a, foot - a), n) >= 0) & (_dot(np.cross(c - b, foot - b), n) >= 0) \
        & (_dot(np.cross(a - c, foot - c), n) >= 0)
    edges = np.minimum(np.minimum(_segment_distance(p, a, b), _segment_distance(p, b, c)), _segment_distance(p, c, a))
    return np.where(inside, np.abs(height), edges)


def _winding_number(p, a, b, c):
    """Sum over triangles of the signed solid angle / 4 pi; p: (P, 1, 3) -> (P,)."""
    ra, rb, rc = a - p, b - p, c - p
    la, lb, lc = (np.linalg.norm(r, axis=-1) for r in (ra, rb, rc))
    numerator = _dot(ra, np.cross(rb, rc))
    denominator = la * lb * lc + _dot(ra, rb) * lc + _dot(rb, rc) * la + _dot(rc, ra) * lb
    return (2.0 * np.arctan2(numerator, denominator)).sum(axis=-1) / (4.0 * np.pi)


def reference_distance_and_winding(mesh: trimesh.Trimesh, points, name: str = "mesh"):
    """Exact unsigned distance (N,) and generalized winding number (N,) at `points` (N, 3)."""
    vertices, faces = mesh_arrays(mesh, name)
    points = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    a, b, c = (vertices[faces[:, i]][None] for i in range(3))
    step = max(1, _PAIRS_PER_CHUNK // len(faces))
    distance = np.empty(len(points))
    winding = np.empty(len(points))
    for start in range(0, len(points), step):
        p = points[start:start + step, None, :]
        distance[start:start + step] = _point_triangle_distance(p, a, b, c).min(axis=1)
        winding[start:start + step] = _winding_number(p, a, b, c)
    return distance, winding


def reference_signed_distance(mesh: trimesh.Trimesh, points, include_floor: bool = False,
                              name: str = "mesh") -> np.ndarray:
    """Exact signed distance (N,) at `points`, negative where the winding number exceeds 1/2."""
    distance, winding = reference_distance_and_winding(mesh, points, name)
    values = np.where(winding > 0.5, -distance, distance)
    if include_floor:
        values = np.minimum(values, np.asarray(points, dtype=np.float64).reshape(-1, 3)[:, 2])
    return values
