"""The character and a baked real corpus clip on headless Blender: SMPL-X bones in the rest
pose of the asset's betas, a skinned body that follows them, world joint positions matching
the core's forward kinematics within 1 mm at the motion's own rate, after saving and
reloading the .blend, and a scene left as it was apart from what the bake adds."""
import bpy
import numpy as np
import pytest

from bake_support import armature_joints, bake, clear_bake_data, data, expected_joints  # bake, data: fixtures
from conftest import addon_module

TOLERANCE_M = 1e-3
START_FRAME = 12


def _baked_character(bake, data, name="Walker"):
    motion_io = addon_module("core.body.motion_io")
    armature = bake.build_character(bpy.context, data["asset"], name)
    bpy.context.scene.frame_set(START_FRAME)
    action = bake.bake_motion(armature, motion_io.load_motion(data["clip"]), job="walk")
    return armature, action


def _max_joint_error(armature, expected, names, frames) -> float:
    return max(np.abs(armature_joints(armature, names, START_FRAME + k) - expected[k]).max() for k in frames)


def test_character_has_smplx_bones_at_the_rest_joints_and_a_skinned_body(bake, data):
    blender_asset = addon_module("core.body.blender_asset")
    asset = blender_asset.load_body_asset(data["asset"])
    armature = bake.build_character(bpy.context, data["asset"], "Walker")
    bones = armature.data.bones
    assert sorted(b.name for b in bones) == sorted(asset.joint_names)
    assert {"pelvis", "left_hip", "spine1", "left_knee", "head", "right_wrist", "left_index1"} <= set(bones.keys())
    for j, name in enumerate(asset.joint_names):
        parent = asset.parents[j]
        assert (bones[name].parent.name if bones[name].parent else None) == (asset.joint_names[parent] if parent >= 0 else None)
        assert np.allclose(tuple(bones[name].head_local), asset.rest_joints[j], atol=1e-6)
    body = bpy.data.objects["Walker_body"]
    assert body.parent == armature
    assert [g.name for g in body.vertex_groups] == list(asset.joint_names)
    modifiers = [m for m in body.modifiers if m.type == "ARMATURE"]
    assert len(modifiers) == 1 and modifiers[0].object == armature
    assert len(body.data.vertices) == len(asset.vertices) and len(body.data.polygons) == len(asset.faces)
    # the skin: each vertex carries its top-4 weights in the joints' groups
    v = int(np.argmax(asset.skin_weights[:, 1]))  # a vertex shared by two joints
    weights = {body.vertex_groups[g.group].name: g.weight for g in body.data.vertices[v].groups}
    for k in range(4):
        if asset.skin_weights[v, k] > 0:
            assert weights[asset.joint_names[asset.skin_joints[v, k]]] == pytest.approx(asset.skin_weights[v, k], abs=1e-6)


def test_baked_clip_matches_core_forward_kinematics_within_a_millimetre(bake, data):
    armature, action = _baked_character(bake, data)
    expected, names = expected_joints(data["fk_clip"])
    assert action.name == "walk take 1"
    assert armature.animation_data.action == action
    assert action["dimos_frame_count"] == len(expected)  # 30 fps motion in a 30 fps scene
    assert tuple(action.frame_range) == (START_FRAME, START_FRAME + len(expected) - 1)
    assert _max_joint_error(armature, expected, names, range(len(expected))) < TOLERANCE_M
    # where the keys live: one rotation_quaternion channel per bone axis plus the root location
    count = 4 * len(names) + 3
    if bpy.app.version >= (4, 4, 0):  # slotted, layered actions (the only kind in 5.0)
        slot = armature.animation_data.action_slot
        assert slot is not None and slot.target_id_type == "OBJECT"
        bag = action.layers[0].strips[0].channelbag(slot)
        assert len(bag.fcurves) == count
        assert all(len(c.keyframe_points) == len(expected) for c in bag.fcurves)
    else:
        assert len(action.fcurves) == count
        assert all(len(c.keyframe_points) == len(expected) for c in action.fcurves)


def test_skinned_body_follows_the_core_skinning(bake, data):
    blender_asset = addon_module("core.body.blender_asset")
    motion_io = addon_module("core.body.motion_io")
    armature, _ = _baked_character(bake, data)
    asset = blender_asset.load_body_asset(data["asset"])
    rotations, offset = blender_asset.motion_to_asset_pose(motion_io.load_motion(data["clip"]), asset)
    body = bpy.data.objects["Walker_body"]
    for k in (0, 60):
        bpy.context.scene.frame_set(START_FRAME + k)
        mesh = body.evaluated_get(bpy.context.evaluated_depsgraph_get()).to_mesh()
        shown = np.empty(len(mesh.vertices) * 3, dtype=np.float32)
        mesh.vertices.foreach_get("co", shown)
        positions, world = blender_asset.asset_forward_kinematics(asset, rotations[k:k + 1], offset[k:k + 1])
        expected = blender_asset.asset_skin_vertices(asset, world, positions)[0]
        assert np.abs(shown.reshape(-1, 3) - expected).max() < TOLERANCE_M
        body.evaluated_get(bpy.context.evaluated_depsgraph_get()).to_mesh_clear()


def test_saved_and_reloaded_blend_shows_the_same_motion(bake, data, tmp_path):
    _baked_character(bake, data)
    expected, names = expected_joints(data["fk_clip"])
    path = tmp_path / "baked.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(path))
    clear_bake_data()
    bpy.ops.wm.open_mainfile(filepath=str(path))
    armature = bpy.data.objects["Walker"]
    assert armature.animation_data.action.name == "walk take 1"
    assert bake.is_character(armature)
    assert _max_joint_error(armature, expected, names, (0, 1, 45, 90, len(expected) - 1)) < TOLERANCE_M


def test_character_from_another_body_shape_matches_its_forward_kinematics(bake, data):
    expected, names = expected_joints(data["fk_clip_other"])
    action = bake.import_motion_file(bpy.context, data["clip_other"], body_asset_path=data["asset_other"],
                                     start_frame=START_FRAME, character_name="Other")
    armature = bpy.data.objects["Other"]
    assert action.name == "clip_other take 1"
    assert _max_joint_error(armature, expected, names, (0, 30, len(expected) - 1)) < TOLERANCE_M


def _snapshot(scene):
    """What the user set up: objects with transforms and actions, scene frame and rate."""
    objects = {o.name: (tuple(o.matrix_world.col[3]), o.animation_data.action.name if o.animation_data
                        and o.animation_data.action else None) for o in bpy.data.objects}
    return objects, scene.frame_current, scene.frame_start, scene.frame_end, scene.render.fps, \
        sorted(a.name for a in bpy.data.actions)


def test_bake_changes_nothing_of_the_scene_but_what_it_adds(bake, data, tmp_path):
    scene = bpy.context.scene
    cube = bpy.data.objects.new("UserCube", bpy.data.meshes.new("UserCube"))
    scene.collection.objects.link(cube)
    cube.location = (1.0, 2.0, 0.5)
    cube.keyframe_insert("location", frame=3)
    bpy.context.view_layer.objects.active = cube
    scene.frame_set(START_FRAME)
    before_objects, *before_scene = _snapshot(scene)
    armature, action = _baked_character(bake, data)
    after_objects, *after_scene = _snapshot(scene)
    assert set(after_objects) - set(before_objects) == {"Walker", "Walker_body"}
    assert {k: after_objects[k] for k in before_objects} == before_objects
    assert after_scene[:4] == before_scene[:4]                # frame, range and rate untouched
    assert set(after_scene[4]) - set(before_scene[4]) == {action.name}
    assert bpy.context.view_layer.objects.active == cube       # the user's active object stays
    # export only reads
    before_export = _snapshot(scene)
    bake.export_baked_motion(armature, action, tmp_path / "out.npz")
    assert _snapshot(scene) == before_export
