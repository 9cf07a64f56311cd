"""FK and skinning agree with mannequin-x, torch and numpy agree, frames are as documented."""
import dataclasses
import math

import mannequin
import numpy as np
import pytest
import torch

from core.body import forward_kinematics as fk
from core.body import rotations as rot
from core.body import skeleton

torch.set_num_threads(1)
RNG = np.random.default_rng(3)


def mannequin_name(name):
    for side, prefix in (("left_", "L_"), ("right_", "R_")):
        if name.startswith(side):
            return prefix + name[len(side):].capitalize()
    return name.capitalize()


def random_parameters(batch):
    return (RNG.normal(size=(batch, 3)), RNG.normal(scale=0.6, size=(batch, 63)),
            RNG.normal(size=(batch, 3)), RNG.normal(scale=0.4, size=(batch, 90)))


def mannequin_pose(betas, root, body_pose, trans, hands):
    batch = len(root)
    return dict(shape=np.broadcast_to(betas, (batch, 10)).astype(np.float32), expression=np.zeros((batch, 10)),
                body_pose=body_pose.reshape(batch, 21, 3), head_pose=np.zeros((batch, 3, 3)),
                hand_pose=hands.reshape(batch, 30, 3), pelvis_rotation=root,
                global_rotation=np.zeros((batch, 3)), global_translation=trans)


@pytest.mark.parametrize("use_torch", [False, True])
def test_fk_and_vertices_match_mannequin(body, use_torch):
    betas = RNG.normal(size=10)
    root, body_pose, trans, hands = random_parameters(6)
    reference = mannequin.Mannequin("wooden", shape=betas.astype(np.float32), flat_hand_mean=True)
    pose = mannequin_pose(betas, root, body_pose, trans, hands)
    transforms = reference.joint_transforms(pose)
    args = (root, body_pose, trans, betas, hands)
    if use_torch:
        args = tuple(torch.tensor(a) for a in args)
    result = fk.forward_kinematics(body, *args, joints="all")
    positions, rotations = (np.asarray(x) for x in (result.positions, result.rotations))
    assert positions.shape == (6, 52, 3) and rotations.shape == (6, 52, 3, 3)
    index = [reference.joint_names.index(mannequin_name(n)) for n in result.joint_names]
    np.testing.assert_allclose(positions, transforms[:, index][..., :3, 3], atol=1e-5)
    np.testing.assert_allclose(rotations, transforms[:, index][..., :3, :3], atol=1e-5)
    vertices = np.asarray(fk.skin_vertices(body, *args))
    np.testing.assert_allclose(vertices, reference.vertices(pose), atol=1e-5)
    # the body-joint fast path gives the same first 22 joints
    fast = fk.forward_kinematics(body, *args[:4])
    np.testing.assert_allclose(np.asarray(fast.positions), positions[:, :22], atol=1e-12)


def test_vertex_subset_matches_full_mesh(body):
    root, body_pose, trans, hands = random_parameters(3)
    ids = RNG.choice(body.num_vertices, 50, replace=False)
    full = fk.skin_vertices(body, root, body_pose, trans, None, hands)
    part = fk.skin_vertices(body, root, body_pose, trans, None, hands, vertex_ids=ids)
    np.testing.assert_allclose(part, full[:, ids], atol=1e-12)


def test_torch_fk_is_differentiable_including_betas(body):
    root, body_pose, trans, _ = (torch.tensor(a, requires_grad=True) for a in random_parameters(4))
    betas = torch.zeros(4, 10, dtype=torch.float64, requires_grad=True)
    result = fk.forward_kinematics(body, root, body_pose, trans, betas)
    result.positions.square().sum().backward()
    for t in (root, body_pose, trans, betas):
        assert t.grad is not None and torch.isfinite(t.grad).all() and t.grad.abs().sum() > 0
    # a zero pose differentiates cleanly too (angle 0 is the common case)
    zero = torch.zeros(2, 63, dtype=torch.float64, requires_grad=True)
    fk.forward_kinematics(body, torch.zeros(2, 3, dtype=torch.float64), zero,
                          torch.zeros(2, 3, dtype=torch.float64)).positions.sum().backward()
    assert torch.isfinite(zero.grad).all()


def test_per_frame_betas_match_single_betas(body):
    root, body_pose, trans, _ = random_parameters(3)
    betas = RNG.normal(size=(3, 10))
    batched = fk.forward_kinematics(body, root, body_pose, trans, betas).positions
    for i in range(3):
        single = fk.forward_kinematics(body, root[i], body_pose[i], trans[i], betas[i]).positions
        np.testing.assert_allclose(batched[i], single, atol=1e-12)


def test_documented_frames(body):
    """Upright facing +y: head above pelvis, left hip at -x, toes ahead in +y; trans rule."""
    root = fk.upright_root_orient(0.0)
    np.testing.assert_allclose(rot.axis_angle_to_matrix(root), fk.UPRIGHT_FACING_Y, atol=1e-12)
    np.testing.assert_allclose(np.abs(root), [0, math.pi / math.sqrt(2), math.pi / math.sqrt(2)], atol=1e-9)
    trans = np.array([1.0, 2.0, 0.5])
    result = fk.forward_kinematics(body, root, np.zeros(63), trans)
    p = {n: result.positions[i] for i, n in enumerate(result.joint_names)}
    rest_pelvis = body.rest_joints()[0]
    np.testing.assert_allclose(p["pelvis"], trans + rest_pelvis, atol=1e-12)   # not rotated
    assert p["head"][2] > p["pelvis"][2] + 0.4
    assert p["left_hip"][0] < p["pelvis"][0] < p["right_hip"][0]
    assert p["left_foot"][1] > p["left_ankle"][1] + 0.05
    np.testing.assert_allclose(fk.facing_heading(root), 0.0, atol=1e-12)
    for heading in (0.3, -2.0, 3.0):
        np.testing.assert_allclose(fk.facing_heading(fk.upright_root_orient(heading)), heading, atol=1e-9)
    np.testing.assert_allclose(fk.pelvis_to_trans(body, fk.trans_to_pelvis(body, trans)), trans)
    # AMASS's usual standing orientation faces -y
    amass = fk.forward_kinematics(body, np.array([math.pi / 2, 0, 0]), np.zeros(63), np.zeros(3))
    j = {n: amass.positions[i] for i, n in enumerate(amass.joint_names)}
    assert j["left_foot"][1] < j["left_ankle"][1] - 0.05 and j["head"][2] > j["pelvis"][2]


def test_skeleton_tables():
    assert len(skeleton.JOINT_NAMES) == 55 and skeleton.JOINT_NAMES[:22] == skeleton.BODY_JOINT_NAMES
    assert skeleton.BODY_JOINT_NAMES[15] == "head" and skeleton.BODY_JOINT_NAMES[21] == "right_wrist"
    assert all(skeleton.PARENTS[j] < j for j in range(1, 55))
    assert skeleton.JOINT_NAMES[skeleton.PARENTS[skeleton.JOINT_INDEX["left_index1"]]] == "left_wrist"
    perm = skeleton.MIRROR_PERMUTATION
    np.testing.assert_array_equal(perm[perm], np.arange(55))
    for i, name in enumerate(skeleton.JOINT_NAMES):
        assert skeleton.JOINT_NAMES[perm[i]] == name.replace("left_", "@").replace("right_", "left_").replace("@", "right_")
    # the mirror keeps the hierarchy: the mirrored parent is the parent of the mirrored joint
    assert all(perm[skeleton.PARENTS[j]] == skeleton.PARENTS[perm[j]] for j in range(1, 55))
    with pytest.raises(KeyError, match="left_tail"):
        skeleton.joint_indices(["left_tail"])


def test_mirror_is_an_involution_and_mirrors_joints(body):
    root, body_pose, trans, hands = random_parameters(5)
    mirrored = fk.mirror_parameters(body, root, body_pose, trans, None, hands)
    twice = fk.mirror_parameters(body, *mirrored[:3], None, mirrored[3])
    for a, b in zip(twice, (root, body_pose, trans, hands)):
        np.testing.assert_allclose(a, b, atol=1e-12)
    # on a left/right symmetric rest skeleton the mirrored motion is the exact mirror image
    rest = body.rest_joints()
    symmetric = 0.5 * (rest + skeleton.mirror_joint_positions(rest, np.array(
        [body.joint_index(n) for n in np.array(skeleton.JOINT_NAMES)[skeleton.MIRROR_PERMUTATION[body.smplx_indices]]])))
    sym_body = dataclasses.replace(body, joint_rest_base=symmetric, joint_rest_dirs=np.zeros_like(body.joint_rest_dirs),
                                   cache={})
    original = fk.forward_kinematics(sym_body, root, body_pose, trans).positions
    mirror = fk.forward_kinematics(sym_body, *fk.mirror_parameters(sym_body, root, body_pose, trans)[:3]).positions
    expected = original[:, skeleton.BODY_MIRROR_PERMUTATION] * np.array([-1.0, 1, 1])
    np.testing.assert_allclose(mirror, expected, atol=1e-12)


def test_bad_shapes_are_named(body):
    with pytest.raises(ValueError, match="pose_body"):
        fk.forward_kinematics(body, np.zeros((2, 3)), np.zeros((2, 62)), np.zeros((2, 3)))
    with pytest.raises(ValueError, match="joints"):
        fk.forward_kinematics(body, np.zeros((2, 3)), np.zeros((2, 63)), np.zeros((2, 3)), joints="hands")
    with pytest.raises(ValueError, match="betas"):
        fk.forward_kinematics(body, np.zeros((2, 3)), np.zeros((2, 63)), np.zeros((2, 3)), betas=np.zeros(4))
