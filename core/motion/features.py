"""Bodies as feature vectors, and back.

A frame is (pelvis position 3, root orientation 6D 6, 21 body joint rotations 6D 126,
22 joint positions 66) = 201 numbers, in the canonical frame of a primitive. The decoder
predicts only the first 135 (the parameters); joints always come from forward kinematics of
those parameters, so the joints we return and the SMPL-X parameters we return never disagree.
"""
from __future__ import annotations

from dataclasses import dataclass

import torch

from core.motion import kinematics
from core.motion.canonical import (points_to_canonical, points_to_world, rotations_to_canonical,
                                   rotations_to_world)

N_JOINTS = 22
N_BODY = 21
PELVIS_SLICE = slice(0, 3)
ROOT_SLICE = slice(3, 9)
POSE_SLICE = slice(9, 135)
JOINTS_SLICE = slice(135, 201)
PARAM_DIM = 135
FRAME_DIM = 201


@dataclass
class BodyFrames:
    """A batch of frame sequences: pelvis (B,T,3), root (B,T,3,3) global orientation,
    pose (B,T,21,3,3) local joint rotations, joints (B,T,22,3); all in one coordinate frame."""
    pelvis: torch.Tensor
    root: torch.Tensor
    pose: torch.Tensor
    joints: torch.Tensor

    def slice(self, frames: slice) -> "BodyFrames":
        return BodyFrames(self.pelvis[:, frames], self.root[:, frames], self.pose[:, frames],
                          self.joints[:, frames])

    def to_canonical(self, rotation: torch.Tensor, origin: torch.Tensor) -> "BodyFrames":
        return BodyFrames(points_to_canonical(self.pelvis, rotation, origin),
                          rotations_to_canonical(self.root, rotation), self.pose,
                          points_to_canonical(self.joints, rotation, origin))

    def to_world(self, rotation: torch.Tensor, origin: torch.Tensor) -> "BodyFrames":
        return BodyFrames(points_to_world(self.pelvis, rotation, origin),
                          rotations_to_world(self.root, rotation), self.pose,
                          points_to_world(self.joints, rotation, origin))

    @staticmethod
    def cat(parts: list["BodyFrames"]) -> "BodyFrames":
        return BodyFrames(*(torch.cat([getattr(p, name) for p in parts], dim=1)
                            for name in ("pelvis", "root", "pose", "joints")))


def frames_to_features(frames: BodyFrames) -> torch.Tensor:
    b, t = frames.pelvis.shape[:2]
    return torch.cat([frames.pelvis,
                      kinematics.matrix_to_6d(frames.root),
                      kinematics.matrix_to_6d(frames.pose).reshape(b, t, N_BODY * 6),
                      frames.joints.reshape(b, t, N_JOINTS * 3)], dim=-1)


def params_to_frames(params: torch.Tensor, betas: torch.Tensor) -> BodyFrames:
    """Decoded parameters (B,T,135), not normalised -> frames with joints by forward kinematics.

    betas (B, 10) are the body shapes.
    """
    b, t = params.shape[:2]
    pelvis = params[..., PELVIS_SLICE]
    # one conversion call for all 22 rotations: at batch 1 the per-call overhead dominates
    rotations = kinematics.matrix_from_6d(params[..., ROOT_SLICE.start:POSE_SLICE.stop].reshape(b, t, N_BODY + 1, 6))
    root, pose = rotations[:, :, 0], rotations[:, :, 1:]
    joints = kinematics.joints_from_matrices(root, pose, pelvis, betas)
    return BodyFrames(pelvis, root, pose, joints)


class Normaliser(torch.nn.Module):
    """Per-feature mean and spread of the training windows (canonical frame)."""

    def __init__(self, mean: torch.Tensor | None = None, std: torch.Tensor | None = None):
        super().__init__()
        self.register_buffer("mean", torch.zeros(FRAME_DIM) if mean is None else mean.clone())
        self.register_buffer("std", torch.ones(FRAME_DIM) if std is None else std.clone())

    @classmethod
    def fit(cls, features: torch.Tensor) -> "Normaliser":
        flat = features.reshape(-1, FRAME_DIM)
        # floor the spread so that near-constant features (e.g. 6D entries of the canonical root)
        # do not blow up tiny errors into huge normalised ones
        return cls(flat.mean(0), flat.std(0).clamp_min(0.05))

    def normalise(self, features: torch.Tensor) -> torch.Tensor:
        return (features - self.mean) / self.std

    def denormalise_params(self, params: torch.Tensor) -> torch.Tensor:
        return params * self.std[:PARAM_DIM] + self.mean[:PARAM_DIM]

    def normalise_params(self, params: torch.Tensor) -> torch.Tensor:
        return (params - self.mean[:PARAM_DIM]) / self.std[:PARAM_DIM]
