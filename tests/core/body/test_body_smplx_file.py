"""The SMPL-X model-file path, with a small file of SMPL-X's layout built here, checked against
an independent homogeneous-matrix implementation of SMPL-X's skinning."""
import numpy as np
import pytest

from core.body import blender_asset as ba
from core.body import forward_kinematics as fk
from core.body import rotations as rot
from core.body import skeleton
from core.body.model import BodyModel
from core.errors import ModelFileError

RNG = np.random.default_rng(21)
VERTS_PER_JOINT = 6


def make_model_arrays():
    """A tiny body: 6 vertices around each of SMPL-X's 55 joints (placed along a plausible
    tree), regressor = mean of a joint's vertices, skin = its own joint and its parent."""
    joints = np.zeros((55, 3))
    for j in range(1, 55):
        joints[j] = joints[skeleton.PARENTS[j]] + RNG.normal(scale=0.1, size=3)
    n = 55 * VERTS_PER_JOINT
    owner = np.repeat(np.arange(55), VERTS_PER_JOINT)
    v_template = joints[owner] + RNG.normal(scale=0.02, size=(n, 3))
    regressor = np.zeros((55, n))
    regressor[owner, np.arange(n)] = 1.0 / VERTS_PER_JOINT
    weights = np.zeros((n, 55))
    weights[np.arange(n), owner] = 0.7
    weights[np.arange(n), np.maximum(skeleton.PARENTS[owner], 0)] += 0.3
    kintree = np.stack([skeleton.PARENTS, np.arange(55)]).astype(np.int64)
    kintree[0, 0] = 4294967295  # SMPL-X files store the root's parent as uint32 -1
    return dict(
        v_template=v_template, shapedirs=RNG.normal(scale=0.01, size=(n, 3, 20)), J_regressor=regressor,
        weights=weights, kintree_table=kintree.astype(np.uint32), f=RNG.integers(0, n, size=(200, 3)),
        posedirs=RNG.normal(scale=0.01, size=(n, 3, 486)), hands_meanl=RNG.normal(scale=0.1, size=45),
        hands_meanr=RNG.normal(scale=0.1, size=45),
    )


@pytest.fixture(scope="module")
def model_file(tmp_path_factory):
    arrays = make_model_arrays()
    path = tmp_path_factory.mktemp("smplx") / "SMPLX_NEUTRAL.npz"
    np.savez(path, **arrays)
    return path, arrays


def reference_vertices(arrays, betas, full_pose, trans):
    """SMPL-X forward pass with 4x4 matrices, one frame: full_pose (55, 3) axis-angle."""
    v_shaped = arrays["v_template"] + arrays["shapedirs"][:, :, :10] @ betas
    joints = arrays["J_regressor"] @ v_shaped
    local = rot.axis_angle_to_matrix(full_pose)
    v_posed = v_shaped + arrays["posedirs"] @ (local[1:] - np.eye(3)).reshape(-1)
    world = np.zeros((55, 4, 4))
    for j in range(55):
        rel = np.eye(4)
        rel[:3, :3] = local[j]
        parent = skeleton.PARENTS[j]
        rel[:3, 3] = joints[j] - (joints[parent] if parent >= 0 else 0)
        world[j] = rel if parent < 0 else world[parent] @ rel
    skinning = world.copy()
    skinning[:, :3, 3] -= np.einsum("jab,jb->ja", world[:, :3, :3], joints)
    blended = np.einsum("vj,jab->vab", arrays["weights"], skinning)
    homogeneous = np.concatenate([v_posed, np.ones((len(v_posed), 1))], 1)
    return np.einsum("vab,vb->va", blended, homogeneous)[:, :3] + trans, world[:, :3, 3] + trans


def test_model_file_matches_reference_smplx(model_file):
    path, arrays = model_file
    body = BodyModel.load(path)
    assert body.joint_names == skeleton.JOINT_NAMES and body.source == str(path)
    betas = RNG.normal(size=10)
    np.testing.assert_allclose(body.rest_joints(betas),
                               arrays["J_regressor"] @ (arrays["v_template"] + arrays["shapedirs"][:, :, :10] @ betas))
    root, body_pose, trans, hands = (RNG.normal(size=(2, 3)), RNG.normal(scale=0.5, size=(2, 63)),
                                     RNG.normal(size=(2, 3)), RNG.normal(scale=0.3, size=(2, 90)))
    vertices = fk.skin_vertices(body, root, body_pose, trans, betas, hands)
    joints = fk.forward_kinematics(body, root, body_pose, trans, betas, hands, joints="all").positions
    for i in range(2):
        full = np.zeros((55, 3))
        full[0], full[1:22], full[25:] = root[i], body_pose[i].reshape(21, 3), hands[i].reshape(30, 3)
        ref_vertices, ref_joints = reference_vertices(arrays, betas, full, trans[i])
        np.testing.assert_allclose(vertices[i], ref_vertices, atol=1e-7)  # skin weights are float32
        np.testing.assert_allclose(joints[i], ref_joints, atol=1e-10)
    relaxed = np.concatenate([arrays["hands_meanl"], arrays["hands_meanr"]]).reshape(30, 3)
    np.testing.assert_allclose(body.relaxed_hand_pose, relaxed)


def test_asset_from_model_file(model_file, tmp_path):
    path, _ = model_file
    asset = ba.load_body_asset(ba.export_body_asset(np.zeros(10), tmp_path / "a.npz", model_path=path))
    assert asset.joint_names == skeleton.JOINT_NAMES and asset.skin_joints.shape == (55 * VERTS_PER_JOINT, 4)
    assert str(path) in asset.source


@pytest.mark.parametrize("key", ["v_template", "shapedirs", "J_regressor", "weights", "kintree_table", "f"])
def test_missing_key_is_named(model_file, tmp_path, key):
    _, arrays = model_file
    broken = {k: v for k, v in arrays.items() if k != key}
    np.savez(tmp_path / "broken.npz", **broken)
    with pytest.raises(ModelFileError, match=f"broken.npz: key '{key}' is missing"):
        BodyModel.load(tmp_path / "broken.npz")


@pytest.mark.parametrize("key, value, message", [
    ("weights", lambda a: a["weights"][:, :50], "'weights' must have shape"),
    ("J_regressor", lambda a: a["J_regressor"][:, :10], "'J_regressor' must have shape"),
    ("shapedirs", lambda a: a["shapedirs"][:, :, :5], "'shapedirs'"),
    ("kintree_table", lambda a: a["kintree_table"][:, ::-1], "SMPL-X hierarchy"),
    ("f", lambda a: a["f"] + 10_000, "'f'"),
    ("posedirs", lambda a: a["posedirs"][:, :, :9], "'posedirs'"),
])
def test_malformed_key_is_named(model_file, tmp_path, key, value, message):
    _, arrays = model_file
    np.savez(tmp_path / "bad.npz", **dict(arrays, **{key: value(arrays)}))
    with pytest.raises(ModelFileError, match=message):
        BodyModel.load(tmp_path / "bad.npz")


def test_absent_and_unreadable_files(tmp_path):
    with pytest.raises(ModelFileError, match="not found"):
        BodyModel.load(tmp_path / "SMPLX_NEUTRAL.npz")
    (tmp_path / "junk.npz").write_bytes(b"\x00" * 100)
    with pytest.raises(ModelFileError, match="junk.npz"):
        BodyModel.load(tmp_path / "junk.npz")
