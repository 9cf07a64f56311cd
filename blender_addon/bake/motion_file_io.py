"""AMASS-style SMPL-X .npz files in and out of Blender.

Import reads the file with core.body.motion_io (which names the file and the bad key on any
problem) and bakes it like any take. Export reads a baked take's keys back and inverts the
bake's frame changes (docs/BAKE.md):
    R_j = B_j L_j B_j^-1                   asset-frame joint rotation from the bone key L_j
    root_orient = R_pelvis C               (the asset's R_pelvis is R(root_orient) C^-1)
    local SMPL-X rotation = C^-1 R_j C     (j > 0)
    trans = A_pelvis + B_pelvis loc - J_pelvis      (pelvis world position minus its rest in
                                                     SMPL-X's body frame)
so that exporting an imported file gives its parameters back (at the scene's frame rate)."""
from pathlib import Path

import bpy
import numpy as np

from ...core import errors
from ...core.body import motion_io, rotations, skeleton
from . import action_compat, character, motion_bake


def import_motion_file(context, npz_path, armature=None, body_asset_path=None, start_frame: int = None,
                       job: str = None, character_name: str = "SMPLX") -> bpy.types.Action:
    """Bake the motion of an AMASS-style SMPL-X .npz onto `armature`, or onto a new character
    built from `body_asset_path` (an asset for the file's betas), starting at start_frame
    (the current frame when None). The take belongs to job `job` (default: the file's name).
    Returns the new action. Raises core.errors.InputError (file and key named) on a bad file.
    The file is read and checked before anything is added to the scene."""
    npz_path = Path(npz_path)
    motion = motion_io.load_motion(npz_path)
    if armature is None:
        if body_asset_path is None:
            raise errors.InputError(f"importing {npz_path}: give a character or a body asset to build one")
        armature = character.build_character(context, body_asset_path, character_name)
    return motion_bake.bake_motion(armature, motion, start_frame=start_frame, job=job or npz_path.stem,
                                   scene=context.scene)


def _baked_frames(action: bpy.types.Action) -> np.ndarray:
    if motion_bake.PROP_START_FRAME in action and motion_bake.PROP_FRAME_COUNT in action:
        start, count = action[motion_bake.PROP_START_FRAME], action[motion_bake.PROP_FRAME_COUNT]
    else:  # an action keyed by hand: every whole frame of its range
        first, last = action.frame_range
        start, count = int(round(first)), int(round(last)) - int(round(first)) + 1
    return start + np.arange(count, dtype=np.float64)


def _channel(curves: dict, path: str, index: int, frames: np.ndarray, where: str) -> np.ndarray:
    curve = curves.get((path, index))
    if curve is None:
        raise errors.InputError(f"{where}: no keys for {path}[{index}]")
    key_frames, values = action_compat.read_keyframes(curve)
    if len(key_frames) == len(frames) and np.allclose(key_frames, frames):
        return values
    # keys were edited (added, moved or deleted): sample the curve as Blender plays it
    return np.array([curve.evaluate(f) for f in frames])


def read_baked_motion(armature: bpy.types.Object, action: bpy.types.Action, scene=None):
    """The motion a baked take shows, as a core.body.motion_io.Motion at the take's scene
    frame rate (every whole frame of the bake). Reads only: nothing in the scene changes."""
    where = f"action '{action.name}' on '{armature.name}'"
    asset = character.skeleton_asset_of(armature)
    names = asset.joint_names
    frames = _baked_frames(action)
    curves = {(c.data_path, c.array_index): c for c in action_compat.action_fcurves(action, armature)}
    quats = np.stack([np.stack([_channel(curves, f'pose.bones["{n}"].rotation_quaternion', i, frames, where)
                                for i in range(4)], -1) for n in names], 1)          # (T, J, 4)
    location = np.stack([_channel(curves, f'pose.bones["{names[0]}"].location', i, frames, where)
                         for i in range(3)], -1)                                      # (T, 3)

    rest = motion_bake.bone_rest_matrices(armature, names)                            # (J, 3, 3)
    keys = rotations.quaternion_to_matrix(quats)
    joint_rot = rest[None] @ keys @ np.swapaxes(rest, -1, -2)[None]                   # R_j
    c = asset.frame_rotation
    local = c.T @ joint_rot @ c                                                       # SMPL-X L_j
    frames_count = len(frames)
    full = np.zeros((frames_count, skeleton.NUM_JOINTS, 3))
    full[:, skeleton.joint_indices(names)] = rotations.matrix_to_axis_angle(local)
    root_orient = rotations.matrix_to_axis_angle(joint_rot[:, 0] @ c)
    pelvis_world = asset.rest_joints[0] + location @ rest[0].T
    trans = pelvis_world - asset.rest_pelvis_body_frame
    present = set(skeleton.joint_indices(names).tolist())
    has = lambda indices: all(i in present for i in indices)  # noqa: E731
    fps = float(action.get(motion_bake.PROP_SCENE_FPS, motion_bake.scene_fps(scene or bpy.context.scene)))
    betas = np.array(list(action.get(motion_bake.PROP_MOTION_BETAS, asset.betas)), dtype=np.float64)
    gender = str(action.get(motion_bake.PROP_MOTION_GENDER, asset.gender))
    return motion_io.Motion(
        trans=trans, root_orient=root_orient, pose_body=full[:, 1:22].reshape(frames_count, 63),
        betas=betas, gender=gender, fps=fps,
        pose_hand=full[:, 25:55].reshape(frames_count, 90) if has(range(25, 55)) else None,
        pose_jaw=full[:, 22] if has([22]) else None,
        pose_eye=full[:, 23:25].reshape(frames_count, 6) if has([23, 24]) else None,
    )


def export_baked_motion(armature: bpy.types.Object, action: bpy.types.Action, npz_path) -> Path:
    """Write a baked take as an AMASS-style SMPL-X .npz; returns the path written."""
    return motion_io.save_motion(read_baked_motion(armature, action), npz_path)
