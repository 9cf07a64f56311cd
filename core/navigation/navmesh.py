"""A baked navigation mesh in world coordinates and the 2D queries everything else needs:
which triangle a point is in, the nearest point on the mesh, connected islands."""
from __future__ import annotations

from functools import cached_property
from typing import Optional

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

# Points within this distance (m) of a triangle edge count as inside: shared edges between
# neighbouring triangles must not leave cracks, and Recast vertices sit on a float grid.
INSIDE_TOLERANCE = 1e-6


class NavMesh:
    """Triangles (M, 3) over vertices (N, 3), Z up, metres, baked for one agent radius."""

    def __init__(self, vertices: np.ndarray, triangles: np.ndarray, agent_radius: float, params: Optional[dict] = None):
        self.vertices = np.ascontiguousarray(vertices, dtype=np.float64).reshape(-1, 3)
        self.triangles = np.ascontiguousarray(triangles, dtype=np.int64).reshape(-1, 3)
        self.agent_radius = float(agent_radius)
        self.params = dict(params or {})

    def __repr__(self) -> str:
        return (f"NavMesh({len(self.triangles)} triangles, {self.n_components} islands, "
                f"radius {self.agent_radius} m, area {self.area:.2f} m²)")

    # --- basic geometry -------------------------------------------------------------------
    @cached_property
    def corners_xy(self) -> np.ndarray:
        """(M, 3, 2) triangle corners in XY, counter-clockwise seen from above."""
        corners = self.vertices[self.triangles][:, :, :2].copy()
        clockwise = _signed_area(corners) < 0
        corners[clockwise] = corners[clockwise][:, ::-1]
        return corners

    @cached_property
    def triangle_areas(self) -> np.ndarray:
        return np.abs(_signed_area(self.vertices[self.triangles][:, :, :2]))

    @property
    def area(self) -> float:
        return float(self.triangle_areas.sum())

    @cached_property
    def bounds_xy(self) -> np.ndarray:
        """[[xmin, ymin], [xmax, ymax]] of the mesh."""
        if len(self.triangles) == 0:
            return np.zeros((2, 2))
        used = self.vertices[np.unique(self.triangles)][:, :2]
        return np.array([used.min(axis=0), used.max(axis=0)])

    # --- islands --------------------------------------------------------------------------
    @cached_property
    def components(self) -> np.ndarray:
        """(M,) island label of each triangle; triangles are joined only across a shared edge,
        as pynavmesh's path search joins them."""
        m = len(self.triangles)
        if m == 0:
            return np.zeros(0, dtype=np.int64)
        edges = np.sort(self.triangles[:, [[0, 1], [1, 2], [2, 0]]].reshape(-1, 2), axis=1)
        owner = np.repeat(np.arange(m), 3)
        _, edge_id = np.unique(edges, axis=0, return_inverse=True)
        edge_id = edge_id.ravel()
        order = np.argsort(edge_id, kind="stable")
        same = edge_id[order][1:] == edge_id[order][:-1]
        a, b = owner[order][:-1][same], owner[order][1:][same]
        graph = coo_matrix((np.ones(len(a)), (a, b)), shape=(m, m))
        _, labels = connected_components(graph, directed=False)
        return labels.astype(np.int64)

    @property
    def n_components(self) -> int:
        return int(self.components.max()) + 1 if len(self.components) else 0

    def component_areas(self) -> np.ndarray:
        return np.bincount(self.components, weights=self.triangle_areas, minlength=self.n_components)

    def subset(self, keep: np.ndarray) -> "NavMesh":
        """A mesh of the triangles where `keep` is true, with unused vertices dropped."""
        triangles = self.triangles[np.asarray(keep, dtype=bool)]
        used, remap = np.unique(triangles, return_inverse=True)
        return NavMesh(self.vertices[used], remap.reshape(-1, 3), self.agent_radius, self.params)

    # --- point queries --------------------------------------------------------------------
    @cached_property
    def _lines(self) -> np.ndarray:
        return _edge_lines(self.corners_xy)

    @cached_property
    def _bins(self) -> tuple[np.ndarray, np.ndarray, float, np.ndarray]:
        """A uniform grid over the mesh; each bin lists the triangles whose box overlaps it,
        so a point is tested exactly against a handful of candidates instead of all."""
        bin_size = 0.25
        lo = self.bounds_xy[0] - 1e-3
        shape = np.maximum(np.ceil((self.bounds_xy[1] + 1e-3 - lo) / bin_size).astype(int), 1)
        tri_lo = np.floor((self.corners_xy.min(axis=1) - INSIDE_TOLERANCE - lo) / bin_size).astype(int)
        tri_hi = np.floor((self.corners_xy.max(axis=1) + INSIDE_TOLERANCE - lo) / bin_size).astype(int)
        tri_lo, tri_hi = np.clip(tri_lo, 0, shape - 1), np.clip(tri_hi, 0, shape - 1)
        members: list[list[int]] = [[] for _ in range(int(shape[0] * shape[1]))]
        for t, (l, h) in enumerate(zip(tri_lo, tri_hi)):
            for i in range(l[0], h[0] + 1):
                for j in range(l[1], h[1] + 1):
                    members[i * shape[1] + j].append(t)
        width = max(1, max(len(m) for m in members))
        table = np.full((len(members), width), -1, dtype=np.int64)
        for k, m in enumerate(members):
            table[k, :len(m)] = m
        return table, lo, bin_size, shape

    def locate(self, points_xy: np.ndarray) -> np.ndarray:
        """(P,) index of a triangle containing each XY point (edges included), -1 if none.

        Exact point-in-triangle tests (edge functions), not a raster."""
        points = np.asarray(points_xy, dtype=np.float64).reshape(-1, 2)
        result = np.full(len(points), -1, dtype=np.int64)
        if len(self.triangles) == 0 or len(points) == 0:
            return result
        table, lo, bin_size, shape = self._bins
        cell = np.floor((points - lo) / bin_size).astype(np.int64)
        valid = np.all((cell >= 0) & (cell < shape), axis=1)
        idx = np.nonzero(valid)[0]
        bins = cell[idx, 0] * shape[1] + cell[idx, 1]
        counts = (table >= 0).sum(axis=1)
        # One row per (point, candidate triangle) pair: bins hold 1 to ~10 triangles, so this
        # does far less work than padding every point to the fullest bin.
        n = counts[bins]
        point_of = np.repeat(idx, n)
        slot = np.arange(n.sum()) - np.repeat(np.cumsum(n) - n, n)
        candidate = table[np.repeat(bins, n), slot]
        coef = self._lines[candidate]  # (Q, 3, 3)
        px, py = points[point_of, 0:1], points[point_of, 1:2]
        inside = np.all(coef[..., 0] * px + coef[..., 1] * py + coef[..., 2] >= 0, axis=1)
        result[point_of[inside]] = candidate[inside]
        return result

    def contains(self, points_xy: np.ndarray) -> np.ndarray:
        return self.locate(points_xy) >= 0

    def closest_points(self, points_xy: np.ndarray, triangle_mask: Optional[np.ndarray] = None) -> tuple[np.ndarray, np.ndarray]:
        """Nearest point on the mesh (restricted to triangles where `triangle_mask` is true)
        for each XY point: returns (points (P, 2), triangle index (P,)).

        The returned point is pulled 1 mm towards its triangle's centre so that it lies
        strictly inside, where every later point-in-triangle test agrees it is on the mesh."""
        points = np.asarray(points_xy, dtype=np.float64).reshape(-1, 2)
        corners = self.corners_xy
        candidates = np.arange(len(corners)) if triangle_mask is None else np.nonzero(triangle_mask)[0]
        if len(candidates) == 0:
            raise ValueError("no triangles to project onto")
        corners = corners[candidates]
        best = np.empty((len(points), 2))
        best_tri = np.empty(len(points), dtype=np.int64)
        for p, point in enumerate(points):
            nearest = _closest_on_triangles(point, corners)  # (M, 2)
            k = int(np.argmin(np.sum((nearest - point) ** 2, axis=1)))
            centre = corners[k].mean(axis=0)
            to_centre = centre - nearest[k]
            step = min(1e-3, 0.5 * float(np.linalg.norm(to_centre)))
            norm = np.linalg.norm(to_centre)
            best[p] = nearest[k] + (to_centre / norm * step if norm > 0 else 0.0)
            best_tri[p] = candidates[k]
        return best, best_tri

    def height_at(self, triangle_index: np.ndarray, points_xy: np.ndarray) -> np.ndarray:
        """Z of the mesh surface at XY points inside the given triangles (barycentric)."""
        points = np.asarray(points_xy, dtype=np.float64).reshape(-1, 2)
        tri = self.vertices[self.triangles[np.asarray(triangle_index).reshape(-1)]]  # (P, 3, 3)
        a, b, c = tri[:, 0, :2], tri[:, 1, :2], tri[:, 2, :2]
        v0, v1, v2 = b - a, c - a, points - a
        den = v0[:, 0] * v1[:, 1] - v1[:, 0] * v0[:, 1]
        den = np.where(np.abs(den) < 1e-15, 1.0, den)
        wb = (v2[:, 0] * v1[:, 1] - v1[:, 0] * v2[:, 1]) / den
        wc = (v0[:, 0] * v2[:, 1] - v2[:, 0] * v0[:, 1]) / den
        return (1 - wb - wc) * tri[:, 0, 2] + wb * tri[:, 1, 2] + wc * tri[:, 2, 2]

    def sample_points(self, n: int, rng: np.random.Generator, triangle_mask: Optional[np.ndarray] = None) -> tuple[np.ndarray, np.ndarray]:
        """n points uniformly by area over the (masked) mesh: (points (n, 3), triangle (n,))."""
        weights = self.triangle_areas if triangle_mask is None else self.triangle_areas * triangle_mask
        tri = rng.choice(len(weights), size=n, p=weights / weights.sum())
        u, v = rng.random(n), rng.random(n)
        flip = u + v > 1
        u[flip], v[flip] = 1 - u[flip], 1 - v[flip]
        corners = self.vertices[self.triangles[tri]]
        points = corners[:, 0] + u[:, None] * (corners[:, 1] - corners[:, 0]) + v[:, None] * (corners[:, 2] - corners[:, 0])
        return points, tri


def _signed_area(corners: np.ndarray) -> np.ndarray:
    a, b, c = corners[..., 0, :], corners[..., 1, :], corners[..., 2, :]
    return 0.5 * ((b[..., 0] - a[..., 0]) * (c[..., 1] - a[..., 1]) - (c[..., 0] - a[..., 0]) * (b[..., 1] - a[..., 1]))


def _edge_lines(corners_ccw: np.ndarray) -> np.ndarray:
    """(M, 3, 3) each edge as a line (nx, ny, c): nx*x + ny*y + c >= 0 inside the triangle,
    with c already including INSIDE_TOLERANCE (scaled by the edge length, so it is metres)."""
    a, b = corners_ccw, np.roll(corners_ccw, -1, axis=1)
    edge = b - a
    nx, ny = -edge[..., 1], edge[..., 0]
    c = -(nx * a[..., 0] + ny * a[..., 1]) + INSIDE_TOLERANCE * np.hypot(nx, ny)
    return np.stack([nx, ny, c], axis=-1)


def _inside(points: np.ndarray, corners_ccw: np.ndarray, candidates: np.ndarray,
            lines: Optional[np.ndarray] = None) -> np.ndarray:
    """(P, K) whether point p lies in candidate triangle k (-1 candidates are never inside)."""
    if lines is None:
        lines = _edge_lines(corners_ccw)
    coef = lines[np.maximum(candidates, 0)]  # (P, K, 3, 3)
    value = coef[..., 0] * points[:, None, None, 0] + coef[..., 1] * points[:, None, None, 1] + coef[..., 2]
    return np.all(value >= 0, axis=-1) & (candidates >= 0)


def _closest_on_triangles(point: np.ndarray, corners: np.ndarray) -> np.ndarray:
    """(M, 2) closest point of each triangle (M, 3, 2) to one XY point."""
    inside = _inside(point[None], corners, np.arange(len(corners))[None])[0]
    best = np.where(inside[:, None], point[None], np.inf)
    best_d = np.where(inside, 0.0, np.inf)
    for i in range(3):
        a, b = corners[:, i], corners[:, (i + 1) % 3]
        ab = b - a
        t = np.clip(np.sum((point - a) * ab, axis=1) / np.maximum(np.sum(ab * ab, axis=1), 1e-18), 0, 1)
        q = a + t[:, None] * ab
        d = np.sum((q - point) ** 2, axis=1)
        better = d < best_d
        best[better], best_d[better] = q[better], d[better]
    return best
