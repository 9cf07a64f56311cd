"""Physical plausibility of a motion, measured on joint positions alone.

Every function takes joint positions ``(T, J, 3)`` in metres, Z up, floor at z = 0, the frame
rate and the joint names, so the same measures apply to retargeted mocap and to generated
motion. Foot joints default to the SMPL-X names the DIMOS metrics use (ankles and feet).
"""
from __future__ import annotations

from typing import Sequence

import numpy as np

from core.errors import InputError

FOOT_JOINTS = ("left_ankle", "right_ankle", "left_foot", "right_foot")

# DIMOS contact metric: speeds under 7.5 cm/s and heights within 5 cm of the floor are free.
CONTACT_SPEED_FREE = 0.075
CONTACT_HEIGHT_FREE = 0.05


def _check_joints(joints: np.ndarray, joint_names: Sequence[str], what: str = "joints") -> np.ndarray:
    joints = np.asarray(joints, dtype=np.float64)
    if joints.ndim != 3 or joints.shape[2] != 3:
        raise InputError(f"{what}: expected shape (frames, joints, 3), got {joints.shape}")
    if joints.shape[1] != len(joint_names):
        raise InputError(f"{what}: {joints.shape[1]} joints but {len(joint_names)} joint names")
    return joints


def joint_indices(joint_names: Sequence[str], wanted: Sequence[str]) -> list[int]:
    """Indices of `wanted` in `joint_names`; InputError naming any that are missing."""
    names = list(joint_names)
    missing = [w for w in wanted if w not in names]
    if missing:
        raise InputError(f"joint names: {', '.join(missing)} not among {', '.join(names)}")
    return [names.index(w) for w in wanted]


def joint_speeds(joints: np.ndarray, fps: float) -> np.ndarray:
    """Speed of every joint (T, J) in m/s; central differences inside, one-sided at the ends."""
    joints = np.asarray(joints, dtype=np.float64)
    if joints.shape[0] < 2:
        return np.zeros(joints.shape[:2])
    velocity = np.gradient(joints, 1.0 / fps, axis=0)
    return np.linalg.norm(velocity, axis=-1)


def contact_score_per_frame(joints: np.ndarray, fps: float, joint_names: Sequence[str],
                            foot_joints: Sequence[str] = FOOT_JOINTS) -> np.ndarray:
    """DIMOS foot contact term per frame (T,):
    exp(-max(min_j |v_j| - 0.075, 0)) * exp(-max(|min_j z_j| - 0.05, 0)) over the foot joints."""
    joints = _check_joints(joints, joint_names)
    feet = joint_indices(joint_names, foot_joints)
    speed = joint_speeds(joints[:, feet], fps).min(axis=1)
    height = joints[:, feet, 2].min(axis=1)
    return (np.exp(-np.maximum(speed - CONTACT_SPEED_FREE, 0.0))
            * np.exp(-np.maximum(np.abs(height) - CONTACT_HEIGHT_FREE, 0.0)))


def contact_score(joints: np.ndarray, fps: float, joint_names: Sequence[str],
                  foot_joints: Sequence[str] = FOOT_JOINTS) -> float:
    """Mean DIMOS contact score over frames (1 = some foot always still and on the floor)."""
    return float(contact_score_per_frame(joints, fps, joint_names, foot_joints).mean())


def detect_foot_contacts(joints: np.ndarray, fps: float, joint_names: Sequence[str],
                         foot_joints: Sequence[str] = FOOT_JOINTS, height_threshold: float = 0.05,
                         speed_threshold: float = 0.3, floor: np.ndarray | float | None = None) -> np.ndarray:
    """Foot contact flags (T, K) for the K `foot_joints`: near the floor and nearly still.

    `floor` is the height of each foot joint when it is planted (a joint sits above the sole:
    an ankle ~7 cm, a toe ~2 cm). By default it is estimated per joint as a low percentile of
    its own height, so the test works on any skeleton whose joints are not on the sole.
    """
    joints = _check_joints(joints, joint_names)
    feet = joint_indices(joint_names, foot_joints)
    z = joints[:, feet, 2]
    if floor is None:
        floor = np.percentile(z, 5, axis=0)
    speed = joint_speeds(joints[:, feet], fps)
    near = z - np.asarray(floor) < height_threshold
    return near & (speed < speed_threshold)


def foot_sliding(joints: np.ndarray, fps: float, joint_names: Sequence[str], contacts: np.ndarray | None = None,
                 foot_joints: Sequence[str] = FOOT_JOINTS) -> float:
    """Horizontal foot motion while in contact, in cm per contact frame.

    Sums, over foot joints and over frame pairs (t, t+1) in contact at both ends, the
    horizontal displacement, and divides by the number of such pairs (0 when there are none).
    `contacts` (T, K) defaults to `detect_foot_contacts`.
    """
    joints = _check_joints(joints, joint_names)
    feet = joint_indices(joint_names, foot_joints)
    if contacts is None:
        contacts = detect_foot_contacts(joints, fps, joint_names, foot_joints)
    contacts = np.asarray(contacts, dtype=bool)
    if contacts.shape != (joints.shape[0], len(feet)):
        raise InputError(f"contacts: expected shape {(joints.shape[0], len(feet))}, got {contacts.shape}")
    step = np.linalg.norm(np.diff(joints[:, feet, :2], axis=0), axis=-1)  # (T-1, K) metres
    both = contacts[1:] & contacts[:-1]
    if not both.any():
        return 0.0
    return float(step[both].mean() * 100.0)


def lowest_foot_height(joints: np.ndarray, joint_names: Sequence[str],
                       foot_joints: Sequence[str] = FOOT_JOINTS) -> np.ndarray:
    """Height of the lowest foot joint per frame (T,), metres (negative = under the floor)."""
    joints = _check_joints(joints, joint_names)
    return joints[:, joint_indices(joint_names, foot_joints), 2].min(axis=1)


def bone_direction_error(joints: np.ndarray, reference: np.ndarray, joint_names: Sequence[str],
                         bones: Sequence[tuple[str, str]]) -> np.ndarray:
    """Angle in degrees (T, B) between each bone (parent, child) of `joints` and of `reference`.

    Both arrays use `joint_names`; bone lengths may differ, only directions are compared.
    """
    joints = _check_joints(joints, joint_names)
    reference = _check_joints(reference, joint_names, "reference")
    if joints.shape != reference.shape:
        raise InputError(f"reference: shape {reference.shape} differs from joints {joints.shape}")
    parents = joint_indices(joint_names, [b[0] for b in bones])
    children = joint_indices(joint_names, [b[1] for b in bones])

    def unit(x):
        v = x[:, children] - x[:, parents]
        return v / np.maximum(np.linalg.norm(v, axis=-1, keepdims=True), 1e-12)

    a, b = unit(joints), unit(reference)
    # atan2 of sine and cosine stays exact near 0 degrees, where arccos loses half the digits.
    return np.degrees(np.arctan2(np.linalg.norm(np.cross(a, b), axis=-1), (a * b).sum(-1)))


def motion_quality(joints: np.ndarray, fps: float, joint_names: Sequence[str],
                   contacts: np.ndarray | None = None, foot_joints: Sequence[str] = FOOT_JOINTS) -> dict:
    """The foot measures in one dict: contact score, sliding (cm/contact frame), lowest foot
    height over the clip and its median per frame (m), and the share of contact frames."""
    joints = _check_joints(joints, joint_names)
    if contacts is None:
        contacts = detect_foot_contacts(joints, fps, joint_names, foot_joints)
    lowest = lowest_foot_height(joints, joint_names, foot_joints)
    return {
        "contact_score": contact_score(joints, fps, joint_names, foot_joints),
        "foot_sliding_cm": foot_sliding(joints, fps, joint_names, contacts, foot_joints),
        "lowest_foot_m": float(lowest.min()),
        "median_lowest_foot_m": float(np.median(lowest)),
        "contact_fraction": float(np.asarray(contacts).any(axis=1).mean()),
    }
