"""Bakes a motion onto a character as an action: a rotation_quaternion channel per bone and
a location channel on the root bone, resampled to the scene's frame rate, first key at the
start frame (the current frame unless given).

Frames and math (details in docs/BAKE.md and core.body.blender_asset): the core turns the
motion into per-joint rotations R_j in the asset frame and the pelvis' offset from its rest
position. A Blender bone has its own rest orientation B_j (head-to-tail is its Y axis) and its
pose rotation acts in that frame, so the key is B_j^-1 R_j B_j, and the root's location key is
B_root^-1 (pelvis offset). Resampling commutes with that constant change of frame: the
rotations are slerped at the motion's rate first, then turned into bone keys."""
import bpy
import numpy as np

from ...core.body import blender_asset, rotations
from . import action_compat, character, takes
from .resample import resample_motion_channels

# Custom properties on a baked action: where it sits in the scene and what it came from,
# so that the export can give back the motion's own shape and frame rate.
PROP_START_FRAME = "dimos_start_frame"
PROP_FRAME_COUNT = "dimos_frame_count"
PROP_SCENE_FPS = "dimos_scene_fps"
PROP_MOTION_FPS = "dimos_motion_fps"
PROP_MOTION_BETAS = "dimos_motion_betas"
PROP_MOTION_GENDER = "dimos_motion_gender"
PROP_HANDS_GIVEN = "dimos_hands_given"


def scene_fps(scene: bpy.types.Scene) -> float:
    """Frames per second of `scene` (fps / fps_base, e.g. 29.97 for NTSC)."""
    return scene.render.fps / scene.render.fps_base


def bone_rest_matrices(armature: bpy.types.Object, joint_names) -> np.ndarray:
    """(J, 3, 3) armature-space rest rotation B_j of each joint's bone."""
    bones = armature.data.bones
    missing = [name for name in joint_names if name not in bones]
    if missing:
        raise ValueError(f"armature '{armature.name}' has no bones named {missing[:5]}")
    return np.array([[list(row) for row in bones[name].matrix_local.to_3x3()] for name in joint_names],
                    dtype=np.float64)


def write_take_action(armature: bpy.types.Object, joint_names, frames: np.ndarray, pose_quats: np.ndarray,
                      root_location: np.ndarray, name: str) -> bpy.types.Action:
    """A new action `name` with the given pose-bone keys at `frames`, assigned to `armature`."""
    action = action_compat.new_action(name)
    previous = action_compat.active_action(armature)
    if previous is not None and not takes.is_take(previous) and not previous.use_fake_user:
        # the user's own animation would have no user left and vanish on save
        previous.use_fake_user = True
    # assign first: on 4.4+ this creates the action's slot for the armature
    action_compat.assign_action(armature, action)
    for j, joint in enumerate(joint_names):
        path = f'pose.bones["{joint}"].rotation_quaternion'
        for axis in range(4):
            curve = action_compat.new_fcurve(action, armature, path, axis, joint)
            action_compat.write_keyframes(curve, frames, pose_quats[:, j, axis])
    root = joint_names[0]
    for axis in range(3):
        curve = action_compat.new_fcurve(action, armature, f'pose.bones["{root}"].location', axis, root)
        action_compat.write_keyframes(curve, frames, root_location[:, axis])
    return action


def bake_asset_pose(armature: bpy.types.Object, joint_rotations: np.ndarray, pelvis_offset: np.ndarray,
                    motion_fps: float, start_frame: int, name: str, scene=None) -> bpy.types.Action:
    """Bake asset-frame joint rotations (N, J, 3, 3) and pelvis offsets (N, 3) sampled at
    motion_fps (core.body.blender_asset.motion_to_asset_pose) as a new action `name` on
    `armature`, resampled to the scene's rate, first key at start_frame."""
    scene = scene or bpy.context.scene
    joint_names = character.joint_names_of(armature)
    quats = rotations.matrix_to_quaternion(joint_rotations)
    times, quats, offset = resample_motion_channels(quats, pelvis_offset, motion_fps, scene_fps(scene))
    pose_quats, root_location = blender_asset.bone_pose_keys(
        rotations.quaternion_to_matrix(quats), offset, bone_rest_matrices(armature, joint_names))
    for pose_bone in armature.pose.bones:
        pose_bone.rotation_mode = "QUATERNION"
    frames = start_frame + np.arange(len(times), dtype=np.float64)
    action = write_take_action(armature, joint_names, frames, pose_quats, root_location, name)
    action[PROP_START_FRAME] = int(start_frame)
    action[PROP_FRAME_COUNT] = int(len(frames))
    action[PROP_SCENE_FPS] = float(scene_fps(scene))
    action[PROP_MOTION_FPS] = float(motion_fps)
    return action


def bake_motion(armature: bpy.types.Object, motion, start_frame: int = None, name: str = None,
                job: str = "motion", take: int = None, scene=None) -> bpy.types.Action:
    """Bake a core.body.motion_io.Motion onto `armature` as take `take` of `job` (the next free
    take number when None), first key at start_frame (the scene's current frame when None).
    The action is named `name`, or after the job and take. Returns the new action, which is
    now the armature's active action. Raises core.errors.InputError when the motion's body
    shape is not the character's."""
    scene = scene or bpy.context.scene
    asset = character.skeleton_asset_of(armature)
    joint_rotations, pelvis_offset = blender_asset.motion_to_asset_pose(motion, asset)
    if start_frame is None:
        start_frame = scene.frame_current
    if take is None:
        take = takes.next_take_number(armature, job)
    action = bake_asset_pose(armature, joint_rotations, pelvis_offset, motion.fps, start_frame,
                             name or takes.take_action_name(job, take), scene)
    takes.tag_take(action, armature, job, take)
    action[PROP_MOTION_BETAS] = [float(b) for b in motion.betas]
    action[PROP_MOTION_GENDER] = motion.gender
    action[PROP_HANDS_GIVEN] = motion.pose_hand is not None
    return action
