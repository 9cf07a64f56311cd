"""Foot cleanup after retargeting: planted feet stay put and no foot goes under the floor.

Bone lengths change in retargeting, so a foot that was planted in the source drifts on the
SMPL-X body. Each contact run of each foot joint (from the source contacts) is pinned where
the retargeted joint was on average during the run, at the joint's planted height (its height
above the sole in the rest pose), and eased in and out over a few frames around the run; every
foot joint is also kept at or above its planted height. The legs are then solved to reach the
pinned ankles and toes by two-bone IK in each leg's own bend plane (so the knee keeps bending
about its hinge), and the rotations are recovered with the same analytic solver that did the
retargeting, now on the SMPL-X joints themselves (exact, because the bone lengths are the
body's own). What IK cannot reach (an ankle pin beyond the stretched leg) is left as measured
residual sliding; what is left under the floor is lifted out with a smooth per-frame offset.
"""
from __future__ import annotations

import numpy as np
from scipy.ndimage import maximum_filter1d, uniform_filter1d

from core.body.forward_kinematics import forward_kinematics
from core.body.model import BodyModel
from core.metrics.motion_quality import FOOT_JOINTS
from core.mocap.retarget import J, SmplxMotion, analytic_rotations, global_to_parameters, rest_floor_heights
from core.mocap.source import SourceMotion

FOOT_INDICES = [J[n] for n in FOOT_JOINTS]
EASE_FRAMES = 4


def contact_runs(flags: np.ndarray, min_length: int = 2) -> list[tuple[int, int]]:
    """(start, stop) of each run of True in a 1-D bool array, runs shorter than min_length dropped."""
    padded = np.concatenate([[False], flags.astype(bool), [False]])
    edges = np.flatnonzero(np.diff(padded.astype(np.int8)))
    return [(int(a), int(b)) for a, b in zip(edges[::2], edges[1::2]) if b - a >= min_length]


def pin_offsets(track: np.ndarray, flags: np.ndarray, planted: float, ease: int = EASE_FRAMES,
                lift_tolerance: float | None = None, anchor_frame: int | None = None) -> np.ndarray:
    """Offsets (T, 3) that move a joint track (T, 3) onto one fixed ground point per contact run
    (the run's mean ground position), eased to zero over `ease` frames on either side of each run.
    A run through `anchor_frame` is pinned where the joint is at that frame instead, so a motion
    that continues earlier frames stays continuous with them.

    Height: with lift_tolerance None the joint is put at its planted height. Otherwise a joint
    up to lift_tolerance above it is put on it and one higher is lowered by lift_tolerance, frame
    by frame: a raised heel over a planted toe stays raised, a hovering foot is set down, and no
    joint moves more than lift_tolerance vertically."""
    n = track.shape[0]
    offset = np.zeros((n, 3))
    weight = np.zeros(n)
    for start, stop in contact_runs(flags):
        target = np.empty((stop - start, 3))
        anchored = anchor_frame is not None and start <= anchor_frame < stop
        target[:, :2] = track[anchor_frame, :2] if anchored else track[start:stop, :2].mean(axis=0)
        lift = track[start:stop, 2] - planted
        target[:, 2] = planted if lift_tolerance is None else planted + np.maximum(lift - lift_tolerance, 0.0)
        offset[start:stop] = target - track[start:stop]
        weight[start:stop] = 1.0
        for k in range(1, ease + 1):
            w = 1.0 - k / (ease + 1)
            for t, edge in ((start - k, start), (stop - 1 + k, stop - 1)):
                if 0 <= t < n and w > weight[t]:
                    offset[t] = w * offset[edge]
                    weight[t] = w
    return offset


def _two_bone(hip: np.ndarray, knee: np.ndarray, ankle_goal: np.ndarray, l1: float, l2: float) -> tuple[np.ndarray, np.ndarray]:
    """Knee (T, 3) and reached ankle (T, 3) for a hip and an ankle goal, the knee staying in the
    plane of hip, current knee and goal; a goal out of reach is approached along its line."""
    reach = ankle_goal - hip
    dist = np.linalg.norm(reach, axis=-1, keepdims=True)
    axis = reach / np.maximum(dist, 1e-9)
    d = np.clip(dist, abs(l1 - l2) + 1e-4, l1 + l2 - 1e-4)
    along = (l1 ** 2 - l2 ** 2 + d ** 2) / (2 * d)
    height = np.sqrt(np.maximum(l1 ** 2 - along ** 2, 0.0))
    bend = knee - hip
    bend = bend - (bend * axis).sum(-1, keepdims=True) * axis
    bend = bend / np.maximum(np.linalg.norm(bend, axis=-1, keepdims=True), 1e-9)
    return hip + along * axis + height * bend, hip + d * axis


def _agree_toe_pins(goals: np.ndarray, contacts: np.ndarray, rest: np.ndarray, side: str) -> None:
    """Make a side's toe and ankle goals agree with the foot's length, in place.

    Flat foot (both pinned): the toe goal is put at foot length from the ankle goal, and that
    point becomes the toe's pin for its whole run, so the toe does not jump when the heel lifts.
    Toe only (push-off): the ankle goal hangs off the toe pin at the foot's length."""
    ankle, foot = J[f"{side}_ankle"], J[f"{side}_foot"]
    k_ankle, k_toe = FOOT_INDICES.index(ankle), FOOT_INDICES.index(foot)
    length = float(np.linalg.norm(rest[foot] - rest[ankle]))

    def at_length(origin, towards):
        d = towards - origin
        return origin + length * d / np.maximum(np.linalg.norm(d, axis=-1, keepdims=True), 1e-9)

    flat = contacts[:, k_ankle] & contacts[:, k_toe]
    for start, stop in contact_runs(contacts[:, k_toe]):
        overlap = np.flatnonzero(flat[start:stop]) + start
        if overlap.size:
            pin = at_length(goals[overlap, ankle], goals[overlap, foot]).mean(axis=0)
            goals[start:stop, foot, :2] = pin[:2]
    toe_only = contacts[:, k_toe] & ~contacts[:, k_ankle]
    goals[toe_only, ankle] = at_length(goals[toe_only, foot], goals[toe_only, ankle])


def foot_goals(joints: np.ndarray, contacts: np.ndarray, planted: np.ndarray, rest: np.ndarray,
               lift_tolerance: float | None = None, anchor_frame: int | None = None) -> np.ndarray:
    """Where every joint should be (T, 22, 3): a copy of `joints` with each contact run of each
    foot joint pinned (eased in and out; heights as pin_offsets says), every foot joint at or
    above its planted height, and toe and ankle goals agreeing with the foot's length."""
    goals = joints.copy()
    for k, joint in enumerate(FOOT_INDICES):
        goals[:, joint] += pin_offsets(joints[:, joint], contacts[:, k], planted[k], lift_tolerance=lift_tolerance,
                                       anchor_frame=anchor_frame)
        goals[:, joint, 2] = np.maximum(goals[:, joint, 2], planted[k])
    for side in ("left", "right"):
        _agree_toe_pins(goals, contacts, rest, side)
    return goals


def reach_drop(joints: np.ndarray, goals: np.ndarray, contacts: np.ndarray, rest: np.ndarray,
               limit: float = 0.15) -> np.ndarray:
    """How far to lower the whole body per frame (T,), smoothly, so that every held ankle goal
    is within its leg's reach: pulling the ankle off its pin would make it slide."""
    drop = np.zeros(joints.shape[0])
    for side in ("left", "right"):
        hip, knee, ankle = (J[f"{side}_{j}"] for j in ("hip", "knee", "ankle"))
        reach = 0.995 * (np.linalg.norm(rest[knee] - rest[hip]) + np.linalg.norm(rest[ankle] - rest[knee]))
        r = goals[:, ankle] - joints[:, hip]
        flat = np.minimum(np.linalg.norm(r[:, :2], axis=-1), reach)
        need = -np.sqrt(reach ** 2 - flat ** 2) - r[:, 2]
        held = contacts[:, FOOT_INDICES.index(ankle)] | contacts[:, FOOT_INDICES.index(J[f"{side}_foot"])]
        drop = np.maximum(drop, np.where(held, need, 0.0))
    drop = np.clip(drop, 0.0, limit)
    if drop.any():
        drop = uniform_filter1d(maximum_filter1d(drop, size=9, mode="nearest"), size=9, mode="nearest")
    return drop


def solve_legs(joints: np.ndarray, goals: np.ndarray, rest: np.ndarray) -> np.ndarray:
    """A copy of `joints` with knees, ankles and toes moved so that the ankles and toes reach
    their goals as far as the legs (two-bone IK in each leg's bend plane) and feet allow."""
    joints = joints.copy()
    for side in ("left", "right"):
        hip, knee, ankle, foot = (J[f"{side}_{j}"] for j in ("hip", "knee", "ankle", "foot"))
        l1 = float(np.linalg.norm(rest[knee] - rest[hip]))
        l2 = float(np.linalg.norm(rest[ankle] - rest[knee]))
        l3 = float(np.linalg.norm(rest[foot] - rest[ankle]))
        new_knee, new_ankle = _two_bone(joints[:, hip], joints[:, knee], goals[:, ankle], l1, l2)
        toe_dir = goals[:, foot] - new_ankle
        toe_dir /= np.maximum(np.linalg.norm(toe_dir, axis=-1, keepdims=True), 1e-9)
        joints[:, knee], joints[:, ankle], joints[:, foot] = new_knee, new_ankle, new_ankle + l3 * toe_dir
    return joints


def planted_heights(body: BodyModel, betas) -> np.ndarray:
    """Height (4,) of each foot joint above the sole when planted, FOOT_JOINTS order."""
    heights = rest_floor_heights(body, betas)
    return np.array([heights[n] for n in FOOT_JOINTS])


def clean_feet(motion: SmplxMotion, source: SourceMotion, body: BodyModel) -> SmplxMotion:
    """A copy of `motion` with planted feet pinned and every foot joint above the floor."""
    betas = motion.betas
    rest = body.rest_joints(betas)[:22]
    planted = planted_heights(body, betas)
    trans = motion.trans.copy()
    joints = motion.joints.copy()
    contacts = source.contacts
    # Settle the clip on the floor first: planted joints at their planted heights.
    if contacts.any():
        drop = float(np.median((joints[:, FOOT_INDICES, 2] - planted)[contacts]))
        trans[:, 2] -= drop
        joints[..., 2] -= drop
    goals = foot_goals(joints, contacts, planted, rest)
    drop = reach_drop(joints, goals, contacts, rest)
    trans[:, 2] -= drop
    joints[..., 2] -= drop[:, None]   # the feet themselves stay where they were aimed
    joints = solve_legs(joints, goals, rest)
    root_orient, pose_body = global_to_parameters(analytic_rotations(joints, rest))
    joints = forward_kinematics(body, root_orient, pose_body, trans, betas).positions
    lift = floor_lift(joints, planted)
    trans[:, 2] += lift
    joints[..., 2] += lift[:, None]
    return SmplxMotion(fps=motion.fps, betas=betas, root_orient=root_orient, pose_body=pose_body,
                       trans=trans, joints=joints)


def floor_lift(joints: np.ndarray, planted: np.ndarray, radius: int = 4) -> np.ndarray:
    """Per-frame lift (T,) that puts every foot joint at or above its planted height, spread
    smoothly: a running maximum then a running mean of the same radius never falls below the
    depth it lifts at any frame."""
    depth = np.maximum((planted[None] - joints[:, FOOT_INDICES, 2]).max(axis=1), 0.0)
    if not depth.any():
        return depth
    widened = maximum_filter1d(depth, size=2 * radius + 1, mode="nearest")
    return uniform_filter1d(widened, size=2 * radius + 1, mode="nearest")
