"""Body-centred walkability maps (DIMOS appendix B): 16 x 16 cells over 1.6 m x 1.6 m around
the pelvis, aligned with the body, +1 where the cell centre is on the tight navmesh and -1
where it is not (furniture, walls, outside the room).

Cell ordering: maps[b, row, col]; the cell centre in the body frame is
    x = (col - 7.5) * 0.1   (x points to the body's right)
    y = (row - 7.5) * 0.1   (y points forward)
so row 0 is behind the body, row 15 ahead, col 0 on its left, col 15 on its right; shown
with imshow(origin="lower") the map looks like a top view with the body facing up.
Flattened row-major (maps.reshape(B, 256)) the index is row * 16 + col.

The map is queried at every policy step, so the default is a fine raster (5 mm) of the
tight navmesh made once per scene with exact tests at pixel centres; a lookup can differ
from the exact test only for cells whose centre is within half a pixel diagonal (3.6 mm)
of a triangle edge. `exact=True` runs the point-in-triangle tests instead.
"""
from __future__ import annotations

import numpy as np

from core.errors import InputError
from core.navigation.navmesh import NavMesh

MAP_CELLS = 16
MAP_EXTENT = 1.6  # metres
CELL_SIZE = MAP_EXTENT / MAP_CELLS
RASTER_RESOLUTION = 0.005  # metres per raster pixel


def cell_centres_local() -> np.ndarray:
    """(16, 16, 2) body-frame (x right, y forward) centres, indexed [row, col]."""
    offsets = (np.arange(MAP_CELLS) - (MAP_CELLS - 1) / 2) * CELL_SIZE
    y, x = np.meshgrid(offsets, offsets, indexing="ij")
    return np.stack([x, y], axis=-1)


def cell_centres_world(pelvis_xy: np.ndarray, forward_xy: np.ndarray) -> np.ndarray:
    """(B, 16, 16, 2) world XY of every cell centre for bodies at pelvis_xy facing forward_xy."""
    pelvis = np.asarray(pelvis_xy, dtype=np.float64).reshape(-1, 2)
    forward = _unit_headings(forward_xy, pelvis.shape)
    right = np.stack([forward[:, 1], -forward[:, 0]], axis=1)  # forward x up, Z-up right-handed
    local = cell_centres_local()
    return (pelvis[:, None, None, :] + local[None, ..., 0:1] * right[:, None, None, :]
            + local[None, ..., 1:2] * forward[:, None, None, :])


class WalkabilityMapper:
    """Walkability maps on one tight navmesh; build once per scene, query every step."""

    def __init__(self, tight_mesh: NavMesh, resolution: float = RASTER_RESOLUTION):
        self.mesh = tight_mesh
        self.resolution = float(resolution)
        self.origin, self.raster = rasterize(tight_mesh, self.resolution)
        self._flat_raster = np.append(self.raster.ravel(), False)

    def maps(self, pelvis_xy, forward_xy, exact: bool = False):
        """(B, 16, 16) float32 maps, +1 walkable, -1 occupied; numpy or torch in, same kind out."""
        is_torch = type(pelvis_xy).__module__.startswith("torch")
        if is_torch:
            import torch
            device = pelvis_xy.device
            pelvis_xy = pelvis_xy.detach().cpu().numpy()
            if isinstance(forward_xy, torch.Tensor):
                forward_xy = forward_xy.detach().cpu().numpy()
        if exact:
            centres = cell_centres_world(pelvis_xy, forward_xy)
            walkable = self.mesh.contains(centres.reshape(-1, 2)).reshape(centres.shape[:3])
        else:
            walkable = self._lookup(pelvis_xy, forward_xy)
        maps = np.where(walkable, np.float32(1.0), np.float32(-1.0))
        if is_torch:
            return torch.from_numpy(maps).to(device)
        return maps

    def _lookup(self, pelvis_xy, forward_xy) -> np.ndarray:
        # The cell centres go straight to raster pixel coordinates (one affine map per body),
        # and cells off the raster read a trailing "occupied" pixel instead of being masked.
        pelvis = np.asarray(pelvis_xy, dtype=np.float64).reshape(-1, 2)
        forward = _unit_headings(forward_xy, pelvis.shape)
        right = np.stack([forward[:, 1], -forward[:, 0]], axis=1)
        local = cell_centres_local().reshape(-1, 2) / self.resolution  # (256, 2) in pixels
        base = (pelvis - self.origin) / self.resolution
        px = base[:, 0:1] + local[None, :, 0] * right[:, 0:1] + local[None, :, 1] * forward[:, 0:1]
        py = base[:, 1:2] + local[None, :, 0] * right[:, 1:2] + local[None, :, 1] * forward[:, 1:2]
        h, w = self.raster.shape
        j, i = np.floor(px).astype(np.int64), np.floor(py).astype(np.int64)
        flat = np.where((j >= 0) & (j < w) & (i >= 0) & (i < h), i * w + j, h * w)
        return self._flat_raster[flat].reshape(-1, MAP_CELLS, MAP_CELLS)


def _unit_headings(forward_xy, shape) -> np.ndarray:
    forward = np.asarray(forward_xy, dtype=np.float64).reshape(-1, 2)
    if forward.shape != tuple(shape):
        raise InputError(f"pelvis_xy {tuple(shape)} and forward_xy {forward.shape} must both be (B, 2)")
    norm = np.linalg.norm(forward, axis=1, keepdims=True)
    if not np.all(np.isfinite(forward)) or np.any(norm < 1e-9):
        raise InputError("forward_xy has a zero, NaN or infinite heading vector; each row must be a direction in XY")
    return forward / norm


def rasterize(mesh: NavMesh, resolution: float) -> tuple[np.ndarray, np.ndarray]:
    """(origin (2,), raster (H, W) bool): pixel [i, j] covers x in origin_x + [j, j+1) * res,
    y in origin_y + [i, i+1) * res, and is true when its centre is in some triangle (exact)."""
    lo = np.floor(mesh.bounds_xy[0] / resolution) * resolution - resolution
    hi = mesh.bounds_xy[1] + resolution
    w, h = (np.ceil((hi - lo) / resolution).astype(int) + 1)
    raster = np.zeros((h, w), dtype=bool)
    corners = mesh.corners_xy
    for tri in corners:
        j0, i0 = np.floor((tri.min(axis=0) - lo) / resolution).astype(int)
        j1, i1 = np.ceil((tri.max(axis=0) - lo) / resolution).astype(int)
        j0, i0, j1, i1 = max(j0, 0), max(i0, 0), min(j1 + 1, w), min(i1 + 1, h)
        xs = lo[0] + (np.arange(j0, j1) + 0.5) * resolution
        ys = lo[1] + (np.arange(i0, i1) + 0.5) * resolution
        px, py = np.meshgrid(xs, ys)
        inside = np.ones(px.shape, dtype=bool)
        for k in range(3):  # same edge functions and tolerance as NavMesh.locate
            a, b = tri[k], tri[(k + 1) % 3]
            edge = b - a
            cross = edge[0] * (py - a[1]) - edge[1] * (px - a[0])
            inside &= cross >= -1e-6 * max(np.hypot(*edge), 1e-12)
        raster[i0:i1, j0:j1] |= inside
    return lo, raster
