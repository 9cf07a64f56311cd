"""A BVH clip turned into what retargeting needs: Z-up metres at 30 fps, the points that stand
for the 22 SMPL-X body joints, and where the feet are planted.

The up axis and the unit are judged from the skeleton itself: the up axis from how the body
stands (the rest pose where it is a standing pose, the frames otherwise), the unit from the
leg length, which for every adult lies within a factor of about 1.3 of 0.85 m while the common
units differ by factors of 2.5 or more.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from core.body.skeleton import BODY_JOINT_NAMES
from core.errors import InputError
from core.metrics.motion_quality import FOOT_JOINTS, detect_foot_contacts
from core.mocap.bvh import Bvh
from core.mocap.skeletons import SkeletonMap, detect_skeleton

TARGET_FPS = 30.0

# Metres per file unit. "cmu_asf" is the CMU ASF length unit, 1/0.45 inch.
UNITS = {"m": 1.0, "cm": 0.01, "mm": 0.001, "inch": 0.0254, "cmu_asf": 0.0254 / 0.45}
TYPICAL_LEG_M = 0.85  # hip joint to ankle joint of an adult

# Foot contact in the source: near the planted height and slower than this.
CONTACT_HEIGHT_M = 0.05
CONTACT_SPEED_MS = 0.3

@dataclass
class SourceMotion:
    """A source clip in Z-up metres at TARGET_FPS, floor at z = 0."""
    name: str
    skeleton: str                 # SkeletonMap.name
    fps: float
    joint_names: list[str]        # every source joint (End Sites included)
    parents: np.ndarray
    positions: np.ndarray         # (T, Js, 3) every source joint
    targets: np.ndarray           # (T, 22, 3) the point standing for each SMPL-X body joint
    contacts: np.ndarray          # (T, 4) bool, FOOT_JOINTS order
    unit: str
    up_axis: str                  # e.g. "+y"
    leg_length: float             # metres, hip to ankle, mean of both sides

    @property
    def n_frames(self) -> int:
        return int(self.positions.shape[0])


def _axis_name(vector: np.ndarray) -> str:
    k = int(np.argmax(np.abs(vector)))
    return ("+" if vector[k] > 0 else "-") + "xyz"[k]


def _snap_to_axis(vector: np.ndarray) -> np.ndarray:
    k = int(np.argmax(np.abs(vector)))
    out = np.zeros(3)
    out[k] = np.sign(vector[k])
    return out


def detect_up_axis(bvh: Bvh, positions: np.ndarray, skeleton: SkeletonMap) -> np.ndarray:
    """Signed coordinate axis (3,) pointing up in the file.

    The rest pose is used where it is a standing pose (head and ankles on opposite sides of the
    pelvis along one axis: CMU's T-pose); otherwise (Bandai's rest pose has every bone along
    its local x) the median over frames of the ankles-to-neck direction.
    """
    index = {n: i for i, n in enumerate(bvh.joint_names)}
    neck, pelvis = index[skeleton.joints["neck"]], index[skeleton.joints["pelvis"]]
    ankles = [index[skeleton.joints["left_ankle"]], index[skeleton.joints["right_ankle"]]]

    def up_of(pos):
        up = pos[..., neck, :] - pos[..., pelvis, :]
        down = pos[..., ankles, :].mean(axis=-2) - pos[..., pelvis, :]
        return up, down

    def unit(v):
        return v / max(float(np.linalg.norm(v)), 1e-12)

    rest = bvh.rest_positions()
    rest_up = unit(rest[neck] - rest[pelvis])
    rest_legs = [unit(rest[a] - rest[pelvis]) for a in ankles]
    if all(float(rest_up @ leg) < -0.9 for leg in rest_legs):
        axis = _snap_to_axis(rest_up)
        if float(rest_up @ axis) > 0.9:
            return axis
    up, down = up_of(positions)
    direction = up - down
    direction /= np.maximum(np.linalg.norm(direction, axis=-1, keepdims=True), 1e-12)
    median = np.median(direction, axis=0)
    if np.linalg.norm(median) < 0.5:
        raise InputError(f"{bvh.path}: cannot tell which way is up (the body is never upright)")
    return _snap_to_axis(median)


def to_z_up(up: np.ndarray) -> np.ndarray:
    """Proper rotation (3, 3) taking the signed axis `up` to +z."""
    other = np.eye(3)[[k for k in range(3) if up[k] == 0][0]]
    return np.stack([other, np.cross(up, other), up])  # rows: new x, y, z


def detect_unit(leg_length_file_units: float, path: str) -> tuple[str, float]:
    """The unit whose metre factor makes the leg closest (in ratio) to an adult's."""
    if not leg_length_file_units > 0:
        raise InputError(f"{path}: the legs have zero length; cannot judge the unit")
    name = min(UNITS, key=lambda u: abs(np.log(leg_length_file_units * UNITS[u] / TYPICAL_LEG_M)))
    return name, UNITS[name]


def _chain_points(chain_positions: np.ndarray, fractions: np.ndarray) -> np.ndarray:
    """Points (T, K, 3) at arc-length `fractions` (K,) along a polyline (T, N, 3)."""
    segment = np.linalg.norm(np.diff(chain_positions, axis=1), axis=-1)         # (T, N-1)
    cumulative = np.concatenate([np.zeros((segment.shape[0], 1)), np.cumsum(segment, axis=1)], axis=1)
    total = np.maximum(cumulative[:, -1:], 1e-12)
    out = np.empty((chain_positions.shape[0], len(fractions), 3))
    for k, f in enumerate(fractions):
        s = f * total[:, 0]
        i = np.clip((cumulative <= s[:, None]).sum(axis=1) - 1, 0, segment.shape[1] - 1)
        rows = np.arange(len(s))
        t = (s - cumulative[rows, i]) / np.maximum(segment[rows, i], 1e-12)
        out[:, k] = chain_positions[rows, i] + t[:, None] * (chain_positions[rows, i + 1] - chain_positions[rows, i])
    return out


def leading_jump(positions: np.ndarray, fps: float, within_s: float = 1.0, speed: float = 10.0) -> int:
    """First frame after a jump in the first second (some joint faster than `speed` m/s), or 0.

    Some files start with a calibration pose (CMU's T-pose frame) that the motion jumps away
    from; those frames are not motion and are cut."""
    step = np.linalg.norm(np.diff(positions[: int(within_s * fps) + 1], axis=0), axis=-1).max(axis=1)
    jumps = np.flatnonzero(step * fps > speed)
    return int(jumps[-1]) + 1 if jumps.size else 0


def spine_fractions(rest_joints: np.ndarray) -> np.ndarray:
    """Where SMPL-X's spine1, spine2, spine3 lie along pelvis..neck, by rest length (3,)."""
    chain = [BODY_JOINT_NAMES.index(n) for n in ("pelvis", "spine1", "spine2", "spine3", "neck")]
    lengths = np.linalg.norm(np.diff(rest_joints[chain], axis=0), axis=-1)
    return np.cumsum(lengths)[:3] / lengths.sum()


def load_source_motion(bvh: Bvh, rest_joints: np.ndarray, name: str | None = None,
                       fps: float = TARGET_FPS) -> SourceMotion:
    """Resample (slerp), turn to Z-up metres with the floor at 0, place SMPL-X's joints on the
    source skeleton and detect foot contacts. `rest_joints` (22, 3): SMPL-X rest joints."""
    skeleton = detect_skeleton(bvh)
    if bvh.n_frames < 2:
        raise InputError(f"{bvh.path}: only {bvh.n_frames} frame(s); need a motion")
    raw, _ = bvh.resampled_kinematics(fps)
    index = {n: i for i, n in enumerate(bvh.joint_names)}
    up = detect_up_axis(bvh, raw, skeleton)
    rotation = to_z_up(up)

    def leg(side):
        hip, knee, ankle = (raw[:, index[skeleton.joints[f"{side}_{j}"]]] for j in ("hip", "knee", "ankle"))
        return np.median(np.linalg.norm(knee - hip, axis=-1) + np.linalg.norm(ankle - knee, axis=-1))

    leg_units = 0.5 * (leg("left") + leg("right"))
    unit, scale = detect_unit(leg_units, bvh.path)
    positions = np.einsum("ab,fjb->fja", rotation * scale, raw)
    positions = positions[leading_jump(positions, fps):]

    targets = np.full((positions.shape[0], len(BODY_JOINT_NAMES), 3), np.nan)
    for smplx_name, source_name in skeleton.joints.items():
        targets[:, BODY_JOINT_NAMES.index(smplx_name)] = positions[:, index[source_name]]
    spine = positions[:, [index[n] for n in skeleton.spine]]
    for k, point in enumerate(_chain_points(spine, spine_fractions(rest_joints)).transpose(1, 0, 2)):
        joint = ("spine1", "spine2", "spine3")[k]
        if skeleton.joints.get(joint) is None:
            targets[:, BODY_JOINT_NAMES.index(joint)] = point
    if np.isnan(targets).any():
        missing = [BODY_JOINT_NAMES[j] for j in np.flatnonzero(np.isnan(targets).any(axis=(0, 2)))]
        raise InputError(f"{bvh.path}: skeleton {skeleton.name!r} places no point for {', '.join(missing)}")

    # Floor: where the lowest foot joint is when planted (low percentile, robust to a glitch).
    feet = [BODY_JOINT_NAMES.index(n) for n in FOOT_JOINTS]
    lowest = targets[:, feet, 2].min(axis=1)
    floor = float(np.percentile(lowest, 2))
    positions[..., 2] -= floor
    targets[..., 2] -= floor
    contacts = detect_foot_contacts(targets, fps, BODY_JOINT_NAMES, FOOT_JOINTS,
                                    height_threshold=CONTACT_HEIGHT_M, speed_threshold=CONTACT_SPEED_MS)
    return SourceMotion(name=name or bvh.path, skeleton=skeleton.name, fps=fps, joint_names=list(bvh.joint_names),
                        parents=bvh.parents.copy(), positions=positions, targets=targets, contacts=contacts,
                        unit=unit, up_axis=_axis_name(up), leg_length=float(leg_units * scale))
