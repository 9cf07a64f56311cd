"""Usable surfaces of a loaded object, found from its geometry: the seat of a chair or sofa,
the top of a mattress, a table top; and the object's front.

Generated furniture knows its surfaces; a loaded file does not, so they are estimated:
the largest group of upward horizontal faces at a height plausible for the category, minus
whatever lies above it (a backrest standing on the seat, arms), as an outline in world XY.
"""
from __future__ import annotations

from typing import Optional

import numpy as np
import shapely
import trimesh

from core.scene.model import Surface

# category -> (surface kind, lowest and highest plausible height in metres)
SURFACE_RULES = {
    "chair": ("seat", 0.25, 0.85), "stool": ("seat", 0.25, 0.90),
    "armchair": ("seat", 0.20, 0.70), "sofa": ("seat", 0.20, 0.70),
    "bed": ("mattress", 0.15, 0.95), "desk": ("table", 0.45, 1.20),
    "table": ("table", 0.30, 1.20),
}
MIN_AREA = {"seat": 0.04, "mattress": 0.5, "table": 0.1}  # m², smaller is not usable
HORIZONTAL_NZ = 0.99
LEVEL_TOLERANCE = 0.01     # faces within 1 cm of each other form one level
MAX_LEVELS = 6             # the largest levels tried; more only costs time


def estimate_surfaces(mesh: trimesh.Trimesh, category: str,
                      toward: Optional[np.ndarray] = None):
    """(surfaces, front) of `mesh` (Z up, floor at z = 0) as a `category` piece.

    `toward` (world XY, e.g. the middle of the room) decides the front where the shape does
    not: a stool or table has none of its own, a bed is approached from a long side.
    Returns ([], None) for categories without usable surfaces or when none is found.
    """
    rule = SURFACE_RULES.get(category)
    if rule is None or len(mesh.faces) == 0:
        return [], None
    kind, low, high = rule
    tri = np.asarray(mesh.vertices, dtype=np.float64)[np.asarray(mesh.faces)]
    normals = np.asarray(mesh.face_normals)
    areas = np.asarray(mesh.area_faces)
    best = None
    for height, faces in _levels(tri, normals, areas, low, high)[:MAX_LEVELS]:
        polygon = _visible_top(tri, height, faces)
        if polygon is not None and (best is None or polygon.area > best[1].area):
            best = (height, polygon)
    if best is None or best[1].area < MIN_AREA[kind]:
        return [], None
    height, polygon = best
    polygon = polygon.simplify(0.002)
    outline = np.asarray(polygon.exterior.coords)[:-1]
    centre = np.asarray(polygon.centroid.coords[0])
    front = _front(tri, areas, height, centre, kind, polygon, toward)
    surface_front = front
    if kind == "mattress":
        surface_front = _bed_side(front, centre, polygon, toward)
    return [Surface(kind=kind, polygon=outline, height=float(height),
                    front=surface_front)], front


def _levels(tri, normals, areas, low, high):
    """Groups of upward horizontal faces within LEVEL_TOLERANCE, largest first:
    [(height, face indices), ...]."""
    up = (normals[:, 2] > HORIZONTAL_NZ) & (areas > 0)
    z = tri[:, :, 2].mean(axis=1)
    candidates = np.flatnonzero(up & (z >= low) & (z <= high))
    order = candidates[np.argsort(z[candidates], kind="stable")]
    levels = []
    start = 0
    while start < len(order):
        base = z[order[start]]
        group = order[(z[order] >= base - 1e-9) & (z[order] <= base + LEVEL_TOLERANCE)]
        levels.append((float(areas[group].sum()), float(np.median(z[group])), group))
        start = int(np.searchsorted(z[order], base + LEVEL_TOLERANCE, side="right"))
    levels.sort(key=lambda item: -item[0])
    return [(height, group) for _, height, group in levels]


def _visible_top(tri, height, faces):
    """The part of a level that nothing covers (a frame top under its mattress is covered;
    a seat under its backrest partly), as its largest polygon."""
    # Close hairline cracks between the faces of parts that only touch (rounding after a
    # rotation), so that a sofa seat and its chaise stay one outline.
    top = _union_xy(tri[faces]).buffer(1e-5, join_style="mitre").buffer(
        -1e-5, join_style="mitre")
    above = tri[:, :, 2].mean(axis=1) > height + LEVEL_TOLERANCE
    if above.any():
        top = top.difference(_union_xy(tri[above]).buffer(1e-4))
    return _largest_polygon(top)


def _union_xy(triangles: np.ndarray):
    xy = triangles[:, :, :2]
    polygons = shapely.polygons(np.concatenate([xy, xy[:, :1]], axis=1))
    polygons = polygons[shapely.area(polygons) > 1e-10]
    return shapely.union_all(polygons) if len(polygons) else shapely.Polygon()


def _largest_polygon(shape):
    if shape.is_empty:
        return None
    parts = list(shape.geoms) if hasattr(shape, "geoms") else [shape]
    parts = [p for p in parts if p.geom_type == "Polygon"]
    return max(parts, key=lambda p: p.area) if parts else None


def _front(tri, areas, height, centre, kind, polygon, toward):
    """Away from what rises behind the surface (backrest, headboard); else toward `toward`."""
    z = tri[:, :, 2].mean(axis=1)
    high = z > height + 0.1
    if high.any() and areas[high].sum() > 0:
        mass = (tri[high][:, :, :2].mean(axis=1) * areas[high, None]).sum(0) / areas[high].sum()
        direction = centre - mass
        # a backrest pulls the mass behind the seat; balanced arms alone do not decide
        if np.linalg.norm(direction) > 0.05:
            return _axis_aligned(direction / np.linalg.norm(direction), polygon)
    if toward is not None:
        direction = np.asarray(toward, dtype=float)[:2] - centre
        if np.linalg.norm(direction) > 1e-6:
            return _axis_aligned(direction / np.linalg.norm(direction), polygon)
    return None


def _axis_aligned(direction: np.ndarray, polygon) -> np.ndarray:
    """Snap `direction` to the nearest edge normal of the surface's minimum rotated
    rectangle, so that a chair's front is square to its seat, not skewed by its arms."""
    rect = np.asarray(polygon.minimum_rotated_rectangle.exterior.coords)[:4]
    edges = np.diff(np.vstack([rect, rect[:1]]), axis=0)
    candidates = []
    for edge in edges[:2]:
        length = np.linalg.norm(edge)
        if length < 1e-9:
            continue
        normal = np.array([-edge[1], edge[0]]) / length
        candidates += [normal, -normal]
    if not candidates:
        return direction
    return max(candidates, key=lambda n: float(n @ direction))


def _bed_side(front, centre, polygon, toward):
    """A bed is lain on from a long side: the one facing `toward`; without it, the right
    side as seen from the foot end (or the first long side when the foot is unknown)."""
    rect = np.asarray(polygon.minimum_rotated_rectangle.exterior.coords)[:4]
    edges = np.diff(np.vstack([rect, rect[:1]]), axis=0)
    long_edge = max(edges[:2], key=lambda e: float(np.linalg.norm(e)))
    normal = np.array([-long_edge[1], long_edge[0]]) / np.linalg.norm(long_edge)
    sides = [normal, -normal]
    if toward is not None:
        direction = np.asarray(toward, dtype=float)[:2] - centre
        if np.linalg.norm(direction) > 1e-6:
            return max(sides, key=lambda n: float(n @ direction))
    if front is not None:
        right = np.array([front[1], -front[0]])
        return max(sides, key=lambda n: float(n @ right))
    return sides[0]
