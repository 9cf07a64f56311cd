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

Grids (`signed_distance_grid`, what compute_sdf_grid uses). Profiled on 128^3 grids, the
cost is the unsigned distance, not the sign: libigl's exact query costs about 1 us per node
next to flat, finely split faces and 10-20 us in the far field of a smooth, finely
tessellated surface (an icosphere), where many triangles lie at nearly the same distance;
the winding number is a fraction of that and only asked inside the mesh's box. So for "igl":
1. exact distance and closest point at a coarse sub-grid (every COARSE_STRIDE-th node);
2. a lower bound of every node's distance from its coarse cell's corners (1-Lipschitz);
3. nodes whose bound exceeds EXACT_BAND (0.5 m, the observation's clip) plus one cell
   diagonal, all outside the mesh's box, take the nearest of the corners' closest surface
   points: an upper bound, within 2 |p - c| of the truth (c: the nearest corner), and above
   the band, so clipped at the band it is exact; every corner of a cell that holds a point
   within the band is exact, so trilinear sampling there is that of a fully exact grid;
4. every other node gets the same libigl query as `signed_distance` (same value, same
   gradient), unsigned;
5. sign: on a closed, consistently oriented surface (every directed edge matched by its
   reverse; several parts and self-intersections allowed) the winding number is an integer
   constant on each connected region off the surface, so the 6-connected components of
   nodes farther than one node spacing from the surface take one exact winding number each
   (none for those that leave the mesh's box: there it is 0); only the nodes nearer than a
   spacing ask libigl's winding number. Open, holed or non-manifold meshes ask it at every
   node inside the box, as `signed_distance` does.
"""
from __future__ import annotations

import os
import time
from typing import Iterator

import numpy as np
import trimesh
from tqdm import tqdm

from core.errors import InputError
from core.geometry.mesh_checks import mesh_arrays
from core.geometry.sdf_grid import grid_node_positions

BACKENDS = ("igl", "mesh_to_sdf")
IGL_SIGNS = ("auto", "fast_winding_number", "winding_number")
# Measured (docs/BENCHMARKS.md): the exact winding number is faster than the fast one up to a few
# hundred triangles, procedural furniture has 40-200, scanned or modelled furniture thousands.
AUTO_EXACT_WINDING_FACES = 500
MESH_TO_SDF_METHODS = ("sample", "scan")
CHUNK = 1 << 17  # points per native call: small enough for progress and Ctrl-C, large enough to amortise
# Grids: distances are exact up to EXACT_BAND (the +-0.5 m clip of the interaction observation);
# the coarse sub-grid that bounds the others takes every COARSE_STRIDE-th node.
EXACT_BAND = 0.5
COARSE_STRIDE = 4
# Below this many triangles libigl's per-node query is cheap (about 1 us) and the fast path's
# bookkeeping costs more than it saves (docs/BENCHMARKS.md, "SDF grids").
FAST_GRID_MIN_FACES = 2000
GRID_METHODS = ("auto", "fast", "per_node")
# Part of the SDF cache key: bump when the grid a given mesh and parameters give changes.
GRID_ALGORITHM = 2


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


def _check_igl_sign(sign: str, name: str) -> None:
    if sign not in IGL_SIGNS:
        raise InputError(f"object '{name}': unknown igl sign method '{sign}' (use one of {IGL_SIGNS})")


def _igl_sign_type(sign: str, face_count: int):
    import igl
    if sign == "auto":
        sign = "winding_number" if face_count <= AUTO_EXACT_WINDING_FACES else "fast_winding_number"
    return (igl.SIGNED_DISTANCE_TYPE_FAST_WINDING_NUMBER if sign == "fast_winding_number"
            else igl.SIGNED_DISTANCE_TYPE_WINDING_NUMBER)


def _face_normals(vertices, faces):
    return _unit(np.cross(vertices[faces[:, 1]] - vertices[faces[:, 0]], vertices[faces[:, 2]] - vertices[faces[:, 0]]))


def _used_box(vertices, faces):
    """The box of the vertices that triangles use, grown by 1e-9 m: outside it is outside."""
    used = np.unique(faces)
    return vertices[used].min(axis=0) - 1e-9, vertices[used].max(axis=0) + 1e-9


def _from_closest(p, closest, closest_face, inside, face_normals):
    """Signed value and unit gradient from the exact closest surface points."""
    offset = p - closest
    length = np.sqrt(np.einsum("ij,ij->i", offset, offset))
    direction = offset / np.maximum(length, 1e-12)[:, None]
    # On the surface itself the offset vanishes; the face normal is the limit from outside.
    on_surface = np.flatnonzero(length <= 1e-9)
    direction[on_surface] = face_normals[closest_face[on_surface]]
    sign = np.where(inside, -1.0, 1.0)
    return sign * length, direction * sign[:, None]


def _igl_distance(vertices, faces, points, sign: str, name: str, progress: bool):
    import igl
    _check_igl_sign(sign, name)
    sign_type = _igl_sign_type(sign, len(faces))
    values = np.empty(len(points))
    gradients = np.empty((len(points), 3))
    face_normals = _face_normals(vertices, faces)
    lo, hi = _used_box(vertices, faces)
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
        # Only the sign of s is used: with the fast winding number libigl returns
        # (1 - 2 w) * distance, a smoothed magnitude that shrinks wherever w is not exactly 0
        # or 1 (0.1 % too small next to a closed box, five times too small inside an open one).
        values[part], gradients[part] = _from_closest(p, closest, closest_face, s < 0, face_normals)
    return values, gradients


# ---------------------------------------------------------------------------------------- grids
def closed_surface(faces: np.ndarray) -> bool:
    """True when every directed edge is matched by the reverse edge, counted with multiplicity
    (zero-length edges ignored): the triangles then form a closed, consistently oriented
    surface, possibly self-intersecting or made of several parts, and the winding number is
    an integer, constant on each connected region of space off the surface."""
    edges = np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])
    edges = edges[edges[:, 0] != edges[:, 1]]
    n = np.int64(faces.max()) + 1
    return bool(np.array_equal(np.sort(edges[:, 0] * n + edges[:, 1]), np.sort(edges[:, 1] * n + edges[:, 0])))


# Seconds per step of the last igl grid and its node counts (for benchmarks/bench_sdf.py).
LAST_GRID_TIMINGS: dict = {}


class _Clock:
    def __init__(self):
        self.laps, self._last = {}, time.perf_counter()

    def lap(self, step: str) -> None:
        now = time.perf_counter()
        self.laps[step], self._last = now - self._last, now


def _coarse_indices(resolution: int, stride: int) -> np.ndarray:
    index = np.arange(0, resolution, stride)
    return index if index[-1] == resolution - 1 else np.append(index, resolution - 1)


def _cell_corners(resolution: int, coarse: np.ndarray):
    """For every fine index along an axis, the coarse positions (into `coarse`) of its cell's two ends."""
    low = np.clip(np.searchsorted(coarse, np.arange(resolution), side="right") - 1, 0, len(coarse) - 2)
    return low, low + 1


def _igl_grid(vertices, faces, box_min, box_max, resolution: int, sign: str, name: str, progress: bool,
              exact_band: float):
    """Values and gradients of the igl backend on the grid's nodes, (R^3,) and (R^3, 3), C order.

    Exact (the same numbers as `_igl_distance` at every node) wherever the distance is at most
    `exact_band`; beyond it an upper bound, see `signed_distance_grid`.
    """
    import igl
    from scipy import ndimage
    _check_igl_sign(sign, name)
    sign_type = _igl_sign_type(sign, len(faces))
    r = int(resolution)
    clock = _Clock()
    axes = [np.linspace(box_min[a], box_max[a], r) for a in range(3)]
    spacing = (np.asarray(box_max, float) - np.asarray(box_min, float)) / (r - 1)
    points = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    face_normals = _face_normals(vertices, faces)
    lo, hi = _used_box(vertices, faces)
    in_box = np.all((points >= lo) & (points <= hi), axis=1)

    clock.lap("nodes")
    # 1. Exact distance and closest point on a coarse sub-grid (every COARSE_STRIDE-th node).
    coarse = _coarse_indices(r, COARSE_STRIDE)
    cgrid = np.ix_(coarse, coarse, coarse)
    coarse_points = points.reshape(r, r, r, 3)[cgrid].reshape(-1, 3)
    c_dist, _, c_closest, _ = igl.signed_distance(np.ascontiguousarray(coarse_points), vertices, faces,
                                                  sign_type=igl.SIGNED_DISTANCE_TYPE_UNSIGNED)
    nc = len(coarse)
    c_dist = c_dist.reshape(nc, nc, nc)
    c_closest = c_closest.reshape(nc, nc, nc, 3)

    clock.lap("coarse distance")
    # 2. A lower bound of every node's distance from its coarse cell's corners (1-Lipschitz):
    #    d(p) >= d(c) - |p - c|. Nodes whose bound exceeds the band need no exact query.
    ends = [_cell_corners(r, coarse) for _ in range(3)]
    fine = np.arange(r)
    lower = np.full((r, r, r), -np.inf)
    for corner in np.ndindex(2, 2, 2):
        j = [ends[a][corner[a]] for a in range(3)]
        offsets = [((fine - coarse[j[a]]) * spacing[a]) ** 2 for a in range(3)]
        gap = np.sqrt(offsets[0][:, None, None] + offsets[1][None, :, None] + offsets[2][None, None, :])
        np.maximum(lower, c_dist[np.ix_(j[0], j[1], j[2])] - gap, out=lower)
    lower = lower.reshape(-1)
    # one cell diagonal more: every corner of a cell that holds a point within the band is exact
    exact = in_box | (lower <= exact_band + float(np.linalg.norm(spacing)))

    clock.lap("lower bounds")
    values = np.empty(len(points))
    gradients = np.empty((len(points), 3))
    # 3. Far nodes (all outside the mesh's box, so outside): the nearest of the coarse cell's
    #    corners' closest surface points. Each is a surface point, so an upper bound, and for
    #    the corner c nearest to p: |p - x(c)| <= |p - c| + d(c) <= d(p) + 2 |p - c|.
    far = np.flatnonzero(~exact)
    if len(far):
        index = np.unravel_index(far, (r, r, r))
        p_far = points[far]
        flat_closest = c_closest.reshape(-1, 3)
        best = np.full(len(far), np.inf)
        best_corner = np.zeros(len(far), dtype=np.int64)
        for corner in np.ndindex(2, 2, 2):
            flat = (ends[0][corner[0]][index[0]] * nc + ends[1][corner[1]][index[1]]) * nc + ends[2][corner[2]][index[2]]
            offset = p_far - flat_closest[flat]
            d2 = np.einsum("ij,ij->i", offset, offset)
            nearer = d2 < best
            best = np.where(nearer, d2, best)
            best_corner = np.where(nearer, flat, best_corner)
        offset = p_far - flat_closest[best_corner]
        length = np.sqrt(np.einsum("ij,ij->i", offset, offset))
        values[far] = length
        gradients[far] = offset / np.maximum(length, 1e-12)[:, None]
    clock.lap("far field")
    # 4. Exact unsigned distance and closest point at every other node.
    near = np.flatnonzero(exact)
    distance = np.full(len(points), np.inf)
    closest = np.empty((len(near), 3))
    closest_face = np.empty(len(near), dtype=np.int64)
    for part in _chunks(len(near), f"SDF of {name} (igl)", progress):
        distance[near[part]], closest_face[part], closest[part], _ = igl.signed_distance(
            np.ascontiguousarray(points[near[part]]), vertices, faces, sign_type=igl.SIGNED_DISTANCE_TYPE_UNSIGNED)
    distance[far] = lower[far]  # beyond the band: only "more than the band" matters below

    clock.lap("exact distance")
    # 5. Sign, needed only inside the mesh's box (outside it is outside by definition).
    inside = np.zeros(len(points), dtype=bool)
    by_method = in_box.copy()
    if closed_surface(faces) and in_box.any():
        # The winding number is an integer, constant on connected regions off the surface. Two
        # neighbouring nodes farther than one node spacing from the surface see the segment
        # between them inside an empty ball, so 6-connected components of such nodes share it:
        # one exact winding number per component that stays inside the box, none for those
        # that reach outside it (there it is 0).
        free = (distance > float(spacing.max()) * (1 + 1e-9)).reshape(r, r, r)
        labels, count = ndimage.label(free)
        labels = labels.reshape(-1)
        outside_labels = np.unique(labels[(~in_box) & (labels > 0)])
        enclosed = np.setdiff1d(np.unique(labels[in_box & (labels > 0)]), outside_labels)
        if len(enclosed):
            # representative: the node of each component farthest from the surface
            members = np.flatnonzero(np.isin(labels, enclosed))
            order = np.lexsort((-distance[members], labels[members]))
            first = np.unique(labels[members[order]], return_index=True)[1]
            representatives = members[order[first]]
            winding = igl.winding_number(vertices, faces, np.ascontiguousarray(points[representatives]))
            component_inside = np.zeros(count + 1, dtype=bool)
            component_inside[labels[representatives]] = np.rint(winding) > 0.5
            inside = component_inside[labels]
        by_method = in_box & (labels == 0)
    clock.lap("sign by components")
    ask = np.flatnonzero(by_method)
    for part in _chunks(len(ask), f"SDF sign of {name} (igl)", progress):
        s, _, _, _ = igl.signed_distance(np.ascontiguousarray(points[ask[part]]), vertices, faces, sign_type=sign_type)
        inside[ask[part]] = s < 0
    clock.lap("sign by winding number")
    values[near], gradients[near] = _from_closest(points[near], closest, closest_face, inside[near], face_normals)
    clock.lap("values and gradients")
    LAST_GRID_TIMINGS.clear()
    LAST_GRID_TIMINGS.update(clock.laps, exact_nodes=len(near), far_nodes=len(far), sign_queries=len(ask))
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
        values, gradients = _apply_floor(points, values, gradients)
    return values, gradients


def _apply_floor(points, values, gradients):
    floor_nearer = points[:, 2] < values
    values = np.where(floor_nearer, points[:, 2], values)
    gradients[floor_nearer] = (0.0, 0.0, 1.0)
    return values, gradients


def signed_distance_grid(mesh: trimesh.Trimesh, box_min, box_max, resolution: int, backend: str = "igl",
                         include_floor: bool = True, name: str | None = None, progress: bool = False,
                         exact_band: float = EXACT_BAND, **options):
    """Signed distance (R^3,) and unit gradient (R^3, 3) at the nodes of a resolution^3 grid
    from `box_min` to `box_max` (C order: x slowest), as core.geometry.sdf_grid lays them out.

    With "igl" the nodes are not all queried one by one (see the module docstring):
    - every node whose distance is at most `exact_band` plus one cell diagonal has exactly the
      value and gradient `signed_distance` gives there, so trilinear sampling is the same as
      on a fully exact grid wherever the distance is at most `exact_band` (the 0.5 m clip);
    - a node farther than that and outside the mesh's box holds an upper bound d' of its
      distance d: its distance to the nearest of its coarse cell's corners' closest surface
      points, so d <= d' <= d + 2 |p - c| for the corner c nearest to it (|p - c| at most
      COARSE_STRIDE * sqrt(3) / 2 node spacings; in practice far less), and the direction
      away from that point: clipped at the band it is exact;
    - `exact_band=float("inf")` makes every node exact.
    `grid_method` (igl): "fast" is the above, "per_node" one libigl query per node (every
    node exact), "auto" (default) "fast" from FAST_GRID_MIN_FACES triangles on, below which
    the per-node queries are cheap enough that the bookkeeping does not pay.
    Other backends evaluate every node with `signed_distance`.
    """
    name = name or (mesh.metadata.get("name") if isinstance(mesh, trimesh.Trimesh) else None) or "mesh"
    if backend not in BACKENDS:
        raise InputError(f"object '{name}': unknown SDF backend '{backend}' (use one of {BACKENDS})")
    if not (exact_band >= 0):
        raise InputError(f"object '{name}': exact_band must be a non-negative number of metres, got {exact_band!r}")
    box_min, box_max = np.asarray(box_min, dtype=np.float64), np.asarray(box_max, dtype=np.float64)
    r = int(resolution)
    if backend != "igl":
        points = grid_node_positions(box_min, box_max, r).reshape(-1, 3)
        return signed_distance(mesh, points, backend=backend, include_floor=include_floor, name=name,
                               progress=progress, **options)
    unknown = set(options) - {"sign", "grid_method"}
    if unknown:
        raise InputError(f"object '{name}': unknown igl option(s) {sorted(unknown)}")
    method = options.get("grid_method", "auto")
    if method not in GRID_METHODS:
        raise InputError(f"object '{name}': unknown grid_method '{method}' (use one of {GRID_METHODS})")
    vertices, faces = mesh_arrays(mesh, name)
    sign = options.get("sign", "auto")
    if method == "per_node" or (method == "auto" and len(faces) < FAST_GRID_MIN_FACES):
        _check_igl_sign(sign, name)
        values, gradients = _igl_distance(vertices, faces, grid_node_positions(box_min, box_max, r).reshape(-1, 3),
                                          sign, name, progress)
    else:
        values, gradients = _igl_grid(vertices, faces, box_min, box_max, r, sign, name, progress, float(exact_band))
    if include_floor:
        axes = [np.linspace(box_min[a], box_max[a], r) for a in range(3)]
        z = np.broadcast_to(axes[2][None, None, :], (r, r, r)).reshape(-1)
        values, gradients = _apply_floor(np.stack([np.zeros_like(z), np.zeros_like(z), z], axis=1), values, gradients)
    return values, gradients
