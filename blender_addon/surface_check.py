"""Is there a plausible seat or mattress on this object? Numpy only, so the check runs in
Blender's own Python before a job is ever started.

A seat (or mattress) is a set of upward-facing triangles at one height above the floor
(z = 0), large enough for a pelvis (or a whole body), with no other part of the object just
above it."""
from dataclasses import dataclass
from typing import Optional

import numpy as np


@dataclass(frozen=True)
class SurfaceRule:
    noun: str
    min_height: float
    max_height: float
    min_length: float
    min_width: float
    headroom: float  # free space needed above the surface


RULES = {
    "sit": SurfaceRule("seat", 0.25, 0.70, 0.30, 0.30, 0.60),
    "lie": SurfaceRule("mattress", 0.15, 0.90, 1.50, 0.70, 0.40),
}
UPWARD_NORMAL_Z = 0.94      # faces tilted up to ~20 degrees count as level
LEVEL_TOLERANCE = 0.04      # triangles within 4 cm of a level belong to it
MIN_AREA_FRACTION = 0.5     # of length * width: a sparse grille is not a seat


@dataclass
class SurfaceCheck:
    ok: bool
    message: str
    height: Optional[float] = None
    center: Optional[tuple] = None
    size: Optional[tuple] = None   # (length, width) in metres


def check_surface(name: str, vertices: np.ndarray, triangles: np.ndarray, kind: str) -> SurfaceCheck:
    rule = RULES[kind]
    verb = "sit" if kind == "sit" else "lie"
    if len(triangles) == 0:
        return SurfaceCheck(False, f"'{name}' has no faces to {verb} on")
    corners = vertices[triangles]                     # (M, 3, 3)
    cross = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    double_area = np.linalg.norm(cross, axis=1)
    valid = double_area > 1e-12
    normal_z = np.zeros(len(triangles))
    normal_z[valid] = cross[valid, 2] / double_area[valid]
    area = double_area / 2
    centroid = corners.mean(axis=1)
    up = valid & (normal_z > UPWARD_NORMAL_Z)
    if not up.any():
        return SurfaceCheck(False, f"'{name}' has no upward-facing surface to {verb} on")
    in_range = up & (centroid[:, 2] >= rule.min_height) & (centroid[:, 2] <= rule.max_height)
    if not in_range.any():
        heights = _levels(centroid[up, 2], area[up])
        listed = ", ".join(f"{h:.2f} m" for h in heights[:3])
        return SurfaceCheck(False, (
            f"'{name}' has no {rule.noun} at a plausible height ({rule.min_height:.2f}–{rule.max_height:.2f} m "
            f"above the floor); its upward surfaces are at {listed}"))
    best: Optional[SurfaceCheck] = None
    reasons = []
    for level in _levels(centroid[in_range, 2], area[in_range]):
        members = in_range & (np.abs(centroid[:, 2] - level) <= LEVEL_TOLERANCE)
        found = _judge_level(name, rule, verb, level, corners[members], area[members], corners, normal_z, centroid)
        if found.ok:
            best = found
            break
        reasons.append(found.message)
    return best or SurfaceCheck(False, reasons[0])


def _levels(heights: np.ndarray, areas: np.ndarray) -> list:
    """Distinct surface heights, the largest total area first."""
    bins = np.round(heights / LEVEL_TOLERANCE).astype(int)
    totals = {}
    for b, a, h in zip(bins, areas, heights):
        total, hsum = totals.get(b, (0.0, 0.0))
        totals[b] = (total + a, hsum + a * h)
    ordered = sorted(totals.values(), key=lambda t: -t[0])
    return [hsum / total if total > 0 else 0.0 for total, hsum in ordered]


def _judge_level(name, rule, verb, level, corners, areas, all_corners, normal_z, centroid) -> SurfaceCheck:
    points = corners[:, :, :2].reshape(-1, 2)
    center = points.mean(axis=0)
    # The surface's own axes (principal directions), so a rotated bed is measured correctly.
    _, _, axes = np.linalg.svd(points - center, full_matrices=False)
    local = (points - center) @ axes.T
    extent = local.max(axis=0) - local.min(axis=0)
    length, width = float(max(extent)), float(min(extent))
    mid = (local.max(axis=0) + local.min(axis=0)) / 2
    center = center + mid @ axes
    size_text = f"{length:.2f} × {width:.2f} m"
    if length < rule.min_length or width < rule.min_width:
        return SurfaceCheck(False, (
            f"the upward surface of '{name}' at {level:.2f} m is {size_text}, too small for a {rule.noun} "
            f"(at least {rule.min_length:.2f} × {rule.min_width:.2f} m)"))
    if areas.sum() < MIN_AREA_FRACTION * rule.min_length * rule.min_width:
        return SurfaceCheck(False, f"the upward surface of '{name}' at {level:.2f} m is too sparse to {verb} on "
                                   f"({areas.sum():.2f} m² of faces)")
    # Headroom: a downward face of the object right above the surface (a table top over a shelf).
    rel = (centroid[:, :2] - center) @ axes.T
    above = ((normal_z < -UPWARD_NORMAL_Z) & (centroid[:, 2] > level + 0.05)
             & (centroid[:, 2] < level + rule.headroom)
             & (np.abs(rel[:, 0]) < extent[0] / 2 * 0.8) & (np.abs(rel[:, 1]) < extent[1] / 2 * 0.8))
    if above.any():
        covering = float(centroid[above, 2].min())
        return SurfaceCheck(False, (
            f"the surface of '{name}' at {level:.2f} m is covered by another part of it at {covering:.2f} m: "
            f"no room to {verb} there"))
    return SurfaceCheck(True, f"'{name}': {rule.noun} at {level:.2f} m, {size_text}",
                        height=float(level), center=(float(center[0]), float(center[1])), size=(length, width))
