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
# Height of each foot joint above the floor when the foot is planted (median over still foot
# joints of the training corpus: ankles ~8 cm, toes ~2 cm), and the scale over which a joint
# counts less and less as "on the floor" when it is higher than that.
FOOT_PLANTED_HEIGHT = (0.08, 0.08, 0.02, 0.02)
PLANTED_SIGMA = 0.05  # m
# ... and the speed scale over which a moving foot joint counts less and less as planted: the
# skate loss is about feet that are (nearly) still on the floor, not about the swing.
PLANTED_SPEED_SIGMA = 0.3  # m/s
FLOOR_TOLERANCE = 0.02  # m a foot joint may sink below its planted height before the floor loss acts
LOWEST_FOOT_TOLERANCE = 0.02  # m
# The DIMOS contact score treats the slowest foot joint as free below this speed (m/s), and the
# lowest foot joint as free within this distance of the floor (m).
CONTACT_SPEED_FREE = 0.075
CONTACT_HEIGHT_FREE = 0.05
# core.metrics.motion_quality.detect_foot_contacts: within 5 cm of the planted height, under 0.3 m/s.
METRIC_CONTACT_HEIGHT = 0.05
METRIC_CONTACT_SPEED = 0.3


@dataclass
class LossWeights:
    features: float = 1.0    # normalised parameters and joints, every frame
    joints: float = 10.0     # mean joint position error, metres
    velocity: float = 30.0   # joint velocity error, metres per frame
    foot_skate: float = 30.0  # foot motion on frames where the real foot is planted, m/frame
    floor: float = 10.0      # foot joints below the floor, metres
    kl: float = 0.005        # per latent dimension, mean
    # physical terms on the model's own motion (seed frames + new frames, no target needed)
    self_skate: float = 0.0   # horizontal foot speed weighted by closeness to the floor, m/frame
    contact: float = 0.0      # slowest foot joint faster than 7.5 cm/s (m/s) + lowest one off the floor (m)
    planted_floor: float = 0.0  # foot joints below their planted height, metres
    lowest_foot: float = 0.0  # lowest foot joint more than 2 cm from its planted height (up or down), metres
    contact_skate: float = 0.0  # horizontal foot step on frame pairs the sliding metric counts as contact, m/frame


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


def _smooth_norm(x: torch.Tensor) -> torch.Tensor:
    """Vector norm over the last axis with a finite gradient at zero (a planted foot)."""
    return (x.pow(2).sum(-1) + 1e-12).sqrt()


def foot_skate_loss(joints: torch.Tensor, sigma: float = PLANTED_SIGMA,
                    speed_sigma: float = PLANTED_SPEED_SIGMA) -> torch.Tensor:
    """joints (B, T, 22, 3) canonical or world, Z up, floor at 0 -> mean horizontal speed of the
    foot joints (m/frame), each frame pair weighted by exp(-h / sigma) exp(-v / speed_sigma): h the
    joint's height above its planted height (lower of the two frames, >= 0), v its speed (m/s).
    The weight is not differentiated: the loss slows feet that are on the floor instead of
    teaching them to hover or to swing faster."""
    feet = joints[:, :, list(FOOT_JOINTS)]
    speed = _smooth_norm(feet[:, 1:, :, :2] - feet[:, :-1, :, :2])
    planted = joints.new_tensor(FOOT_PLANTED_HEIGHT)
    h = (torch.minimum(feet[:, 1:, :, 2], feet[:, :-1, :, 2]) - planted).clamp_min(0.0)
    weight = (torch.exp(-h / sigma) * torch.exp(-speed * FPS / speed_sigma)).detach()
    return (weight * speed).mean()


def contact_skate_loss(joints: torch.Tensor, height: float = METRIC_CONTACT_HEIGHT,
                       speed: float = METRIC_CONTACT_SPEED) -> torch.Tensor:
    """joints (B, T, 22, 3) -> mean horizontal step (m/frame) of the foot joints over the frame
    pairs that core.metrics' foot sliding counts as contact: both frames within `height` of the
    joint's planted height and slower than `speed` (m/s). Unlike foot_skate_loss, the mean is
    over contact pairs only (not diluted by swing frames) and the mask is the metric's hard one;
    the mask is not differentiated, so the only way down is a stiller planted foot."""
    feet = joints[:, :, list(FOOT_JOINTS)]
    step = _smooth_norm(feet[:, 1:, :, :2] - feet[:, :-1, :, :2])
    with torch.no_grad():
        near = (feet[..., 2] - joints.new_tensor(FOOT_PLANTED_HEIGHT)) < height
        v = (feet[:, 1:] - feet[:, :-1]).norm(dim=-1) * FPS
        slow = torch.cat([v[:, :1], torch.maximum(v[:, 1:], v[:, :-1]), v[:, -1:]], dim=1) < speed
        contact = near & slow
        mask = (contact[:, 1:] & contact[:, :-1]).float()
    return (mask * step).sum() / mask.sum().clamp_min(1.0)


def contact_loss(joints: torch.Tensor) -> torch.Tensor:
    """joints (B, T, 22, 3) -> mean over frame pairs of how much faster than 7.5 cm/s the slowest
    foot joint moves (m/s) plus how much farther than 5 cm from the floor the lowest one is (m):
    the exponent of the DIMOS contact score. In walking, standing, sitting and lying (all the
    corpus has) some foot is always still on the floor."""
    feet = joints[:, :, list(FOOT_JOINTS)]
    slowest = _smooth_norm(feet[:, 1:] - feet[:, :-1]).min(dim=-1).values * FPS
    lowest = feet[:, 1:, :, 2].min(dim=-1).values
    return (torch.relu(slowest - CONTACT_SPEED_FREE) + torch.relu(lowest.abs() - CONTACT_HEIGHT_FREE)).mean()


def planted_floor_loss(joints: torch.Tensor, tolerance: float = FLOOR_TOLERANCE) -> torch.Tensor:
    """joints (B, T, 22, 3) -> mean depth (m) of foot joints below their planted height minus
    `tolerance` (a foot through the floor, or an ankle pressed into it)."""
    feet = joints[:, :, list(FOOT_JOINTS), 2]
    limit = joints.new_tensor(FOOT_PLANTED_HEIGHT) - tolerance
    return torch.relu(limit - feet).mean()


def lowest_foot_loss(joints: torch.Tensor, tolerance: float = LOWEST_FOOT_TOLERANCE) -> torch.Tensor:
    """joints (B, T, 22, 3) -> mean over frames of how far (m, beyond `tolerance`, up or down) the
    lowest foot joint is from its planted height. Unlike the floor terms, which only push feet up,
    this also pulls a hovering body down: without it, rollouts from prior samples (which have no
    target) drift upwards a millimetre per primitive and float after a minute."""
    feet = joints[:, :, list(FOOT_JOINTS), 2] - joints.new_tensor(FOOT_PLANTED_HEIGHT)
    return torch.relu(feet.min(dim=-1).values.abs() - tolerance).mean()


# Mean joint acceleration of a rollout may exceed that of the real data by this factor before
# excess_acceleration_loss acts: a style or a turn is allowed to be livelier than the average.
ACCELERATION_MARGIN = 1.25


def joint_acceleration(joints: torch.Tensor, fps: float = FPS) -> torch.Tensor:
    """Acceleration magnitude (..., T - 2, J) in m/s² of joint tracks (..., T, J, 3), frames on dim -3."""
    return (joints[..., 2:, :, :] - 2 * joints[..., 1:-1, :, :] + joints[..., :-2, :, :]).norm(dim=-1) * fps ** 2


def excess_acceleration_loss(joints: torch.Tensor, reference: torch.Tensor, margin: float = ACCELERATION_MARGIN,
                             fps: float = FPS) -> torch.Tensor:
    """How far each rollout's (B, T, J, 3) mean joint acceleration lies above `margin` times the
    real data's (reference (J,), m/s²), averaged over joints and rollouts, m/s².

    Rollouts decoded from the prior with nothing to reconstruct can please a classifier by
    trembling (a jittering wrist raises every speed statistic at no cost); real people do not."""
    accel = joint_acceleration(joints, fps).mean(1)  # (B, J)
    return torch.relu(accel - margin * reference.to(accel)).mean()


HOLD_TOLERANCE = 0.03  # m a seated or lying pelvis may rise or sink before held_height_loss acts


def held_height_loss(pelvis_z: torch.Tensor, seed_z: torch.Tensor, tolerance: float = HOLD_TOLERANCE) -> torch.Tensor:
    """Mean distance (m) by which the pelvis height (B, T) of a rollout asked to stay seated or
    lying leaves its seed's height (B,) by more than `tolerance`: real people sitting or lying
    shift, but stay on their seat or bed."""
    return torch.relu((pelvis_z - seed_z[:, None]).abs() - tolerance).mean()


def physical_losses(joints: torch.Tensor, weights: LossWeights) -> dict[str, torch.Tensor]:
    """The target-free terms on a motion (B, T, 22, 3): the model's own seed frames followed by the
    frames it generated, so the seam between primitives is part of what is measured."""
    skate, contact, floor = foot_skate_loss(joints), contact_loss(joints), planted_floor_loss(joints)
    lowest = lowest_foot_loss(joints)
    total = (weights.self_skate * skate + weights.contact * contact + weights.planted_floor * floor
             + weights.lowest_foot * lowest)
    terms = {"self_skate": skate, "contact": contact, "planted_floor": floor, "lowest_foot": lowest}
    if weights.contact_skate:
        terms["contact_skate"] = contact_skate_loss(joints)
        total = total + weights.contact_skate * terms["contact_skate"]
    return {"total": total, **terms}
