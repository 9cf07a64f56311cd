"""Training losses of the motion-primitive CVAE, all on canonical frames of one primitive."""
from __future__ import annotations

from dataclasses import dataclass

import torch

from core.motion.features import BodyFrames, Normaliser, frames_to_features

FPS = 30
FOOT_JOINTS = (7, 8, 10, 11)  # left/right ankle, left/right foot (SMPL-X order)
# A foot joint counts as planted in the real data when it moves slower than this and is low.
CONTACT_SPEED = 0.25  # m/s
CONTACT_HEIGHT = 0.15  # m


@dataclass
class LossWeights:
    features: float = 1.0    # normalised parameters and joints, every frame
    joints: float = 10.0     # mean joint position error, metres
    velocity: float = 30.0   # joint velocity error, metres per frame
    foot_skate: float = 30.0  # foot motion on frames where the real foot is planted, m/frame
    floor: float = 10.0      # foot joints below the floor, metres
    kl: float = 0.005        # per latent dimension, mean


def primitive_losses(pred: BodyFrames, target: BodyFrames, normaliser: Normaliser, mu: torch.Tensor,
                     logvar: torch.Tensor, weights: LossWeights, kl_scale: float = 1.0) -> dict[str, torch.Tensor]:
    """pred/target (B, n_seed + n_future) canonical frames -> named loss terms and their weighted 'total'."""
    f_pred = normaliser.normalise(frames_to_features(pred))
    f_true = normaliser.normalise(frames_to_features(target))
    feature = (f_pred - f_true).pow(2).mean()
    joint = (pred.joints - target.joints).norm(dim=-1).mean()
    v_pred = pred.joints[:, 1:] - pred.joints[:, :-1]
    v_true = target.joints[:, 1:] - target.joints[:, :-1]
    velocity = (v_pred - v_true).norm(dim=-1).mean()
    feet = list(FOOT_JOINTS)
    foot_v_true = v_true[:, :, feet].norm(dim=-1) * FPS
    planted = (foot_v_true < CONTACT_SPEED) & (target.joints[:, 1:, feet, 2] < CONTACT_HEIGHT)
    foot_v_pred = v_pred[:, :, feet, :2].norm(dim=-1)
    skate = (foot_v_pred * planted).sum() / planted.sum().clamp_min(1)
    floor = torch.relu(-pred.joints[:, :, feet, 2]).mean()
    kl = (0.5 * (mu.pow(2) + logvar.exp() - 1.0 - logvar)).mean()
    total = (weights.features * feature + weights.joints * joint + weights.velocity * velocity
             + weights.foot_skate * skate + weights.floor * floor + weights.kl * kl_scale * kl)
    return {"total": total, "features": feature, "joint_m": joint, "velocity": velocity,
            "foot_skate": skate, "floor": floor, "kl": kl}
