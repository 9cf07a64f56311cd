"""Seat-height augmentation: the same sitting motion on a seat a few centimetres higher or lower.

The corpus has a handful of sitting clips, all on chairs of about one height, and a model
trained on them alone learns to sit at that height only; real rooms have stools, sofas and
armchairs. A person sitting on a higher seat does what the clip shows with the pelvis raised
and the knees less bent, feet where they were. That is what a variant here is: the pelvis
(and with it the whole upper body) moves up or down by the shift in proportion to how far the
body is into sitting (0 standing, 1 seated, eased in between), and the legs are re-solved by
two-bone IK so that ankles and toes stay exactly where the clip had them. Only the legs'
rotations change (core.motion.foot_lock.leg_rotations); a variant whose feet would leave
their places by more than 5 mm (a leg out of reach) is not made.
"""
from __future__ import annotations

import numpy as np
from scipy.ndimage import uniform_filter1d

from core.body.forward_kinematics import forward_kinematics
from core.body.model import BodyModel
from core.mocap.feet import FOOT_INDICES, solve_legs
from core.mocap.retarget import global_to_parameters
from core.motion.foot_lock import leg_rotations

SEAT_SHIFTS_M = (-0.06, 0.06)
SITTING_LABELS = ("sit_down", "seated", "stand_up")
STANDING_LABELS = ("idle", "walk", "turn_left", "turn_right", "side_step", "walk_back")
MAX_FOOT_ERROR_M = 0.005


def sitting_weight(pelvis_z: np.ndarray, labels: np.ndarray, label_names: tuple[str, ...]) -> np.ndarray | None:
    """How far into sitting each frame is (T,), 0 standing to 1 seated, from the pelvis height
    between the clip's standing and seated heights; None for a clip without seated frames."""
    seated = labels == label_names.index("seated") if "seated" in label_names else np.zeros(len(labels), bool)
    if not seated.any():
        return None
    standing = np.isin(labels, [label_names.index(n) for n in STANDING_LABELS if n in label_names])
    stand_z = float(np.median(pelvis_z[standing])) if standing.any() else float(np.percentile(pelvis_z, 95))
    seat_z = float(np.median(pelvis_z[seated]))
    if stand_z - seat_z < 0.15:   # not a real sit: nothing to scale
        return None
    weight = np.clip((stand_z - pelvis_z) / (stand_z - seat_z), 0.0, 1.0)
    weight = uniform_filter1d(weight, size=5, mode="nearest")
    return np.where(weight < 1e-6, 0.0, weight)   # standing frames stay exactly as recorded


def seat_height_variant(trans, root_orient, pose_body, betas, weight: np.ndarray, shift: float,
                        body: BodyModel | None = None):
    """(trans, root_orient, pose_body, joints) of the motion with the seat `shift` metres higher
    (lower when negative), or None where the legs cannot keep the feet in place."""
    body = body or BodyModel.load()
    trans = np.array(trans, dtype=np.float64)
    root_orient = np.asarray(root_orient, dtype=np.float64)
    pose_body = np.asarray(pose_body, dtype=np.float64)
    betas = np.asarray(betas, dtype=np.float64)
    original = np.asarray(forward_kinematics(body, root_orient, pose_body, trans, betas).positions)
    trans[:, 2] += shift * weight
    moved = forward_kinematics(body, root_orient, pose_body, trans, betas)
    joints = np.asarray(moved.positions)
    rest = body.rest_joints(betas)[:22]
    goals = joints.copy()
    goals[:, FOOT_INDICES] = original[:, FOOT_INDICES]
    solved = solve_legs(joints, goals, rest)
    glob = leg_rotations(np.asarray(moved.rotations), joints, solved)
    root_orient, pose_body = global_to_parameters(glob)
    joints = np.asarray(forward_kinematics(body, root_orient, pose_body, trans, betas).positions)
    if np.linalg.norm(joints[:, FOOT_INDICES] - original[:, FOOT_INDICES], axis=-1).max() > MAX_FOOT_ERROR_M:
        return None
    return trans, root_orient, pose_body, joints


__all__ = ["SEAT_SHIFTS_M", "seat_height_variant", "sitting_weight"]
