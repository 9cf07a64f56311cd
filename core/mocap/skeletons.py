"""Which source joint stands for which SMPL-X body joint, for each known mocap skeleton.

A map names, for every SMPL-X body joint that the source can place, either one source joint
or (for the spine, which has fewer joints in every source than SMPL-X's four) a chain of source
joints along which the SMPL-X joints are spread by SMPL-X's own rest proportions. The skeleton
of a file is recognised from its own hierarchy (the joint names it has), never from its folder.
"""
from __future__ import annotations

from dataclasses import dataclass

from core.errors import InputError
from core.mocap.bvh import Bvh


@dataclass(frozen=True)
class SkeletonMap:
    name: str
    # SMPL-X joint -> source joint (joints placed directly).
    joints: dict[str, str]
    # Source joints from the pelvis to the base of the neck; SMPL-X's spine1..3 are put along it.
    spine: tuple[str, ...]
    # Source joints that touch the floor when a foot is planted, per side (heel/ankle, toe).
    left_foot: tuple[str, str]
    right_foot: tuple[str, str]

    def required(self) -> set[str]:
        return set(self.joints.values()) | set(self.spine) | set(self.left_foot) | set(self.right_foot)


def _limbs(hip, knee, ankle, toe, collar, shoulder, elbow, wrist) -> dict[str, str]:
    """SMPL-X joint -> source joint for the limbs of both sides; arguments are (left, right)."""
    out = {}
    for side, k in (("left", 0), ("right", 1)):
        out.update({f"{side}_hip": hip[k], f"{side}_knee": knee[k], f"{side}_ankle": ankle[k],
                    f"{side}_foot": toe[k], f"{side}_shoulder": shoulder[k], f"{side}_elbow": elbow[k],
                    f"{side}_wrist": wrist[k]})
        if collar is not None:
            out[f"{side}_collar"] = collar[k]
    return out


SKELETONS: tuple[SkeletonMap, ...] = (
    # Bandai Namco Research Motion Dataset: 22 joints under joint_Root, every joint 6 channels.
    SkeletonMap(
        name="bandai",
        joints={"pelvis": "Hips", "neck": "Neck", "head": "Head",
                **_limbs(("UpperLeg_L", "UpperLeg_R"), ("LowerLeg_L", "LowerLeg_R"), ("Foot_L", "Foot_R"),
                         ("Toes_L", "Toes_R"), ("Shoulder_L", "Shoulder_R"), ("UpperArm_L", "UpperArm_R"),
                         ("LowerArm_L", "LowerArm_R"), ("Hand_L", "Hand_R"))},
        spine=("Hips", "Spine", "Chest", "Neck"),
        left_foot=("Foot_L", "Toes_L"), right_foot=("Foot_R", "Toes_R"),
    ),
    # CMU in the 43-joint MotionBuilder naming (hip, abdomen, chest, lCollar, lThigh, ...).
    SkeletonMap(
        name="cmu43",
        joints={"pelvis": "hip", "neck": "neck", "head": "head",
                **_limbs(("lThigh", "rThigh"), ("lShin", "rShin"), ("lFoot", "rFoot"),
                         ("lFoot_end", "rFoot_end"), ("lCollar", "rCollar"), ("lShldr", "rShldr"),
                         ("lForeArm", "rForeArm"), ("lHand", "rHand"))},
        spine=("hip", "abdomen", "chest", "neck"),
        left_foot=("lFoot", "lFoot_end"), right_foot=("rFoot", "rFoot_end"),
    ),
    # CMU 31-joint skeleton, BVH naming (Hips, LHipJoint, LeftUpLeg, ...). Its clavicle joint
    # sits at the neck base, so the collar bone direction is neck base -> shoulder.
    SkeletonMap(
        name="cmu31",
        joints={"pelvis": "Hips", "neck": "Spine1", "head": "Head",
                **_limbs(("LeftUpLeg", "RightUpLeg"), ("LeftLeg", "RightLeg"), ("LeftFoot", "RightFoot"),
                         ("LeftToeBase", "RightToeBase"), ("LeftShoulder", "RightShoulder"),
                         ("LeftArm", "RightArm"), ("LeftForeArm", "RightForeArm"), ("LeftHand", "RightHand"))},
        spine=("Hips", "Spine", "Spine1"),
        left_foot=("LeftFoot", "LeftToeBase"), right_foot=("RightFoot", "RightToeBase"),
    ),
    # The same CMU 31-joint skeleton with the ASF bone names (hip, lfemur, ltibia, ...).
    SkeletonMap(
        name="cmu31_asf",
        joints={"pelvis": "hip", "neck": "thorax", "head": "head",
                **_limbs(("lfemur", "rfemur"), ("ltibia", "rtibia"), ("lfoot", "rfoot"), ("ltoes", "rtoes"),
                         ("lclavicle", "rclavicle"), ("lhumerus", "rhumerus"), ("lradius", "rradius"),
                         ("lwrist", "rwrist"))},  # ASF bones are named after the bone that starts there
        spine=("hip", "lowerback", "upperback", "thorax"),
        left_foot=("lfoot", "ltoes"), right_foot=("rfoot", "rtoes"),
    ),
    # A skeleton already named like SMPL-X (files written from SMPL-X motion).
    SkeletonMap(
        name="smplx",
        joints={n: n for n in ("pelvis", "spine1", "spine2", "spine3", "neck", "head", "left_collar",
                               "right_collar")}
        | _limbs(("left_hip", "right_hip"), ("left_knee", "right_knee"), ("left_ankle", "right_ankle"),
                 ("left_foot", "right_foot"), None, ("left_shoulder", "right_shoulder"),
                 ("left_elbow", "right_elbow"), ("left_wrist", "right_wrist")),
        spine=("pelvis", "spine1", "spine2", "spine3", "neck"),
        left_foot=("left_ankle", "left_foot"), right_foot=("right_ankle", "right_foot"),
    ),
)


def detect_skeleton(bvh: Bvh) -> SkeletonMap:
    """The first known skeleton whose joints are all in the file; InputError otherwise."""
    names = set(bvh.joint_names)
    for skeleton in SKELETONS:
        if skeleton.required() <= names:
            return skeleton
    best = max(SKELETONS, key=lambda s: len(s.required() & names))
    missing = sorted(best.required() - names)
    raise InputError(f"{bvh.path}: unknown skeleton (closest is {best.name!r}, which also needs "
                     f"{', '.join(missing[:8])}{'...' if len(missing) > 8 else ''})")
