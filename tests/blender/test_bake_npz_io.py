"""AMASS-style SMPL-X .npz in and out: importing a file (operator and function) bakes it like
any take, exporting the take gives the parameters back, and damaged files or body assets are
refused with a message naming the file and the key, leaving the scene as it was."""
import bpy
import numpy as np
import pytest

from bake_support import bake, data  # fixtures
from conftest import addon_module

ANGLE_TOLERANCE_RAD = 1e-4
TRANS_TOLERANCE_M = 1e-5


def _rotation_gap(a, b) -> float:
    """Largest angle (radians) between rotation vectors a and b (..., 3), per joint."""
    rotations = addon_module("core.body.rotations")
    ra, rb = rotations.axis_angle_to_matrix(a), rotations.axis_angle_to_matrix(b)
    cos = (np.trace(np.swapaxes(ra, -1, -2) @ rb, axis1=-2, axis2=-1) - 1.0) / 2.0
    return float(np.arccos(np.clip(cos, -1.0, 1.0)).max())


def test_import_operator_and_export_round_trip(bake, data, tmp_path):
    motion_io = addon_module("core.body.motion_io")
    bake.build_character(bpy.context, data["asset_other"], "Walker")
    bpy.context.view_layer.objects.active = bpy.data.objects["Walker"]
    bpy.context.scene.frame_set(5)
    assert bpy.ops.dimos.import_motion_npz(filepath=str(data["clip_other"])) == {"FINISHED"}
    armature = bpy.data.objects["Walker"]
    action = armature.animation_data.action
    assert action.name == "clip_other take 1" and action["dimos_start_frame"] == 5

    out = tmp_path / "exported.npz"
    assert bpy.ops.dimos.export_motion_npz(filepath=str(out)) == {"FINISHED"}
    original, back = motion_io.load_motion(data["clip_other"]), motion_io.load_motion(out)
    assert back.num_frames == original.num_frames and back.fps == original.fps
    assert np.allclose(back.betas[:10], original.betas[:10], atol=1e-6)
    assert np.abs(back.trans - original.trans).max() < TRANS_TOLERANCE_M
    assert _rotation_gap(back.root_orient, original.root_orient) < ANGLE_TOLERANCE_RAD
    assert _rotation_gap(back.pose_body.reshape(-1, 21, 3), original.pose_body.reshape(-1, 21, 3)) < ANGLE_TOLERANCE_RAD
    # the file is AMASS-style: other SMPL-X tools read poses (T, 165) and these keys
    with np.load(out) as raw:
        assert raw["poses"].shape == (original.num_frames, 165)
        assert str(raw["surface_model_type"]) == "smplx"
        assert float(raw["mocap_frame_rate"]) == original.fps


def test_export_of_a_resampled_take_gives_the_scene_rate(bake, data, tmp_path):
    motion_io = addon_module("core.body.motion_io")
    rotations = addon_module("core.body.rotations")
    bpy.context.scene.render.fps = 60
    action = bake.import_motion_file(bpy.context, data["clip"], body_asset_path=data["asset"], start_frame=1)
    armature = bpy.data.objects["SMPLX"]
    path = bake.export_baked_motion(armature, action, tmp_path / "at60.npz")
    original, back = motion_io.load_motion(data["clip"]), motion_io.load_motion(path)
    assert back.fps == 60.0 and back.num_frames == 2 * original.num_frames - 1
    # every other frame of the 60 fps export is a frame of the 30 fps original
    assert np.abs(back.trans[::2] - original.trans).max() < TRANS_TOLERANCE_M
    assert _rotation_gap(back.pose_body[::2].reshape(-1, 21, 3), original.pose_body.reshape(-1, 21, 3)) < ANGLE_TOLERANCE_RAD
    # and the frames in between are halfway (slerp) between their neighbours
    mid = rotations.resample_axis_angle(original.pose_body.reshape(-1, 21, 3)[:2], [0.0, 1.0], [0.5])
    assert _rotation_gap(back.pose_body[1].reshape(21, 3), mid[0]) < ANGLE_TOLERANCE_RAD


def _damaged(tmp_path, source, name, change):
    with np.load(source) as archive:
        contents = {k: archive[k] for k in archive.files}
    change(contents)
    path = tmp_path / name
    with open(path, "wb") as handle:
        np.savez(handle, **contents)
    return path


DAMAGE = {
    "no_trans.npz": (lambda c: c.pop("trans"), "'trans'"),
    "no_rate.npz": (lambda c: c.pop("mocap_frame_rate"), "'mocap_frame_rate'"),
    "no_betas.npz": (lambda c: c.pop("betas"), "'betas'"),
    "no_pose.npz": (lambda c: [c.pop(k) for k in ("root_orient", "pose_body", "poses")], "'root_orient'"),
    "short_pose_body.npz": (lambda c: c.update(pose_body=c["pose_body"][:, :60]), "'pose_body'"),
    "frames_differ.npz": (lambda c: c.update(trans=c["trans"][:-3]), "'root_orient'"),
    "flat_trans.npz": (lambda c: c.update(trans=c["trans"].ravel()), "'trans'"),
    "text_rate.npz": (lambda c: c.update(mocap_frame_rate=np.array("thirty")), "'mocap_frame_rate'"),
}


@pytest.mark.parametrize("name", sorted(DAMAGE))
def test_bad_motion_files_name_the_file_and_key_and_change_nothing(bake, data, tmp_path, name):
    errors = addon_module("core.errors")
    change, key = DAMAGE[name]
    path = _damaged(tmp_path, data["clip"], name, change)
    objects, actions = set(bpy.data.objects.keys()), set(bpy.data.actions.keys())
    with pytest.raises(errors.InputError) as caught:
        bake.import_motion_file(bpy.context, path, body_asset_path=data["asset"])
    assert str(path) in str(caught.value) and key in str(caught.value)
    assert set(bpy.data.objects.keys()) == objects and set(bpy.data.actions.keys()) == actions
    # the operator shows the same message instead of a traceback
    with pytest.raises(RuntimeError, match=key):
        bpy.ops.dimos.import_motion_npz(filepath=str(path), body_asset=str(data["asset"]))
    assert set(bpy.data.objects.keys()) == objects and set(bpy.data.actions.keys()) == actions


def test_unreadable_or_missing_motion_files_are_refused(bake, data, tmp_path):
    errors = addon_module("core.errors")
    garbage = tmp_path / "garbage.npz"
    garbage.write_bytes(b"not a zip file at all")
    for path, words in ((garbage, "cannot be read"), (tmp_path / "absent.npz", "not found")):
        with pytest.raises(errors.InputError, match=words) as caught:
            bake.import_motion_file(bpy.context, path, body_asset_path=data["asset"])
        assert str(path) in str(caught.value)
    assert len(bpy.data.objects) == 0


def test_a_motion_for_another_body_shape_is_refused_by_a_character(bake, data):
    errors = addon_module("core.errors")
    armature = bake.build_character(bpy.context, data["asset"], "Walker")
    with pytest.raises(errors.InputError, match="betas"):
        bake.import_motion_file(bpy.context, data["clip_other"], armature=armature)
    assert armature.animation_data is None or armature.animation_data.action is None
    assert len(bpy.data.actions) == 0


@pytest.mark.parametrize("key", ["rest_joints", "skin_weights", "parents"])
def test_bad_body_assets_name_the_file_and_key(bake, data, tmp_path, key):
    errors = addon_module("core.errors")
    change = (lambda c: c.pop(key)) if key != "skin_weights" else (lambda c: c.update(skin_weights=c[key][:, :2]))
    path = _damaged(tmp_path, data["asset"], f"asset_without_{key}.npz", change)
    with pytest.raises(errors.ModelFileError) as caught:
        bake.build_character(bpy.context, path, "Broken")
    assert str(path) in str(caught.value) and f"'{key}'" in str(caught.value)
    assert "Broken" not in bpy.data.objects
    with pytest.raises(RuntimeError, match=key):
        bpy.ops.dimos.build_character(filepath=str(path))


def test_import_operator_needs_a_character_or_a_body_asset(bake, data):
    with pytest.raises(RuntimeError, match="Select an SMPL-X character"):
        bpy.ops.dimos.import_motion_npz(filepath=str(data["clip"]))
