"""Retargeting a source motion onto the SMPL-X body.

Only the directions of the source bones are kept: the SMPL-X body has its own bone lengths.
Two steps:
1. Analytic, per joint and frame: the global rotation of each joint is the rotation that takes
   its rest bone onto the source bone exactly, with the twist about the bone resolved from a
   second direction (TRIAD): the bend plane of the limb for hips and shoulders (so knees and
   elbows bend about their hinge axis, never sideways), the parent's hinge axis for knees,
   elbows and ankles, the hips line for the pelvis and the shoulder line for the chest.
2. The pelvis path: the source's hip-joint centre, scaled to the SMPL-X legs.
The analytic step reproduces the fitted bone directions to about 0.25 degrees on this mocap.
A torch refinement on joint positions (Adam on directions, pelvis path, knee/elbow hinge and
smoothness terms) was tried and measured: it only moved the fit away (to about 1 degree and
several cm on a synthetic round trip) at 40 times the cost, so there is none. Foot sliding is
removed afterwards by IK on the legs (core.mocap.feet).

The betas are the neutral shape (zeros): the sources give joint centres, not body surfaces, so
a shape fit would only chase bone-length ratios between four very different marker setups;
the motion model learns motion on one canonical body and the user's shape is applied at
generation time. Only the overall size is adapted: the pelvis path is scaled by the ratio of
SMPL-X's leg length to the source's, so step lengths and heights match the SMPL-X legs.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from core.body import rotations as rot
from core.body.forward_kinematics import forward_kinematics
from core.body.model import BodyModel
from core.body.skeleton import BODY_JOINT_NAMES, BODY_PARENTS
from core.metrics.motion_quality import bone_direction_error
from core.mocap.source import SourceMotion

J = {name: i for i, name in enumerate(BODY_JOINT_NAMES)}

# Bones whose direction the source gives (parent, child). Left out are the bones from the
# pelvis to the hips and from spine3 to the collars: where a skeleton puts its pelvis and
# clavicle joints differs between marker setups (the CMU 43-joint pelvis sits above the hip
# joints, SMPL-X's below them), so those directions mean different things. The hip line and the
# shoulder line fix the pelvis and chest instead (see analytic_rotations).
FITTED_BONES: tuple[tuple[str, str], ...] = tuple(
    (BODY_JOINT_NAMES[p], BODY_JOINT_NAMES[c]) for c, p in enumerate(BODY_PARENTS)
    if p >= 0 and not (BODY_JOINT_NAMES[p] == "spine3" and BODY_JOINT_NAMES[c].endswith("collar"))
    and not (BODY_JOINT_NAMES[p] == "pelvis" and BODY_JOINT_NAMES[c].endswith("hip")))
# Lines across the body that fix the twist of the pelvis and chest.

# Hinge axes in the SMPL-X rest (T-pose, body frame: x left, y up, z forward), as the direction
# of upper x lower bone when the joint flexes: knees bend the shin back, elbows bring the
# forearm forward.
_X, _Y, _Z = np.eye(3)
KNEE_HINGE = _X
ELBOW_HINGE = {"left": -_Y, "right": _Y}



@dataclass
class SmplxMotion:
    """SMPL-X parameters of a clip and the 22 body joints they give (Z-up world, metres)."""
    fps: float
    betas: np.ndarray        # (10,)
    root_orient: np.ndarray  # (T, 3)
    pose_body: np.ndarray    # (T, 63)
    trans: np.ndarray        # (T, 3)
    joints: np.ndarray       # (T, 22, 3)

    @property
    def n_frames(self) -> int:
        return int(self.trans.shape[0])


def rest_floor_heights(body: BodyModel, betas=None) -> dict[str, float]:
    """Height of each foot joint above the sole in the rest pose (what it is when planted)."""
    rest = body.rest_joints(betas)
    sole = float(body.rest_vertices(betas)[:, 1].min())
    return {n: float(rest[J[n], 1] - sole) for n in ("left_ankle", "right_ankle", "left_foot", "right_foot")}


def leg_length(rest: np.ndarray) -> float:
    legs = [np.linalg.norm(rest[J[f"{s}_knee"]] - rest[J[f"{s}_hip"]])
            + np.linalg.norm(rest[J[f"{s}_ankle"]] - rest[J[f"{s}_knee"]]) for s in ("left", "right")]
    return float(np.mean(legs))


# ---------------------------------------------------------------------- analytic step

def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.maximum(np.linalg.norm(v, axis=-1, keepdims=True), 1e-12)


def _frame(primary: np.ndarray, secondary: np.ndarray) -> np.ndarray:
    """Orthonormal frames (..., 3, 3), columns (e1, e2, e3): e1 along primary, e2 the part of
    secondary orthogonal to it."""
    e1 = _unit(primary)
    e2 = _unit(secondary - (secondary * e1).sum(-1, keepdims=True) * e1)
    return np.stack([e1, e2, np.cross(e1, e2)], axis=-1)


def triad(rest_primary, rest_secondary, target_primary, target_secondary) -> np.ndarray:
    """Rotation taking rest_primary exactly onto target_primary, and rest_secondary as close to
    target_secondary as that allows (the TRIAD attitude method)."""
    rest_primary, rest_secondary = np.broadcast_arrays(rest_primary, rest_secondary)
    f_rest = _frame(rest_primary, rest_secondary)
    f_target = _frame(target_primary, target_secondary)
    return f_target @ np.swapaxes(np.broadcast_to(f_rest, f_target.shape), -1, -2)


def shortest_arc(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Rotation (..., 3, 3) of smallest angle taking direction a onto direction b."""
    a, b = _unit(a), _unit(b)
    axis = np.cross(a, b)
    sin = np.linalg.norm(axis, axis=-1, keepdims=True)
    cos = (a * b).sum(-1, keepdims=True)
    angle = np.arctan2(sin, cos)
    fallback = np.cross(a, np.where(np.abs(a[..., :1]) < 0.9, _X, _Y))  # a == -b: any normal
    axis = np.where(sin > 1e-9, axis, fallback)
    return rot.axis_angle_to_matrix(_unit(axis) * angle)


def _bend_axis(upper: np.ndarray, lower: np.ndarray, fallback: np.ndarray, rest_upper: np.ndarray,
               rest_lower: np.ndarray, hinge: np.ndarray) -> np.ndarray:
    """World direction (T, 3) of a limb's hinge axis (knee or elbow) given its two target bones.

    The rest limb is not straight (SMPL-X's knees are slightly knock-kneed), so the hinge is not
    simply upper x lower: the hinge angle theta that gives the target bend is found first (from
    a table, the bend grows monotonically with theta), then the rotation that takes both rest
    bones, the lower one turned by theta, onto both targets; the hinge is where it takes the rest
    hinge. Where the limb is too straight to show its bend plane (10-30 degrees of bend), the
    answer is blended into `fallback`."""
    grid = np.linspace(0.0, 2.9, 300)
    turned = rot.axis_angle_to_matrix(grid[:, None] * hinge) @ rest_lower
    bend_of = np.arccos(np.clip(_unit(turned) @ _unit(rest_upper), -1.0, 1.0))
    top = int(np.argmax(bend_of))  # keep the monotonic part of the table
    bend = np.arccos(np.clip((_unit(upper) * _unit(lower)).sum(-1), -1.0, 1.0))
    theta = np.interp(bend, bend_of[: top + 1], grid[: top + 1])
    rest_turned = (rot.axis_angle_to_matrix(theta[:, None] * hinge) @ rest_lower[:, None])[..., 0]
    exact = triad(rest_upper, rest_turned, upper, lower) @ hinge
    weight = np.clip((np.degrees(bend) - 10.0) / 20.0, 0.0, 1.0)[..., None]
    return _unit(weight * exact + (1 - weight) * fallback)


def analytic_rotations(targets: np.ndarray, rest: np.ndarray) -> np.ndarray:
    """Global rotations (T, 22, 3, 3) that point each SMPL-X rest bone along the target bone.

    targets (T, 22, 3): the source points standing for the SMPL-X joints; rest (22, 3): SMPL-X
    rest joints (body frame). The foot, head and wrist joints have no bone to follow among the
    22 joints: they keep their parent's rotation.
    """
    n = targets.shape[0]
    g = np.zeros((n, 22, 3, 3))

    def bone(a, b, source=targets):
        return source[..., J[b], :] - source[..., J[a], :]

    def rest_bone(a, b):
        return rest[J[b]] - rest[J[a]]

    g[:, J["pelvis"]] = triad(rest_bone("right_hip", "left_hip"), rest_bone("pelvis", "spine1"),
                              bone("right_hip", "left_hip"), bone("pelvis", "spine1"))
    pelvis_x = g[:, J["pelvis"]] @ _X
    shoulder_line = _unit(bone("right_shoulder", "left_shoulder"))
    # The spine shares the twist between the hips and the shoulders.
    for joint, child, share in (("spine1", "spine2", 1 / 3), ("spine2", "spine3", 2 / 3)):
        lateral = _unit((1 - share) * pelvis_x + share * shoulder_line)
        g[:, J[joint]] = triad(rest_bone(joint, child), _X, bone(joint, child), lateral)
    g[:, J["spine3"]] = triad(rest_bone("spine3", "neck"), rest_bone("right_shoulder", "left_shoulder"),
                              bone("spine3", "neck"), shoulder_line)
    g[:, J["neck"]] = triad(rest_bone("neck", "head"), _X, bone("neck", "head"), g[:, J["spine3"]] @ _X)
    g[:, J["head"]] = g[:, J["neck"]]

    for side in ("left", "right"):
        hip, knee, ankle, foot = (f"{side}_{j}" for j in ("hip", "knee", "ankle", "foot"))
        g_pelvis = g[:, J["pelvis"]]
        thigh = bone(hip, knee)
        straight_leg = shortest_arc(g_pelvis @ rest_bone(hip, knee), thigh) @ g_pelvis @ KNEE_HINGE
        knee_axis = _bend_axis(thigh, bone(knee, ankle), straight_leg, rest_bone(hip, knee),
                               rest_bone(knee, ankle), KNEE_HINGE)
        g[:, J[hip]] = triad(rest_bone(hip, knee), KNEE_HINGE, thigh, knee_axis)
        g[:, J[knee]] = triad(rest_bone(knee, ankle), KNEE_HINGE, bone(knee, ankle), g[:, J[hip]] @ KNEE_HINGE)
        g[:, J[ankle]] = triad(rest_bone(ankle, foot), KNEE_HINGE, bone(ankle, foot), g[:, J[knee]] @ KNEE_HINGE)
        g[:, J[foot]] = g[:, J[ankle]]

        collar, shoulder, elbow, wrist = (f"{side}_{j}" for j in ("collar", "shoulder", "elbow", "wrist"))
        g[:, J[collar]] = triad(rest_bone(collar, shoulder), _Z, bone(collar, shoulder), g[:, J["spine3"]] @ _Z)
        g_collar = g[:, J[collar]]
        upper = bone(shoulder, elbow)
        hinge = ELBOW_HINGE[side]
        straight_arm = shortest_arc(g_collar @ rest_bone(shoulder, elbow), upper) @ g_collar @ hinge
        elbow_axis = _bend_axis(upper, bone(elbow, wrist), straight_arm, rest_bone(shoulder, elbow),
                                rest_bone(elbow, wrist), hinge)
        g[:, J[shoulder]] = triad(rest_bone(shoulder, elbow), hinge, upper, elbow_axis)
        g[:, J[elbow]] = triad(rest_bone(elbow, wrist), hinge, bone(elbow, wrist), g[:, J[shoulder]] @ hinge)
        g[:, J[wrist]] = g[:, J[elbow]]
    return g


def global_to_parameters(g: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(T, 22, 3, 3) global rotations -> root_orient (T, 3), pose_body (T, 63)."""
    parents = BODY_PARENTS
    local = np.swapaxes(g[:, parents[1:]], -1, -2) @ g[:, 1:]
    root_orient = rot.matrix_to_axis_angle(g[:, 0])
    pose_body = rot.matrix_to_axis_angle(local).reshape(g.shape[0], 63)
    return root_orient, pose_body


def scaled_hip_centre(source: SourceMotion, rest: np.ndarray, floor_heights: dict[str, float]) -> np.ndarray:
    """The source's hip-joint centre path scaled to the SMPL-X legs (T, 3), floor at 0.

    The hip centre rather than the pelvis joint is the anchor, because where the pelvis joint
    sits relative to the hips differs between skeletons. Heights are scaled above the planted
    ankle, since the ankle's height over the sole is not part of the leg."""
    scale = leg_length(rest) / source.leg_length
    centre = 0.5 * (source.targets[:, J["left_hip"]] + source.targets[:, J["right_hip"]])
    ankles = source.targets[:, [J["left_ankle"], J["right_ankle"]], 2]
    contacts = source.contacts[:, :2]
    planted = np.median(ankles[contacts]) if contacts.any() else np.percentile(ankles, 5)
    smplx_ankle = 0.5 * (floor_heights["left_ankle"] + floor_heights["right_ankle"])
    centre[:, :2] *= scale
    centre[:, 2] = (centre[:, 2] - planted) * scale + smplx_ankle
    return centre


def retarget(source: SourceMotion, body: BodyModel, betas: np.ndarray | None = None) -> SmplxMotion:
    """SMPL-X parameters reproducing the source's bone directions (no foot cleanup yet)."""
    betas = np.zeros(10) if betas is None else np.asarray(betas, dtype=np.float64)
    rest = body.rest_joints(betas)[:22]
    g = analytic_rotations(source.targets, rest)
    root_orient, pose_body = global_to_parameters(g)
    zero = np.zeros((source.n_frames, 3))
    posed = forward_kinematics(body, root_orient, pose_body, zero, betas).positions
    hip_centre = 0.5 * (posed[:, J["left_hip"]] + posed[:, J["right_hip"]])
    trans = scaled_hip_centre(source, rest, rest_floor_heights(body, betas)) - hip_centre
    joints = posed + trans[:, None, :]
    return SmplxMotion(fps=source.fps, betas=betas, root_orient=root_orient, pose_body=pose_body,
                       trans=trans, joints=joints)


def bone_errors(motion: SmplxMotion, source: SourceMotion) -> np.ndarray:
    """Angle (T, B) in degrees between each fitted SMPL-X bone and the source's."""
    return bone_direction_error(motion.joints, source.targets, BODY_JOINT_NAMES, FITTED_BONES)
