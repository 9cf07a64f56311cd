"""The Blender body asset: frame, size, reader errors, and bone keys that reproduce FK."""
import numpy as np
import pytest

from core.body import blender_asset as ba
from core.body import forward_kinematics as fk
from core.body import rotations as rot
from core.body.model import BodyModel
from core.body.motion_io import Motion
from core.errors import InputError, ModelFileError

RNG = np.random.default_rng(5)
BETAS = np.array([0.8, -0.5, 0.3, 0, 0, 0.2, 0, 0, 0, -0.4])


@pytest.fixture(scope="module")
def asset_path(tmp_path_factory):
    return ba.export_body_asset(BETAS, tmp_path_factory.mktemp("asset") / "body.npz")


@pytest.fixture(scope="module")
def asset(asset_path):
    return ba.load_body_asset(asset_path)


def test_asset_is_small_and_standing_facing_plus_y(asset_path, asset):
    assert asset_path.stat().st_size < 3e6
    assert len(asset.joint_names) == 52 and asset.joint_names[0] == "pelvis"
    assert asset.vertices.shape == (24256, 3) and asset.skin_joints.shape == (24256, 4)
    np.testing.assert_allclose(asset.skin_weights.sum(1), 1.0, atol=1e-5)
    assert abs(asset.vertices[:, 2].min()) < 1e-6                    # soles on the floor
    np.testing.assert_allclose(asset.rest_joints[0, :2], 0.0, atol=1e-6)  # pelvis above the origin
    j = {n: asset.rest_joints[i] for i, n in enumerate(asset.joint_names)}
    assert j["head"][2] > 1.3 and j["left_hip"][0] < 0 < j["right_hip"][0]
    assert j["left_foot"][1] > j["left_ankle"][1]                    # toes point +y
    np.testing.assert_allclose(asset.betas, BETAS, atol=1e-6)


def random_motion(frames=5, hands=True):
    return Motion(trans=RNG.normal(size=(frames, 3)), root_orient=RNG.normal(size=(frames, 3)),
                  pose_body=RNG.normal(scale=0.5, size=(frames, 63)), betas=BETAS,
                  pose_hand=RNG.normal(scale=0.3, size=(frames, 90)) if hands else None)


def test_asset_pose_reproduces_fk_and_skinning(asset):
    body = BodyModel.load()
    motion = random_motion()
    rotations, offset = ba.motion_to_asset_pose(motion, asset)
    positions, world = ba.asset_forward_kinematics(asset, rotations, offset)
    reference = fk.forward_kinematics(body, motion.root_orient, motion.pose_body, motion.trans, BETAS,
                                      motion.pose_hand, joints="all")
    assert reference.joint_names == asset.joint_names
    np.testing.assert_allclose(positions, reference.positions, atol=1e-5)
    # D_j = G_j C^T: the joint's world rotation relative to its rest orientation in the asset
    np.testing.assert_allclose(world, reference.rotations @ ba.UPRIGHT_FACING_Y.T, atol=1e-9)
    mesh = ba.asset_skin_vertices(asset, world, positions)
    expected = fk.skin_vertices(body, motion.root_orient, motion.pose_body, motion.trans, BETAS, motion.pose_hand)
    np.testing.assert_allclose(mesh, expected, atol=2e-5)


def test_missing_hands_use_the_relaxed_hand(asset):
    motion = random_motion(hands=False)
    relaxed, _ = ba.motion_to_asset_pose(motion, asset)
    flat, _ = ba.motion_to_asset_pose(motion, asset, hands="flat")
    c = ba.UPRIGHT_FACING_Y
    i = asset.joint_names.index("left_index1")
    expected = c @ rot.axis_angle_to_matrix(asset.relaxed_hand_pose[0]) @ c.T
    np.testing.assert_allclose(relaxed[:, i], np.broadcast_to(expected, relaxed[:, i].shape), atol=1e-6)
    np.testing.assert_allclose(flat[:, i], np.broadcast_to(np.eye(3), flat[:, i].shape), atol=1e-12)


def test_bone_keys_drive_a_blender_style_hierarchy(asset):
    """Chain pose bones as Blender does, P_j = P_parent B_parent^T B_j K_j, with arbitrary bone
    rest rotations B_j: the bone turns with its joint (P_j = D_j B_j) and the root lands right."""
    rotations, offset = ba.motion_to_asset_pose(random_motion(), asset)
    _, world = ba.asset_forward_kinematics(asset, rotations, offset)
    bone_rest = rot.axis_angle_to_matrix(RNG.normal(size=(len(asset.joint_names), 3)))
    quats, location = ba.bone_pose_keys(rotations, offset, bone_rest)
    assert np.all(np.sum(quats[1:] * quats[:-1], axis=-1) >= 0)
    keys = rot.quaternion_to_matrix(quats)
    posed = [bone_rest[0] @ keys[:, 0]]
    for j in range(1, len(asset.joint_names)):
        p = asset.parents[j]
        posed.append(posed[p] @ bone_rest[p].T @ bone_rest[j] @ keys[:, j])
    np.testing.assert_allclose(np.stack(posed, 1), world @ bone_rest, atol=1e-9)
    np.testing.assert_allclose(location @ bone_rest[0].T, offset, atol=1e-12)


def test_betas_mismatch_is_refused(asset):
    motion = random_motion()
    motion.betas = np.zeros(10)
    with pytest.raises(InputError, match="differ from the body asset"):
        ba.motion_to_asset_pose(motion, asset)


def test_reader_names_bad_keys(asset_path, tmp_path):
    with np.load(asset_path) as archive:
        data = dict(archive)
    broken = dict(data)
    broken.pop("skin_weights")
    np.savez(tmp_path / "a.npz", **broken)
    with pytest.raises(ModelFileError, match="'skin_weights' is missing"):
        ba.load_body_asset(tmp_path / "a.npz")
    broken = dict(data, faces=data["faces"].astype(np.int64) + 30000)
    np.savez(tmp_path / "b.npz", **broken)
    with pytest.raises(ModelFileError, match="'faces'"):
        ba.load_body_asset(tmp_path / "b.npz")
    broken = dict(data, rest_joints=data["rest_joints"][:5])
    np.savez(tmp_path / "c.npz", **broken)
    with pytest.raises(ModelFileError, match="c.npz: key 'rest_joints'"):
        ba.load_body_asset(tmp_path / "c.npz")
    with pytest.raises(ModelFileError, match="not found"):
        ba.load_body_asset(tmp_path / "absent.npz")
