"""Frame-rate resampling of a bake: a 30 fps corpus clip baked into 24 and 60 fps scenes
lands on the scene's frames from the current frame on, and at every frame the armature's
joints match the core's FK of the motion interpolated at that time (slerp per joint, linear
translation, computed independently with scipy in the core runtime)."""
import bpy
import numpy as np
import pytest

from bake_support import (CLIP_FPS, armature_joints, bake, core_data, expected_joints,  # bake: a fixture
                          frame_count)
from conftest import addon_module

TOLERANCE_M = 1e-3
START_FRAME = 7


@pytest.mark.parametrize("scene_fps", [24, 60])
def test_bake_resamples_a_30_fps_clip_to_the_scene_rate(bake, mocap_dir, scene_fps):
    data = core_data(mocap_dir)
    motion = addon_module("core.body.motion_io").load_motion(data["clip"])
    expected, names = expected_joints(data[f"fk_clip_{scene_fps}"])
    scene = bpy.context.scene
    scene.render.fps = scene_fps
    scene.frame_set(START_FRAME)
    armature = bake.build_character(bpy.context, data["asset"], "Walker")
    action = bake.bake_motion(armature, motion, job="walk")
    count = frame_count(motion.num_frames, CLIP_FPS, scene_fps)
    assert action["dimos_frame_count"] == count == len(expected)
    assert tuple(action.frame_range) == (START_FRAME, START_FRAME + count - 1)
    errors = [np.abs(armature_joints(armature, names, START_FRAME + k) - expected[k]).max()
              for k in range(count)]
    assert max(errors) < TOLERANCE_M


def test_resampled_times_cover_the_clip_without_extrapolating(bake):
    resample = addon_module("blender_addon.bake.resample")
    # 30 s at 30 fps: 900 samples spanning 29.967 s
    assert len(resample.scene_frame_times(900, 30.0, 24.0)) == 720      # last at 29.958 s
    assert len(resample.scene_frame_times(900, 30.0, 60.0)) == 1799     # last exactly at the end
    assert resample.scene_frame_times(900, 30.0, 60.0)[-1] == pytest.approx(899 / 30.0)
    assert len(resample.scene_frame_times(1, 30.0, 24.0)) == 1
    with pytest.raises(ValueError, match="positive"):
        resample.scene_frame_times(10, 0.0, 24.0)
    # NTSC scene rate: fps / fps_base
    scene = bpy.context.scene
    scene.render.fps, scene.render.fps_base = 30, 1.001
    assert bake.scene_fps(scene) == pytest.approx(29.97, abs=1e-3)
