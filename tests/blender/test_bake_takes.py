"""Takes of a job: each bake is its own action named after the job and take, switching shows
another take, and accepting one (function or operator) keeps it, removes the job's other
takes, and is a single undo step that undo reverts."""
import bpy
import numpy as np
import pytest

from bake_support import armature_joints, clear_bake_data, core_data, expected_joints
from conftest import addon_module


@pytest.fixture
def baked_takes(addon, mocap_dir):
    """A character with three takes of job 'walk' (the clip, and the clip shifted 1 m and 2 m
    sideways so that each take shows visibly different motion) and one take of job 'other'."""
    clear_bake_data()
    bake = addon_module("blender_addon.bake")
    motion_io = addon_module("core.body.motion_io")
    data = core_data(mocap_dir)
    armature = bake.build_character(bpy.context, data["asset"], "Walker")
    for shift in (0.0, 1.0, 2.0):
        motion = motion_io.load_motion(data["clip"])
        motion.trans = motion.trans + np.array([shift, 0.0, 0.0])
        bake.bake_motion(armature, motion, start_frame=1, job="walk")
    bake.bake_motion(armature, motion_io.load_motion(data["clip"]), start_frame=1, job="other")
    bpy.context.view_layer.objects.active = armature
    yield bake, armature, data
    clear_bake_data()


def _pelvis_x(armature, frame=1):
    return armature_joints(armature, ["pelvis"], frame)[0, 0]


def test_each_take_is_its_own_action_and_switching_shows_it(baked_takes):
    bake, armature, data = baked_takes
    takes = bake.list_takes(armature, "walk")
    assert [a.name for a in takes] == ["walk take 1", "walk take 2", "walk take 3"]
    assert [a.name for a in bake.list_takes(armature)] == ["other take 1", "walk take 1", "walk take 2", "walk take 3"]
    assert all(a.use_fake_user for a in takes)  # takes not shown survive saving
    expected, _ = expected_joints(data["fk_clip"])
    for take, shift in zip(takes, (0.0, 1.0, 2.0)):
        bake.switch_take(armature, take)
        assert armature.animation_data.action == take
        assert _pelvis_x(armature) == pytest.approx(expected[0, 0, 0] + shift, abs=1e-3)
    result = bpy.ops.dimos.switch_take(action_name="walk take 1")
    assert result == {"FINISHED"} and armature.animation_data.action.name == "walk take 1"


def test_accepting_a_take_is_one_undo_step(baked_takes):
    bake, armature, _ = baked_takes
    bake.switch_take(armature, bpy.data.actions["walk take 3"])
    bpy.ops.ed.undo_push(message="Baked takes")
    bake.accept_take(armature, bpy.data.actions["walk take 2"])
    armature = bpy.data.objects["Walker"]
    assert [a.name for a in bake.list_takes(armature, "walk")] == ["walk take 2"]
    assert armature.animation_data.action.name == "walk take 2"
    assert bpy.data.actions["walk take 2"]["dimos_accepted"]
    assert "other take 1" in bpy.data.actions  # other jobs' takes are kept

    assert bpy.ops.ed.undo() == {"FINISHED"}
    armature = bpy.data.objects["Walker"]  # undo reloads the data: look everything up again
    assert [a.name for a in bake.list_takes(armature, "walk")] == ["walk take 1", "walk take 2", "walk take 3"]
    assert armature.animation_data.action.name == "walk take 3"
    assert not bpy.data.actions["walk take 2"]["dimos_accepted"]


def test_accept_operator_is_undone_by_one_undo(baked_takes):
    bake, armature, _ = baked_takes
    bpy.ops.ed.undo_push(message="Baked takes")
    assert bpy.ops.dimos.accept_take(action_name="walk take 1") == {"FINISHED"}
    assert [a.name for a in bake.list_takes(bpy.data.objects["Walker"], "walk")] == ["walk take 1"]
    bpy.ops.ed.undo()
    assert len(bake.list_takes(bpy.data.objects["Walker"], "walk")) == 3


def test_take_operators_refuse_what_is_not_a_take(baked_takes):
    bake, armature, _ = baked_takes
    plain = bpy.data.actions.new("not a take")
    before = armature.animation_data.action
    # an operator's error report reaches a Python caller as RuntimeError with the message
    with pytest.raises(RuntimeError, match="'not a take' is not a take of the active character"):
        bpy.ops.dimos.accept_take(action_name=plain.name)
    with pytest.raises(RuntimeError, match="'no such take' is not a take"):
        bpy.ops.dimos.switch_take(action_name="no such take")
    assert armature.animation_data.action == before
    with pytest.raises(ValueError, match="not a baked take"):
        bake.switch_take(armature, plain)


def test_takes_follow_a_renamed_character_and_keep_the_users_own_action(addon, mocap_dir):
    clear_bake_data()
    bake = addon_module("blender_addon.bake")
    data = core_data(mocap_dir)
    armature = bake.build_character(bpy.context, data["asset"], "Walker")
    own = bpy.data.actions.new("hand keyed")
    armature.animation_data_create()
    armature.animation_data.action = own
    bake.bake_motion(armature, addon_module("core.body.motion_io").load_motion(data["clip"]), job="walk")
    assert own.use_fake_user  # no longer shown, but kept when the .blend is saved
    armature.name = "Renamed"
    assert [a.name for a in bake.list_takes(armature)] == ["walk take 1"]
    clear_bake_data()
