"""Retargeting: a BVH written from a known SMPL-X motion comes back; real skeletons are read
with the right unit and up axis and fit closely."""
import numpy as np
import pytest

from core.body import rotations as rot
from core.body.forward_kinematics import forward_kinematics
from core.body.model import BodyModel
from core.body.skeleton import BODY_JOINT_NAMES, BODY_PARENTS
from core.errors import InputError
from core.mocap.bvh import parse_bvh, read_bvh
from core.mocap.retarget import bone_errors, retarget
from core.mocap.skeletons import detect_skeleton
from core.mocap.source import load_source_motion


@pytest.fixture(scope="module")
def body():
    return BodyModel.load()


def smplx_bvh_text(body, root_orient, pose_body, pelvis, fps=30.0) -> str:
    """A BVH of the SMPL-X skeleton (Y-up body frame, metres) playing the given motion."""
    rest = body.rest_joints()[:22]
    children = {j: [c for c in range(22) if BODY_PARENTS[c] == j] for j in range(22)}
    lines = ["HIERARCHY"]

    def joint(j, depth):
        pad = "  " * depth
        offset = rest[j] - rest[BODY_PARENTS[j]] if j else np.zeros(3)
        lines.append(f"{pad}{'ROOT' if j == 0 else 'JOINT'} {BODY_JOINT_NAMES[j]}")
        lines.append(pad + "{")
        lines.append(f"{pad}  OFFSET {offset[0]:.9f} {offset[1]:.9f} {offset[2]:.9f}")
        channels = "6 Xposition Yposition Zposition" if j == 0 else "3"
        lines.append(f"{pad}  CHANNELS {channels} Zrotation Xrotation Yrotation")
        for c in children[j]:
            joint(c, depth + 1)
        lines.append(pad + "}")

    joint(0, 0)
    # Channel values in hierarchy (depth-first) order.
    order = []

    def visit(j):
        order.append(j)
        for c in children[j]:
            visit(c)

    visit(0)
    local = np.concatenate([root_orient[:, None], pose_body.reshape(-1, 21, 3)], axis=1)
    euler = rot.matrix_to_euler(rot.axis_angle_to_matrix(local), "ZXY", degrees=True)
    lines += ["MOTION", f"Frames: {len(pelvis)}", f"Frame Time: {1.0 / fps:.9f}"]
    for t in range(len(pelvis)):
        values = list(pelvis[t])
        for j in order:
            values += list(euler[t, j])
        lines.append(" ".join(f"{v:.9f}" for v in values))
    return "\n".join(lines) + "\n"


def test_synthetic_smplx_motion_comes_back_within_a_centimetre(body):
    rng = np.random.default_rng(3)
    n = 40
    t = np.linspace(0, 1, n)[:, None]
    pose_body = 0.25 * np.sin(2 * np.pi * t + rng.uniform(0, 6, 63)) * rng.uniform(0.3, 1.0, 63)
    for knee in ("left_knee", "right_knee"):  # bent knees and elbows: their hinge must be found
        k = BODY_JOINT_NAMES.index(knee) - 1
        pose_body[:, 3 * k: 3 * k + 3] = np.array([0.6, 0.0, 0.0]) + [0.3, 0.0, 0.0] * np.sin(2 * np.pi * t + k)
    for elbow, sign in (("left_elbow", -1), ("right_elbow", 1)):
        k = BODY_JOINT_NAMES.index(elbow) - 1
        pose_body[:, 3 * k: 3 * k + 3] = [0.0, sign * 0.9, 0.0]
    root_orient = np.concatenate([0.1 * np.sin(3 * t), 0.8 * t, 0.05 * np.cos(2 * t)], axis=1)
    rest = body.rest_joints()[:22]
    pelvis = np.concatenate([0.3 * t, -rest[[7, 8], 1].min() + rest[0, 1] + 0.0 * t, 1.2 * t], axis=1)
    text = smplx_bvh_text(body, root_orient, pose_body, pelvis + 0.0)
    bvh = parse_bvh(text, "synthetic.bvh")
    assert detect_skeleton(bvh).name == "smplx"
    source = load_source_motion(bvh, rest)
    assert (source.unit, source.up_axis) == ("m", "+y")
    motion = retarget(source, body)
    # The expected joints: the BVH's own FK in Z-up (x, -z, y). The floor level is a choice of
    # the importer (planted-joint heights), so one constant height offset is allowed.
    positions, _ = bvh.forward_kinematics()
    index = [bvh.joint_names.index(n) for n in BODY_JOINT_NAMES]
    expected = positions[:, index][..., [0, 2, 1]] * np.array([1.0, -1.0, 1.0])
    diff = motion.joints - expected
    diff[..., 2] -= np.median(diff[..., 2])
    assert np.abs(diff).max() < 0.01, np.abs(diff).max()
    # The rotations come back too for joints whose bone fixes them (no twisted knees).
    knees = [BODY_JOINT_NAMES.index(n) - 1 for n in ("left_knee", "right_knee")]
    got = motion.pose_body.reshape(n, 21, 3)[:, knees]
    np.testing.assert_allclose(got, pose_body.reshape(n, 21, 3)[:, knees], atol=0.02)


@pytest.mark.parametrize("relative, skeleton, unit", [
    ("bandai/dataset-2/data/dataset-2_walk_normal_001.bvh", "bandai", "cm"),
    ("cmu/walk/08_01.bvh", "cmu43", "cm"),
    ("cmu/walk/16_02.bvh", "cmu31_asf", "cmu_asf"),
    ("cmu/interaction/143_18.bvh", "cmu31", "cmu_asf"),
])
def test_real_skeletons_units_axes_and_fit(mocap_dir, body, relative, skeleton, unit):
    source = load_source_motion(read_bvh(mocap_dir / relative), body.rest_joints()[:22])
    assert (source.skeleton, source.unit, source.up_axis) == (skeleton, unit, "+y")
    assert 0.7 < source.leg_length < 0.95
    motion = retarget(source, body)
    errors = bone_errors(motion, source)
    assert errors.mean() < 1.0 and np.percentile(errors, 99) < 10.0
    # Left stays left: the left hip is on the body's left of its heading.
    joints = motion.joints
    left = joints[:, 1] - joints[:, 2]
    forward = joints[:, 10] - joints[:, 7] + joints[:, 11] - joints[:, 8]
    assert np.median(np.cross(forward, left)[:, 2]) > 0
    # Cross-check against FK of the returned parameters.
    again = forward_kinematics(body, motion.root_orient, motion.pose_body, motion.trans, motion.betas).positions
    np.testing.assert_allclose(again, joints, atol=1e-9)


def test_unknown_skeleton_is_an_input_error(body):
    text = """HIERARCHY
ROOT thing
{
  OFFSET 0 0 0
  CHANNELS 3 Xposition Yposition Zposition
}
MOTION
Frames: 2
Frame Time: 0.1
0 0 0
0 0 1
"""
    with pytest.raises(InputError, match="unknown skeleton"):
        load_source_motion(parse_bvh(text, "thing.bvh"), body.rest_joints()[:22])


def test_unit_and_axis_conversion():
    from core.mocap.source import detect_unit, to_z_up
    leg_m = 0.82
    for unit, factor in (("m", 1.0), ("cm", 0.01), ("mm", 0.001), ("inch", 0.0254), ("cmu_asf", 0.0254 / 0.45)):
        assert detect_unit(leg_m / factor, "x.bvh") == (unit, factor)
    with pytest.raises(InputError, match="zero length"):
        detect_unit(0.0, "x.bvh")
    for k in range(3):
        for sign in (1.0, -1.0):
            up = np.zeros(3)
            up[k] = sign
            r = to_z_up(up)
            np.testing.assert_allclose(r @ up, [0, 0, 1])
            np.testing.assert_allclose(r @ r.T, np.eye(3))
            assert np.linalg.det(r) == pytest.approx(1.0)
