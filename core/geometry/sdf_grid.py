"""A signed distance field stored on a regular grid, and fast batched sampling of it.

Layout: `values[i, j, k]` is the signed distance at
`box_min + (i, j, k) * (box_max - box_min) / (resolution - 1)`, so the first and last nodes lie
on the box faces (this is what `grid_sample(..., align_corners=True)` assumes). `gradients`
has the same layout with a trailing axis of 3 (unit vectors, world x, y, z).

Sampling is trilinear in value and gradient. Outside the box the field is extended as
`value(clamped) + |p - clamped|`, where `clamped` is the nearest point of the box: since a
distance field changes by at most the distance moved, this is an upper bound of the true
distance, and the gradient there is the unit vector from the box to the point (outward).
With the floor in the field, the result is also capped by z (the floor's own distance),
so points under the floor stay inside however far from the box. With the usual margin of
0.5 m and values clipped to +-0.5 m (as the policy observation does), the extension is exact
after clipping away from the floor.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import torch
import torch.nn.functional as F

from core.errors import InputError

FORMAT_VERSION = 1


@dataclass(eq=False)  # arrays have no single truth value: compare fields explicitly
class SDFGrid:
    values: np.ndarray      # (R, R, R) float32, metres, negative inside
    gradients: np.ndarray   # (R, R, R, 3) float32, unit vectors
    box_min: np.ndarray     # (3,) world position of node (0, 0, 0)
    box_max: np.ndarray     # (3,) world position of node
    include_floor: bool = True
    backend: str = ""
    name: str = ""
    _volume: torch.Tensor | None = field(default=None, init=False, repr=False, compare=False)

    def __post_init__(self):
        self.values = np.ascontiguousarray(self.values, dtype=np.float32)
        self.gradients = np.ascontiguousarray(self.gradients, dtype=np.float32)
        self.box_min = np.asarray(self.box_min, dtype=np.float64).reshape(3)
        self.box_max = np.asarray(self.box_max, dtype=np.float64).reshape(3)
        r = self.values.shape[0]
        if self.values.shape != (r, r, r) or r < 2:
            raise InputError(f"SDF grid '{self.name}': values must be (R, R, R) with R >= 2, got {self.values.shape}")
        if self.gradients.shape != (r, r, r, 3):
            raise InputError(f"SDF grid '{self.name}': gradients must be {(r, r, r, 3)}, got {self.gradients.shape}")
        if not np.all(self.box_max > self.box_min):
            raise InputError(f"SDF grid '{self.name}': box_max {self.box_max} must exceed box_min {self.box_min}")

    @property
    def resolution(self) -> int:
        return self.values.shape[0]

    @property
    def spacing(self) -> np.ndarray:
        """Distance between neighbouring nodes along x, y, z (metres)."""
        return (self.box_max - self.box_min) / (self.resolution - 1)

    def node_positions(self) -> np.ndarray:
        """World positions of all nodes, (R, R, R, 3)."""
        return grid_node_positions(self.box_min, self.box_max, self.resolution)

    # ------------------------------------------------------------------ sampling
    def _torch_volume(self) -> torch.Tensor:
        if self._volume is None:
            # (1, 4, D=x, H=y, W=z): value and gradient sampled in one pass.
            stacked = np.concatenate([self.values[None], np.moveaxis(self.gradients, -1, 0)], axis=0)
            self._volume = torch.from_numpy(np.ascontiguousarray(stacked))[None]
        return self._volume

    def sample(self, points, clip: float | None = None, normalize_gradients: bool = False):
        """Trilinear value (...,) and gradient (..., 3) at `points` (..., 3), world frame.

        numpy in gives float32 numpy out; torch in gives tensors of the input's dtype and
        device. `clip` limits values to [-clip, clip] (the policy observation uses 0.5 m);
        `normalize_gradients` rescales interpolated gradients to unit length.
        """
        is_torch = isinstance(points, torch.Tensor)
        p = points if is_torch else torch.from_numpy(np.asarray(points, dtype=np.float32))
        if p.shape[-1] != 3:
            raise InputError(f"SDF grid '{self.name}': query points must have a last axis of 3, got {tuple(p.shape)}")
        out_dtype, device = (p.dtype if p.is_floating_point() else torch.float32), p.device
        lead = p.shape[:-1]
        q = p.reshape(-1, 3).to(torch.float32)
        volume = self._torch_volume()
        if volume.device != device:
            volume = self._volume = volume.to(device)
        lo = torch.as_tensor(self.box_min, dtype=torch.float32, device=device)
        hi = torch.as_tensor(self.box_max, dtype=torch.float32, device=device)
        clamped = torch.minimum(torch.maximum(q, lo), hi)
        unit = 2.0 * (clamped - lo) / (hi - lo) - 1.0
        # grid_sample's last axis is (W, H, D) = (z, y, x) for our (x, y, z) volume.
        grid = unit[:, [2, 1, 0]].reshape(1, -1, 1, 1, 3)
        sampled = F.grid_sample(volume, grid, mode="bilinear", padding_mode="border", align_corners=True)
        sampled = sampled.reshape(4, -1)
        values, gradients = sampled[0].clone(), sampled[1:].T.contiguous()

        offset = q - clamped
        outside_distance = offset.norm(dim=1)
        outside = outside_distance > 0
        if bool(outside.any()):
            values = values + outside_distance
            gradients = torch.where(outside[:, None], offset / outside_distance.clamp_min(1e-12)[:, None], gradients)
            if self.include_floor:
                under = outside & (q[:, 2] < values)
                values = torch.where(under, q[:, 2], values)
                gradients = torch.where(under[:, None], torch.tensor([0.0, 0.0, 1.0], device=device), gradients)
        if normalize_gradients:
            gradients = gradients / gradients.norm(dim=1, keepdim=True).clamp_min(1e-12)
        if clip is not None:
            values = values.clamp(-clip, clip)
        values, gradients = values.reshape(lead), gradients.reshape(*lead, 3)
        if is_torch:
            return values.to(out_dtype), gradients.to(out_dtype)
        return values.numpy(), gradients.numpy()

    # ------------------------------------------------------------------ files
    def save(self, path: str | Path) -> Path:
        """Write an .npz (uncompressed: float fields barely compress and loading must be quick)."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(path.name + ".part")
        with open(tmp, "wb") as handle:
            np.savez(handle, format_version=FORMAT_VERSION, values=self.values, gradients=self.gradients,
                     box_min=self.box_min, box_max=self.box_max, include_floor=self.include_floor,
                     backend=self.backend, name=self.name)
        tmp.replace(path)  # atomic: an interrupted write never leaves a half file under the real name
        return path

    @classmethod
    def load(cls, path: str | Path) -> "SDFGrid":
        path = Path(path)
        try:
            with np.load(path, allow_pickle=False) as data:
                version = int(data["format_version"])
                if version != FORMAT_VERSION:
                    raise InputError(f"SDF file '{path}': format version {version}, expected {FORMAT_VERSION}")
                return cls(values=data["values"], gradients=data["gradients"], box_min=data["box_min"],
                           box_max=data["box_max"], include_floor=bool(data["include_floor"]),
                           backend=str(data["backend"]), name=str(data["name"]))
        except InputError:
            raise
        except FileNotFoundError as error:
            raise InputError(f"SDF file '{path}' does not exist") from error
        except (OSError, ValueError, KeyError) as error:
            raise InputError(f"SDF file '{path}' is unreadable or incomplete: {error}") from error


def grid_node_positions(box_min, box_max, resolution: int) -> np.ndarray:
    axes = [np.linspace(box_min[a], box_max[a], resolution) for a in range(3)]
    return np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1)
