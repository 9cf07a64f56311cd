"""Signed distance and its gradient from a triangle mesh at arbitrary points, by two backends.

Convention: negative inside, positive outside, metres; the gradient is the unit direction of
increasing signed distance: away from the nearest surface outside, towards it inside.

- "igl": libigl's exact point-to-triangle distance (AABB tree) with the sign taken from the
  generalized winding number: inside where it exceeds 1/2. The winding number is the robust
  inside test for what real furniture is: open, self-intersecting, non-manifold, made of
  overlapping parts. `sign="auto"` (default) takes the exact winding number for meshes of
  up to AUTO_EXACT_WINDING_FACES triangles (there it is also the faster one) and libigl's
  Barnes-Hut "fast winding number" above. Points outside the mesh's bounding box are outside
  by definition, without a winding number: for closed meshes that is exact, and it saves
  most of the sign work on a grid with a margin. The gradient is the direction from the
  closest surface point, exact wherever the closest point is unique.
- "mesh_to_sdf": the library the original method used. Its default "scan" method renders
  depth images and needs an OpenGL context (EGL or OSMesa, no display here); "sample"
  draws points on the surface instead and works anywhere. Distance is to the nearest
  *sample*, the sign is a vote of the normals of the 11 nearest samples, so it is
  approximate: its error grows with the sample spacing, and open or badly oriented
  meshes give sign errors.

With `include_floor` the half-space z < 0 is part of the obstacle, as in the original code:
the field is min(d_object, z), so points under the floor are inside.
"""
from __future__ import annotations

import os
from typing import Iterator

import numpy as np
import trimesh
from tqdm import tqdm

from core.errors import InputError
from core.geometry.mesh_checks import mesh_arrays

BACKENDS = ("igl", "mesh_to_sdf")
IGL_SIGNS = ("auto", "fast_winding_number", "winding_number")
# Measured (docs/BENCHMARKS.md): the exact winding number is faster than the fast one up to a few
# hundred triangles, procedural furniture has 40-200, scanned or modelled furniture thousands.
AUTO_EXACT_WINDING_FACES = 500
MESH_TO_SDF_METHODS = ("sample", "scan")
CHUNK = 1 << 17  # points per native call: small enough for progress and Ctrl-C, large enough to amortise


def _chunks(n: int, desc: str, progress: bool) -> Iterator[slice]:
    starts = range(0, n, CHUNK)
    for start in tqdm(starts, desc=desc, unit="chunk", leave=False, disable=not progress or n <= CHUNK):
        yield slice(start, min(start + CHUNK, n))


def _as_points(points, name: str) -> np.ndarray:
    p = np.ascontiguousarray(np.asarray(points, dtype=np.float64))
    if p.ndim != 2 or p.shape[1] != 3:
        raise InputError(f"object '{name}': query points must be (N, 3), got {p.shape}")
    if not np.isfinite(p).all():
        raise InputError(f"object '{name}': query points contain NaN or infinite values")
    return p


def _unit(v: np.ndarray) -> np.ndarray:
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    return v / np.maximum(n, 1e-12)


def _igl_distance(vertices, faces, points, sign: str, name: str, progress: bool):
    import igl
    if sign not in IGL_SIGNS:
        raise InputError(f"object '{name}': unknown igl sign method '{sign}' (use one of {IGL_SIGNS})")
    if sign == "auto":
        sign = "winding_number" if len(faces) <= AUTO_EXACT_WINDING_FACES else "fast_winding_number"
    sign_type = (igl.SIGNED_DISTANCE_TYPE_FAST_WINDING_NUMBER if sign == "fast_winding_number"
                 else igl.SIGNED_DISTANCE_TYPE_WINDING_NUMBER)
    values = np.empty(len(points))
    gradients = np.empty((len(points), 3))
    face_normals = _unit(np.cross(vertices[faces[:, 1]] - vertices[faces[:, 0]],
                                  vertices[faces[:, 2]] - vertices[faces[:, 0]]))
    used = np.unique(faces)
    lo, hi = vertices[used].min(axis=0) - 1e-9, vertices[used].max(axis=0) + 1e-9
    for part in _chunks(len(points), f"SDF of {name} (igl)", progress):
        p = points[part]
        in_box = np.all((p >= lo) & (p <= hi), axis=1)
        s = np.ones(len(p))
        closest_face = np.empty(len(p), dtype=np.int64)
        closest = np.empty((len(p), 3))
        for mask, kind in ((in_box, sign_type), (~in_box, igl.SIGNED_DISTANCE_TYPE_UNSIGNED)):
            if mask.any():
                s[mask], closest_face[mask], closest[mask], _ = igl.signed_distance(
                    np.ascontiguousarray(p[mask]), vertices, faces, sign_type=kind)
        offset = p - closest
        length = np.linalg.norm(offset, axis=1)
        # On the surface itself the offset vanishes; the face normal is the limit from outside.
        direction = np.where((length > 1e-9)[:, None], offset / np.maximum(length, 1e-12)[:, None],
                             face_normals[closest_face])
        inside = s < 0
        # Only the sign of s is used: with the fast winding number libigl returns
        # (1 - 2 w) * distance, a smoothed magnitude that shrinks wherever w is not exactly 0
        # or 1 (0.1 % too small next to a closed box, five times too small inside an open one).
        values[part] = np.where(inside, -length, length)
        gradients[part] = np.where(inside[:, None], -direction, direction)
    return values, gradients


def _ensure_headless_opengl() -> None:
    # pyrender picks its OpenGL platform when first imported; without a display, EGL (Mesa's
    # software renderer where no GPU driver exists) is the one that can work.
    if "PYOPENGL_PLATFORM" not in os.environ and not os.environ.get("DISPLAY"):
        os.environ["PYOPENGL_PLATFORM"] = "egl"


def _mesh_to_sdf_distance(vertices, faces, points, name: str, progress: bool, surface_point_method: str,
                          sample_point_count: int, scan_count: int, scan_resolution: int, seed: int):
    if surface_point_method not in MESH_TO_SDF_METHODS:
        raise InputError(f"object '{name}': unknown mesh_to_sdf surface_point_method "
                         f"'{surface_point_method}' (use one of {MESH_TO_SDF_METHODS})")
    _ensure_headless_opengl()
    from mesh_to_sdf.surface_point_cloud import SurfacePointCloud, create_from_scans
    # The scanner's cameras look at the origin, so work in a frame centred on the object.
    centre = 0.5 * (vertices.min(axis=0) + vertices.max(axis=0))
    mesh = trimesh.Trimesh(vertices - centre, faces, process=False)
    if surface_point_method == "scan":
        radius = float(np.linalg.norm(mesh.vertices, axis=1).max()) * 1.1
        try:
            cloud = create_from_scans(mesh, bounding_radius=radius, scan_count=scan_count,
                                      scan_resolution=scan_resolution, calculate_normals=True)
        except Exception as error:  # pyglet/EGL raise many unrelated types when no context can be made
            raise InputError(f"object '{name}': mesh_to_sdf's 'scan' method needs an OpenGL context "
                             f"(EGL or OSMesa) and none could be created ({type(error).__name__}: {error}); "
                             f"use surface_point_method='sample' or the 'igl' backend") from error
    else:
        # Sampled here rather than by the library so that the result is deterministic.
        samples, sample_faces = trimesh.sample.sample_surface(mesh, sample_point_count, seed=seed)
        cloud = SurfacePointCloud(mesh, points=samples, normals=mesh.face_normals[sample_faces])
    values = np.empty(len(points))
    gradients = np.empty((len(points), 3))
    local = points - centre
    for part in _chunks(len(points), f"SDF of {name} (mesh_to_sdf)", progress):
        d, g = cloud.get_sdf(local[part], use_depth_buffer=False, sample_count=11, return_gradients=True)
        values[part] = d
        gradients[part] = g
    return values, np.nan_to_num(gradients)


def signed_distance(mesh: trimesh.Trimesh, points, backend: str = "igl", include_floor: bool = True,
                    name: str | None = None, progress: bool = False, sign: str = "auto",
                    surface_point_method: str = "sample", sample_point_count: int = 500_000,
                    scan_count: int = 100, scan_resolution: int = 400, seed: int = 0):
    """Signed distance (N,) and unit gradient (N, 3) of `mesh` (world frame) at `points` (N, 3).

    `sign` applies to "igl"; `surface_point_method`, `sample_point_count`, `scan_count`,
    `scan_resolution` and `seed` to "mesh_to_sdf". Raises InputError naming the object for an
    unusable mesh or unknown option.
    """
    name = name or (mesh.metadata.get("name") if isinstance(mesh, trimesh.Trimesh) else None) or "mesh"
    if backend not in BACKENDS:
        raise InputError(f"object '{name}': unknown SDF backend '{backend}' (use one of {BACKENDS})")
    vertices, faces = mesh_arrays(mesh, name)
    points = _as_points(points, name)
    if backend == "igl":
        values, gradients = _igl_distance(vertices, faces, points, sign, name, progress)
    else:
        values, gradients = _mesh_to_sdf_distance(vertices, faces, points, name, progress, surface_point_method,
                                                  sample_point_count, scan_count, scan_resolution, seed)
    if include_floor:
        floor_nearer = points[:, 2] < values
        values = np.where(floor_nearer, points[:, 2], values)
        gradients[floor_nearer] = (0.0, 0.0, 1.0)
    return values, gradients
