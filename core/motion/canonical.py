"""The canonical frame of a primitive: the last seed frame's pelvis on the floor, facing +y.

Heading follows DESIGN.md's body frame: x from the left hip to the right hip, z up, forward
y = z × x. Working in this frame makes the model blind to where the body stands and which
way it faces, so one walking example teaches walking everywhere.
"""
from __future__ import annotations

import torch

PELVIS, LEFT_HIP, RIGHT_HIP = 0, 1, 2  # SMPL-X joint order


def heading_frame(joints: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """joints (..., 22, 3) world -> (R (..., 3, 3), origin (..., 3)).

    R's columns are the canonical x, y, z axes in world coordinates, so world = R @ canon + origin.
    The origin is the pelvis dropped onto the floor (z = 0), so pelvis height stays meaningful.
    """
    across = joints[..., RIGHT_HIP, :] - joints[..., LEFT_HIP, :]
    x_axis = torch.stack([across[..., 0], across[..., 1], torch.zeros_like(across[..., 0])], dim=-1)
    x_axis = x_axis / x_axis.norm(dim=-1, keepdim=True).clamp_min(1e-8)
    z_axis = torch.zeros_like(x_axis)
    z_axis[..., 2] = 1.0
    y_axis = torch.cross(z_axis, x_axis, dim=-1)
    rotation = torch.stack([x_axis, y_axis, z_axis], dim=-1)
    origin = joints[..., PELVIS, :].clone()
    origin[..., 2] = 0.0
    return rotation, origin


def points_to_canonical(points: torch.Tensor, rotation: torch.Tensor, origin: torch.Tensor) -> torch.Tensor:
    """points (B, ..., 3) world; rotation (B, 3, 3), origin (B, 3) -> canonical points."""
    shape = points.shape
    flat = points.reshape(shape[0], -1, 3) - origin[:, None, :]
    return (flat @ rotation).reshape(shape)  # R^T p, written row-wise


def points_to_world(points: torch.Tensor, rotation: torch.Tensor, origin: torch.Tensor) -> torch.Tensor:
    shape = points.shape
    flat = points.reshape(shape[0], -1, 3)
    return (flat @ rotation.transpose(1, 2) + origin[:, None, :]).reshape(shape)


def rotations_to_canonical(matrices: torch.Tensor, rotation: torch.Tensor) -> torch.Tensor:
    """Global orientations (B, ..., 3, 3) world -> canonical (R^T M)."""
    shape = matrices.shape
    flat = matrices.reshape(shape[0], -1, 3, 3)
    return (rotation.transpose(1, 2)[:, None] @ flat).reshape(shape)


def rotations_to_world(matrices: torch.Tensor, rotation: torch.Tensor) -> torch.Tensor:
    shape = matrices.shape
    flat = matrices.reshape(shape[0], -1, 3, 3)
    return (rotation[:, None] @ flat).reshape(shape)
