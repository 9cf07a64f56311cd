"""The SMPL-X joint hierarchy: names, parents and the left/right mirror.

Index order is SMPL-X's own (as in `poses` (N, 165) of AMASS files and the SMPL-X Blender add-on):
0-21 the body (pelvis first), 22 jaw, 23-24 eyes, 25-39 left hand, 40-54 right hand. Every parent
index is smaller than its child's, so a loop in index order visits parents first.
numpy only (Blender's Python imports this).
"""
from __future__ import annotations

import numpy as np

BODY_JOINT_NAMES: tuple[str, ...] = (
    "pelvis", "left_hip", "right_hip", "spine1", "left_knee", "right_knee", "spine2",
    "left_ankle", "right_ankle", "spine3", "left_foot", "right_foot", "neck", "left_collar",
    "right_collar", "head", "left_shoulder", "right_shoulder", "left_elbow", "right_elbow",
    "left_wrist", "right_wrist",
)
_FINGERS = ("index", "middle", "pinky", "ring", "thumb")
LEFT_HAND_JOINT_NAMES = tuple(f"left_{f}{i}" for f in _FINGERS for i in (1, 2, 3))
RIGHT_HAND_JOINT_NAMES = tuple(f"right_{f}{i}" for f in _FINGERS for i in (1, 2, 3))
HEAD_JOINT_NAMES = ("jaw", "left_eye_smplhf", "right_eye_smplhf")
JOINT_NAMES: tuple[str, ...] = BODY_JOINT_NAMES + HEAD_JOINT_NAMES + LEFT_HAND_JOINT_NAMES + RIGHT_HAND_JOINT_NAMES

NUM_BODY_JOINTS = 22   # pelvis + the 21 joints of pose_body
NUM_JOINTS = 55
JOINT_INDEX = {name: i for i, name in enumerate(JOINT_NAMES)}


def _hand_parents(wrist: int, first: int) -> list[int]:
    parents = []
    for finger in range(5):
        base = first + 3 * finger
        parents += [wrist, base, base + 1]
    return parents


PARENTS: np.ndarray = np.array(
    [-1, 0, 0, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 9, 9, 12, 13, 14, 16, 17, 18, 19,
     15, 15, 15]
    + _hand_parents(20, 25) + _hand_parents(21, 40),
    dtype=np.int64,
)
BODY_PARENTS: np.ndarray = PARENTS[:NUM_BODY_JOINTS].copy()


def _mirror_name(name: str) -> str:
    if name.startswith("left_"):
        return "right_" + name[5:]
    if name.startswith("right_"):
        return "left_" + name[6:]
    return name


# MIRROR_PERMUTATION[i] is the joint that joint i becomes under a left/right mirror
MIRROR_PERMUTATION: np.ndarray = np.array([JOINT_INDEX[_mirror_name(n)] for n in JOINT_NAMES], dtype=np.int64)
BODY_MIRROR_PERMUTATION: np.ndarray = MIRROR_PERMUTATION[:NUM_BODY_JOINTS].copy()

# Mirroring about the body frame's sagittal plane (x = 0; x is the body's left) negates x of a
# position and turns a rotation vector (x, y, z) into (x, -y, -z).
_AXIS_ANGLE_MIRROR = np.array([1.0, -1.0, -1.0])
_POSITION_MIRROR = np.array([-1.0, 1.0, 1.0])


def joint_indices(names) -> np.ndarray:
    """Indices of SMPL-X joint names; a clear error for an unknown name."""
    try:
        return np.array([JOINT_INDEX[n] for n in names], dtype=np.int64)
    except KeyError as err:
        raise KeyError(f"unknown SMPL-X joint name {err.args[0]!r}") from None


def mirror_joint_rotations(axis_angle: np.ndarray, permutation: np.ndarray | None = None) -> np.ndarray:
    """Mirror per-joint local rotations (..., J, 3): swap left/right joints, reflect each rotation.

    J is 22 (body with pelvis), 21 (pose_body), 15 (one hand), 55 or 52; the joint order must be
    SMPL-X's. For a single hand, mirroring also turns it into the other hand's rotations.
    """
    axis_angle = np.asarray(axis_angle)
    count = axis_angle.shape[-2]
    if permutation is None:
        permutation = _default_permutation(count)
    return axis_angle[..., permutation, :] * _AXIS_ANGLE_MIRROR


def mirror_joint_positions(positions: np.ndarray, permutation: np.ndarray | None = None) -> np.ndarray:
    """Mirror joint positions (..., J, 3) given in the body frame (x = 0 is the mirror plane)."""
    positions = np.asarray(positions)
    if permutation is None:
        permutation = _default_permutation(positions.shape[-2])
    return positions[..., permutation, :] * _POSITION_MIRROR


def _default_permutation(count: int) -> np.ndarray:
    if count == NUM_JOINTS:
        return MIRROR_PERMUTATION
    if count == NUM_BODY_JOINTS:
        return BODY_MIRROR_PERMUTATION
    if count == NUM_BODY_JOINTS - 1:  # pose_body: joints 1..21
        return BODY_MIRROR_PERMUTATION[1:] - 1
    if count == 15:  # one hand: same finger order in both hands
        return np.arange(15)
    raise ValueError(f"cannot mirror {count} joints: expected 55, 22, 21 or 15 in SMPL-X order")
