"""Bakes motion onto a character as an action: a rotation_quaternion channel per bone and a
location channel on the root bone, resampled to the scene's frame rate, first key at the
given start frame.

Frames and math. The motion arrives as SMPL-X-style local joint rotations R_j (each in its
parent's frame, with every joint's rest frame aligned to the asset's Z-up world axes) and the
pelvis' world offset from its rest position. A Blender bone instead has its own rest
orientation B_j (head-to-tail is its Y axis), and its pose rotation acts in that frame: the
posed bone's armature-space rotation is P_j = P_parent B_parent^-1 B_j L_j. Requiring
P_j = G_j B_j (the bone turns with its joint, G_j the joint's global rotation) gives
L_j = B_j^-1 R_j B_j for every bone, root included; the root's location key is
B_root^-1 (pelvis offset), because the root's location also acts in its rest frame."""
import bpy
import numpy as np

from . import action_compat, takes
from .core_link import rotations
from .resample import resample_motion_channels


def scene_fps(scene: bpy.types.Scene) -> float:
    """Frames per second of `scene` (fps / fps_base, e.g. 29.97 for NTSC)."""
    return scene.render.fps / scene.render.fps_base


def _bone_rest_quaternions(armature: bpy.types.Object, joint_names: list) -> np.ndarray:
    """(J, 4) armature-space rest rotation B_j of each joint's bone."""
    bones = armature.data.bones
    missing = [name for name in joint_names if name not in bones]
    if missing:
        raise ValueError(f"armature '{armature.name}' has no bones named {missing[:5]}")
    matrices = np.array([[list(row)[:3] for row in bones[name].matrix_local.to_3x3()]
                         for name in joint_names], dtype=np.float64)
    return rotations.matrix_to_quaternion(matrices)


def make_hemisphere_continuous(quats: np.ndarray) -> np.ndarray:
    """Flip signs along axis 0 (time) so that consecutive quaternions have a positive dot
    product. q and -q are the same rotation, but Blender interpolates quaternion channels
    component by component: a sign jump between two keys would swing the bone the long way
    round at sub-frames and under motion blur."""
    quats = np.array(quats, dtype=np.float64, copy=True)
    if len(quats) < 2:
        return quats
    dots = np.sum(quats[1:] * quats[:-1], axis=-1)
    flips = np.cumprod(np.where(dots < 0.0, -1.0, 1.0), axis=0)
    quats[1:] *= flips[..., None]
    return quats


def bone_channels(armature: bpy.types.Object, joint_names: list, local_quats: np.ndarray,
                  pelvis_offset: np.ndarray) -> tuple:
    """Joint rotations R_j (N, J, 4) and pelvis offsets (N, 3) in the asset frame -> pose-bone
    rotation_quaternion keys L_j (N, J, 4) and root location keys (N, 3)."""
    rest = _bone_rest_quaternions(armature, joint_names)          # (J, 4)
    rest_inv = rotations.quaternion_conjugate(rest)
    pose = rotations.quaternion_multiply(rest_inv[None], rotations.quaternion_multiply(local_quats, rest[None]))
    root_rest = rotations.quaternion_to_matrix(rest[0])
    root_location = pelvis_offset @ root_rest                      # B_root^T @ offset, per row
    return make_hemisphere_continuous(pose), root_location


def write_take_action(armature: bpy.types.Object, joint_names: list, frames: np.ndarray,
                      pose_quats: np.ndarray, root_location: np.ndarray, name: str) -> bpy.types.Action:
    """A new action `name` with the given pose-bone keys at `frames`, assigned to `armature`."""
    action = action_compat.new_action(name)
    # assign first: on 4.4+ the action's slot is created for this armature
    action_compat.assign_action(armature, action)
    root = joint_names[0]
    for j, joint in enumerate(joint_names):
        path = f'pose.bones["{joint}"].rotation_quaternion'
        for axis in range(4):
            curve = action_compat.new_fcurve(action, armature, path, axis, joint)
            action_compat.write_keyframes(curve, frames, pose_quats[:, j, axis])
    for axis in range(3):
        curve = action_compat.new_fcurve(action, armature, f'pose.bones["{root}"].location', axis, root)
        action_compat.write_keyframes(curve, frames, root_location[:, axis])
    return action


def bake_channels(armature: bpy.types.Object, joint_names: list, local_quats: np.ndarray,
                  pelvis_offset: np.ndarray, motion_fps: float, start_frame: int, name: str,
                  scene: bpy.types.Scene = None) -> bpy.types.Action:
    """Bake joint rotations (N, J, 4) and pelvis offsets (N, 3) sampled at motion_fps as a new
    action `name` on `armature`, resampled to the scene's rate, first key at start_frame."""
    scene = scene or bpy.context.scene
    times, quats, offset = resample_motion_channels(local_quats, pelvis_offset, motion_fps, scene_fps(scene))
    frames = start_frame + np.arange(len(times), dtype=np.float64)
    pose_quats, root_location = bone_channels(armature, joint_names, quats, offset)
    for pose_bone in armature.pose.bones:
        pose_bone.rotation_mode = "QUATERNION"
    action = write_take_action(armature, joint_names, frames, pose_quats, root_location, name)
    action["dimos_start_frame"] = int(start_frame)
    action["dimos_frame_count"] = int(len(frames))
    action["dimos_scene_fps"] = float(scene_fps(scene))
    action["dimos_motion_fps"] = float(motion_fps)
    return action
