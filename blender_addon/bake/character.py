"""Builds the character: an SMPL-X armature in the body asset's rest pose (bones named after
the SMPL-X joints, heads at the rest joints of the asset's betas) and the skinned body mesh
parented to it (one vertex group per joint from the asset's skin weights, an Armature
modifier). The armature object sits at the world origin with no rotation, so armature space
is the asset's Z-up world frame and baked motion lands where the core put it."""
import uuid

import bpy
import numpy as np

from ...core import errors
from ...core.body.blender_asset import BodyAsset, load_body_asset

# Custom properties on the armature object: the parts of the body asset that the bake and
# the export need, kept in the .blend so that a saved file bakes and exports without the asset
# file it was built from.
PROP_ASSET = "dimos_body_asset"
PROP_JOINTS = "dimos_joint_names"
PROP_PARENTS = "dimos_parents"
PROP_REST_JOINTS = "dimos_rest_joints"
PROP_BETAS = "dimos_betas"
PROP_GENDER = "dimos_gender"
PROP_FRAME_ROTATION = "dimos_frame_rotation"
PROP_FRAME_OFFSET = "dimos_frame_offset"
PROP_RELAXED_HANDS = "dimos_relaxed_hand_pose"
PROP_SOURCE = "dimos_body_source"
PROP_CHARACTER_ID = "dimos_character_id"

# Bones shorter than this are deleted by Blender when leaving edit mode; leaf bones (no child
# to point at) get at least this length.
_MIN_BONE_LENGTH = 0.02


def _bone_tails(asset: BodyAsset) -> np.ndarray:
    """A tail per joint: towards its child (the first child, i.e. the main chain: pelvis to
    spine1, wrist to the middle of the hand), or along the parent's direction for leaves."""
    heads = asset.rest_joints
    tails = np.empty_like(heads)
    children = {j: [c for c in range(len(heads)) if asset.parents[c] == j] for j in range(len(heads))}
    for j in range(len(heads)):
        if children[j]:
            target = heads[children[j][0]] if len(children[j]) < 3 else heads[children[j]].mean(0)
            offset = target - heads[j]
        else:
            parent = asset.parents[j]
            offset = (heads[j] - heads[parent]) * 0.5 if parent >= 0 else np.array([0.0, 0.0, 0.1])
        length = np.linalg.norm(offset)
        if length < _MIN_BONE_LENGTH:
            offset = np.array([0.0, 0.0, _MIN_BONE_LENGTH]) if length < 1e-9 else offset * (_MIN_BONE_LENGTH / length)
        tails[j] = heads[j] + offset
    return tails


def _build_armature_data(context, name: str, asset: BodyAsset) -> bpy.types.Object:
    data = bpy.data.armatures.new(name)
    armature = bpy.data.objects.new(name, data)
    (context.collection or context.scene.collection).objects.link(armature)
    previous_active = context.view_layer.objects.active
    if context.object is not None and context.object.mode != "OBJECT":
        bpy.ops.object.mode_set(mode="OBJECT")
    context.view_layer.objects.active = armature
    bpy.ops.object.mode_set(mode="EDIT")
    try:
        tails = _bone_tails(asset)
        bones = []
        for j, joint in enumerate(asset.joint_names):
            bone = data.edit_bones.new(joint)
            bone.head = asset.rest_joints[j].tolist()
            bone.tail = tails[j].tolist()
            bone.roll = 0.0
            bone.use_connect = False
            if asset.parents[j] >= 0:
                bone.parent = bones[asset.parents[j]]
            bones.append(bone)
    finally:
        bpy.ops.object.mode_set(mode="OBJECT")
    if previous_active is not None and previous_active.name in context.view_layer.objects:
        context.view_layer.objects.active = previous_active
    for pose_bone in armature.pose.bones:
        pose_bone.rotation_mode = "QUATERNION"
    return armature


def _build_body_mesh(context, name: str, asset: BodyAsset, armature) -> bpy.types.Object:
    mesh = bpy.data.meshes.new(name)
    num_verts, num_faces = len(asset.vertices), len(asset.faces)
    mesh.vertices.add(num_verts)
    mesh.vertices.foreach_set("co", asset.vertices.astype(np.float32).ravel())
    mesh.loops.add(num_faces * 3)
    mesh.loops.foreach_set("vertex_index", asset.faces.astype(np.int32).ravel())
    mesh.polygons.add(num_faces)
    mesh.polygons.foreach_set("loop_start", np.arange(0, num_faces * 3, 3, dtype=np.int32))
    mesh.update(calc_edges=True)
    mesh.validate()
    mesh.polygons.foreach_set("use_smooth", np.ones(num_faces, dtype=bool))

    body = bpy.data.objects.new(name, mesh)
    (context.collection or context.scene.collection).objects.link(body)
    body.parent = armature
    groups = [body.vertex_groups.new(name=joint) for joint in asset.joint_names]
    # vertex_groups.add takes one weight for a list of vertices: batch every (joint, weight)
    # pair that recurs (most vertices are bound rigidly to one joint with weight 1).
    joints = asset.skin_joints.ravel()
    weights = asset.skin_weights.ravel().astype(np.float32)
    vertex = np.repeat(np.arange(num_verts), asset.skin_joints.shape[1])
    keep = weights > 0.0
    joints, weights, vertex = joints[keep], weights[keep], vertex[keep]
    order = np.lexsort((weights, joints))
    joints, weights, vertex = joints[order], weights[order], vertex[order]
    starts = np.flatnonzero(np.r_[True, (np.diff(joints) != 0) | (np.diff(weights) != 0)])
    ends = np.r_[starts[1:], len(joints)]
    for start, end in zip(starts, ends):
        groups[joints[start]].add(vertex[start:end].tolist(), float(weights[start]), "REPLACE")
    modifier = body.modifiers.new("Armature", "ARMATURE")
    modifier.object = armature
    modifier.use_vertex_groups = True
    return body


def build_character(context, body_asset_path, name: str = "SMPLX") -> bpy.types.Object:
    """Create the SMPL-X armature `name` and its skinned body `name`_body from the body
    asset file written by the core (core.body.blender_asset); returns the armature object."""
    asset = load_body_asset(body_asset_path)
    armature = _build_armature_data(context, name, asset)
    armature.data.display_type = "STICK"
    armature.show_in_front = True
    _store_asset(armature, asset, body_asset_path)
    # takes find their character by this id, so renaming the armature keeps its takes
    armature[PROP_CHARACTER_ID] = uuid.uuid4().hex
    _build_body_mesh(context, f"{armature.name}_body", asset, armature)
    return armature


def _floats(array) -> list:
    return [float(v) for v in np.asarray(array, dtype=np.float64).ravel()]


def _store_asset(armature, asset: BodyAsset, path) -> None:
    armature[PROP_ASSET] = str(path)
    armature[PROP_JOINTS] = list(asset.joint_names)
    armature[PROP_PARENTS] = [int(p) for p in asset.parents]
    armature[PROP_REST_JOINTS] = _floats(asset.rest_joints)
    armature[PROP_BETAS] = _floats(asset.betas)
    armature[PROP_GENDER] = asset.gender
    armature[PROP_FRAME_ROTATION] = _floats(asset.frame_rotation)
    armature[PROP_FRAME_OFFSET] = _floats(asset.frame_offset)
    armature[PROP_RELAXED_HANDS] = _floats(asset.relaxed_hand_pose)
    armature[PROP_SOURCE] = asset.source


def character_id(armature: bpy.types.Object) -> str:
    """The id that ties takes to this character (its name for characters without one)."""
    return str(armature.get(PROP_CHARACTER_ID, armature.name))


def is_character(obj) -> bool:
    """Whether `obj` is an SMPL-X armature built by build_character."""
    return obj is not None and obj.type == "ARMATURE" and PROP_JOINTS in obj and PROP_REST_JOINTS in obj


def joint_names_of(armature: bpy.types.Object) -> list:
    """The asset's joint order as stored on a built character."""
    return list(skeleton_asset_of(armature).joint_names)


def skeleton_asset_of(armature: bpy.types.Object) -> BodyAsset:
    """The body asset a character was built from, without its mesh (what the bake's
    conversions need: joints, rest pose, frame, betas and relaxed hands)."""
    if not is_character(armature):
        raise errors.InputError(f"object '{getattr(armature, 'name', armature)}' is not an SMPL-X character "
                                "built by DIMOS Director")
    names = tuple(str(n) for n in armature[PROP_JOINTS])
    count = len(names)
    empty = np.zeros((0, 4), dtype=np.int64)
    return BodyAsset(
        joint_names=names, parents=np.array(list(armature[PROP_PARENTS]), dtype=np.int64),
        rest_joints=np.array(list(armature[PROP_REST_JOINTS])).reshape(count, 3),
        vertices=np.zeros((0, 3)), faces=np.zeros((0, 3), dtype=np.int64), skin_joints=empty,
        skin_weights=np.zeros((0, 4)), betas=np.array(list(armature[PROP_BETAS])),
        gender=str(armature[PROP_GENDER]),
        frame_rotation=np.array(list(armature[PROP_FRAME_ROTATION])).reshape(3, 3),
        frame_offset=np.array(list(armature[PROP_FRAME_OFFSET])),
        relaxed_hand_pose=np.array(list(armature[PROP_RELAXED_HANDS])).reshape(30, 3),
        source=str(armature.get(PROP_SOURCE, "")),
    )
