"""Foot locking for generated motion: planted feet stay exactly where they were put down.

The decoder regresses each primitive's frames, and regression leaves the feet creeping by a
millimetre or two per frame while they should be planted; an animator sees that as skating.
The training clips went through a contact cleanup after retargeting (core.mocap.feet), and
generated motion goes through the same one here, so the two are measured alike: contacts are
found with the same rule (a foot joint within 5 cm of a low percentile of its own height and
slower than 0.3 m/s), each
contact run is pinned where the foot was on average (a foot that creeps for seconds is
re-placed in small steps, and a raised heel stays raised), eased in and out, the body is lowered
where a pin is out of the leg's reach, and the legs reach the pins by two-bone IK.

Unlike the mocap cleanup, which re-solves every rotation from joint positions, only the leg
rotations (hips, knees, ankles) change here, each by the smallest rotation that carries its
bone onto the solved direction: the rest of the body keeps exactly what the model made (head
and wrist rotations, which joint positions alone do not determine, included).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from core.body import rotations as rot
from core.body.forward_kinematics import forward_kinematics
from core.body.model import BodyModel
from core.body.skeleton import BODY_JOINT_NAMES, BODY_PARENTS
from core.errors import InputError
from core.metrics.motion_quality import FOOT_JOINTS, detect_foot_contacts
from core.mocap.feet import FOOT_INDICES, contact_runs, floor_lift, foot_goals, planted_heights, reach_drop, solve_legs
from core.mocap.retarget import J, shortest_arc
from core.mocap.source import CONTACT_HEIGHT_M, CONTACT_SPEED_MS

# A planted foot of the decoder can creep slowly for seconds (a seated or standing body
# shuffling); pinning such a run at one point would tear the foot away from the leg. A run is
# cut where the foot has moved this far from where it was put down, and the foot moves to its
# next pin over a few free frames, like a small re-placement step.
REPLANT_DISTANCE_M = 0.06  # a pin at most ~3 cm from where the decoder had the foot
REPLANT_FRAMES = 4
# Mocap contacts are feet on the floor; a decoded "still and low" foot may be a raised heel.
# Feet within this height of planted are set down, higher ones only lowered by it.
LIFT_TOLERANCE_M = 0.02
FADE_IN_FRAMES = 5

LEG_CHAINS = {side: tuple(J[f"{side}_{j}"] for j in ("hip", "knee", "ankle", "foot")) for side in ("left", "right")}
LEG_JOINTS = [j for chain in LEG_CHAINS.values() for j in chain[:3]]   # the joints the lock rotates


@dataclass
class LockedMotion:
    """A motion (T frames, or B bodies of T frames) after foot locking; contacts (..., T, 4) in
    FOOT_JOINTS order."""
    trans: np.ndarray        # (T, 3)
    root_orient: np.ndarray  # (T, 3)
    pose_body: np.ndarray    # (T, 63)
    joints: np.ndarray       # (T, 22, 3)
    contacts: np.ndarray     # (T, 4) bool


def find_contacts(joints: np.ndarray, fps: float) -> np.ndarray:
    """Foot contacts (T, 4) of a motion by the rule the training clips were cleaned with (each
    foot joint's floor is a low percentile of its own height: a decoded foot that hovers a
    little is still a planted foot, and is then set down)."""
    return detect_foot_contacts(joints, fps, BODY_JOINT_NAMES, FOOT_JOINTS, height_threshold=CONTACT_HEIGHT_M,
                                speed_threshold=CONTACT_SPEED_MS)


def split_drifting_runs(track: np.ndarray, flags: np.ndarray, distance: float = REPLANT_DISTANCE_M,
                        gap: int = REPLANT_FRAMES) -> np.ndarray:
    """Contact flags (T,) of one foot joint with every run cut where the joint's ground position
    (track (T, 3)) has moved `distance` from the start of its piece, leaving `gap` free frames."""
    flags = flags.astype(bool).copy()
    for start, stop in contact_runs(flags, min_length=1):
        anchor = start
        while anchor < stop:
            far = np.flatnonzero(np.linalg.norm(track[anchor + 1:stop, :2] - track[anchor, :2], axis=-1) > distance)
            if not far.size:
                break
            cut = anchor + 1 + int(far[0])
            flags[cut:min(cut + gap, stop)] = False
            anchor = cut + gap
    return flags


def leg_rotations(glob: np.ndarray, before: np.ndarray, after: np.ndarray) -> np.ndarray:
    """Global rotations (T, 22, 3, 3) with each leg's hip, knee and ankle turned by the smallest
    rotation that takes its bone from the `before` joint positions onto the `after` ones.

    The bones keep their lengths in `after` (solve_legs guarantees it), so forward kinematics
    of the result puts the knees, ankles and toes where `after` has them."""
    glob = glob.copy()
    for hip, knee, ankle, foot in LEG_CHAINS.values():
        carried = np.broadcast_to(np.eye(3), glob.shape[:1] + (3, 3))  # what the parents' change did
        for joint, child in ((hip, knee), (knee, ankle), (ankle, foot)):
            bone = (carried @ (before[:, child] - before[:, joint])[..., None])[..., 0]
            turn = shortest_arc(bone, after[:, child] - after[:, joint]) @ carried
            glob[:, joint] = turn @ glob[:, joint]
            carried = turn
        glob[:, foot] = carried @ glob[:, foot]  # the toe joint keeps its local rotation
    return glob


def with_leg_rotations(pose_body: np.ndarray, glob: np.ndarray) -> np.ndarray:
    """pose_body (T, 63) with the local rotations of the hips, knees and ankles taken from the
    global rotations glob (T, 22, 3, 3); every other joint keeps its parameters untouched."""
    pose = pose_body.reshape(-1, 21, 3).copy()
    parents = np.asarray(BODY_PARENTS)[LEG_JOINTS]
    local = np.swapaxes(glob[:, parents], -1, -2) @ glob[:, LEG_JOINTS]
    pose[:, np.asarray(LEG_JOINTS) - 1] = rot.matrix_to_axis_angle(local)
    return pose.reshape(pose_body.shape)


def lock_feet(trans, root_orient, pose_body, betas, fps: float = 30.0, body: BodyModel | None = None,
              context: int = 0) -> LockedMotion:
    """Foot-locked copy of a motion: trans (T, 3), root_orient (T, 3), pose_body (T, 63)
    axis-angle, betas (10,), world coordinates with the floor at z = 0; or a batch of bodies,
    (B, T, ...) and betas (B, 10), locked in one pass (the result is batched the same way).

    The first `context` frames are ones the caller already has (a rollout's seed): a foot planted
    there stays where it is, vertical corrections fade in after them, and only the frames after
    them are returned, so the result continues the context without a jump."""
    trans = np.array(trans, dtype=np.float64)
    root_orient = np.asarray(root_orient, dtype=np.float64)
    pose_body = np.asarray(pose_body, dtype=np.float64)
    betas = np.asarray(betas, dtype=np.float64)
    single = trans.ndim == 2
    if single:
        trans, root_orient, pose_body, betas = trans[None], root_orient[None], pose_body[None], betas[None]
    b, n = trans.shape[:2]
    if (trans.shape != (b, n, 3) or root_orient.shape != (b, n, 3) or pose_body.shape != (b, n, 63)
            or betas.shape[0] != b):
        raise InputError(f"lock_feet: expected trans (T, 3), root_orient (T, 3), pose_body (T, 63), betas (10,) "
                         f"(or each with a batch in front); got {trans.shape}, {root_orient.shape}, "
                         f"{pose_body.shape}, {betas.shape}")
    if not 0 <= context < n:
        raise InputError(f"lock_feet: context of {context} frames for a motion of {n}")
    body = body or BodyModel.load()
    # forward kinematics of every frame of every body at once (one shared body when all are alike)
    one_body = bool((betas == betas[0]).all())
    frame_betas = betas[0] if one_body else np.repeat(betas, n, axis=0)
    kin = forward_kinematics(body, root_orient.reshape(-1, 3), pose_body.reshape(-1, 63), trans.reshape(-1, 3),
                             frame_betas)
    joints = np.asarray(kin.positions).reshape(b, n, 22, 3)
    keep = slice(context, None)
    if n - context < 2:
        out = LockedMotion(trans[:, keep], root_orient[:, keep].copy(), pose_body[:, keep].copy(), joints[:, keep],
                           np.zeros((b, n - context, 4), dtype=bool))
        return _unbatched(out) if single else out
    rests = body.rest_joints(betas)[:, :22]
    if one_body:   # planted heights need the body's rest mesh: build it once
        planted = np.repeat(planted_heights(body, betas[0])[None], b, axis=0)
    else:
        planted = np.stack([planted_heights(body, betas[i]) for i in range(b)])
    anchor = context - 1 if context else None
    # Vertical moves of the whole body fade in after the context, which the caller keeps as it is.
    fade = np.clip((np.arange(n) - (context - 1)) / FADE_IN_FRAMES, 0.0, 1.0) if context else np.ones(n)
    contacts = np.zeros((b, n, 4), dtype=bool)
    solved = joints.copy()
    for i in range(b):   # contact runs are a matter of each body's own time line
        contacts[i] = find_contacts(joints[i], fps)
        for k, joint in enumerate(FOOT_INDICES):
            contacts[i, :, k] = split_drifting_runs(joints[i, :, joint], contacts[i, :, k])
        goals = foot_goals(joints[i], contacts[i], planted[i], rests[i], lift_tolerance=LIFT_TOLERANCE_M,
                           anchor_frame=anchor)
        drop = fade * reach_drop(joints[i], goals, contacts[i], rests[i])
        trans[i, :, 2] -= drop
        joints[i, ..., 2] -= drop[:, None]
        solved[i] = solve_legs(joints[i], goals, rests[i])
    glob = leg_rotations(np.asarray(kin.rotations), joints.reshape(-1, 22, 3), solved.reshape(-1, 22, 3))
    pose_body = with_leg_rotations(pose_body.reshape(-1, 63), glob).reshape(b, n, 63)
    joints = np.asarray(forward_kinematics(body, root_orient.reshape(-1, 3), pose_body.reshape(-1, 63),
                                           trans.reshape(-1, 3), frame_betas).positions).reshape(b, n, 22, 3)
    for i in range(b):
        lift = fade * floor_lift(joints[i], planted[i])
        trans[i, :, 2] += lift
        joints[i, ..., 2] += lift[:, None]
    out = LockedMotion(trans[:, keep], root_orient[:, keep].copy(), pose_body[:, keep], joints[:, keep],
                       contacts[:, keep])
    return _unbatched(out) if single else out


def _unbatched(motion: LockedMotion) -> LockedMotion:
    return LockedMotion(*(getattr(motion, k)[0] for k in ("trans", "root_orient", "pose_body", "joints", "contacts")))


__all__ = ["LockedMotion", "find_contacts", "leg_rotations", "lock_feet", "split_drifting_runs", "with_leg_rotations"]
