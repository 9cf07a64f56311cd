"""BVH reader: hand-written files with answers worked out by hand, malformed files, real files."""
import time

import numpy as np
import pytest

from core.errors import InputError
from core.mocap.bvh import parse_bvh, read_bvh

# Root translated and rotated; a child with its own channel order; an End Site.
TWO_JOINTS = """HIERARCHY
ROOT root
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT arm
  {
    OFFSET 1 0 0
    CHANNELS 3 Yrotation Xrotation Zrotation
    End Site
    {
      OFFSET 0 0 2
    }
  }
}
MOTION
Frames: 3
Frame Time: 0.5
0 0 0 0 0 0 0 0 0
1 2 3 90 0 0 0 0 0
0 0 0 0 0 0 90 0 0
"""


def test_hand_written_file_known_positions():
    bvh = parse_bvh(TWO_JOINTS, "two.bvh")
    assert bvh.joint_names == ["root", "arm", "arm_end"]
    assert bvh.parents.tolist() == [-1, 0, 1]
    assert bvh.is_end_site.tolist() == [False, False, True]
    assert bvh.fps == pytest.approx(2.0)
    pos, rot = bvh.forward_kinematics()
    # Frame 0: rest pose.
    np.testing.assert_allclose(pos[0], [[0, 0, 0], [1, 0, 0], [1, 0, 2]], atol=1e-12)
    # Frame 1: root at (1,2,3), turned 90 deg about z: x -> y.
    np.testing.assert_allclose(pos[1], [[1, 2, 3], [1, 3, 3], [1, 3, 5]], atol=1e-12)
    # Frame 2: the arm turned 90 deg about y: its z offset goes to +x.
    np.testing.assert_allclose(pos[2], [[0, 0, 0], [1, 0, 0], [3, 0, 0]], atol=1e-12)
    np.testing.assert_allclose(rot[2, 1] @ [0, 0, 1], [1, 0, 0], atol=1e-12)


def test_channel_order_is_the_listed_order():
    # Z then X (intrinsic): Rz(90) @ Rx(90) applied to the end offset (0,0,1).
    text = """HIERARCHY
ROOT a
{
  OFFSET 0 0 0
  CHANNELS 2 Zrotation Xrotation
  End Site
  {
    OFFSET 0 0 1
  }
}
MOTION
Frames: 1
Frame Time: 0.1
90 90
"""
    pos, _ = parse_bvh(text).forward_kinematics()
    # Rx(90) (0,0,1) = (0,-1,0); Rz(90) (0,-1,0) = (1,0,0).
    np.testing.assert_allclose(pos[0, 1], [1, 0, 0], atol=1e-12)
    swapped = text.replace("Zrotation Xrotation", "Xrotation Zrotation")
    pos2, _ = parse_bvh(swapped).forward_kinematics()
    # Rz(90) (0,0,1) = (0,0,1); Rx(90) (0,0,1) = (0,-1,0).
    np.testing.assert_allclose(pos2[0, 1], [0, -1, 0], atol=1e-12)


def test_position_channels_in_any_order_replace_the_offset():
    text = """HIERARCHY
ROOT a
{
  OFFSET 10 20 30
  CHANNELS 3 Zposition Xposition Yposition
}
MOTION
Frames: 1
Frame Time: 0.1
3 1 2
"""
    pos, _ = parse_bvh(text).forward_kinematics()
    np.testing.assert_allclose(pos[0, 0], [1, 2, 3])


def test_crlf_and_lf_give_the_same_result():
    lf = parse_bvh(TWO_JOINTS)
    crlf = parse_bvh(TWO_JOINTS.replace("\n", "\r\n"))
    np.testing.assert_array_equal(lf.values, crlf.values)
    assert lf.joint_names == crlf.joint_names


@pytest.mark.parametrize("edit, line, words", [
    (lambda t: t.replace("1 2 3 90 0 0 0 0 0", "1 2 3 90 0 0 0 0"), 20, "8 values"),
    (lambda t: t.rsplit("0 0 0 0 0 0 90 0 0", 1)[0], 20, "truncated"),
    (lambda t: t.replace("Yrotation Xrotation Zrotation", "Yrotation Xrotation Wrotation"), 9, "unknown channel"),
    (lambda t: t.replace("1 2 3 90", "1 2 x 90"), 20, "not a number"),
    (lambda t: t.replace("Frames: 3", "Frames: three"), 17, "frames"),
    (lambda t: t.replace("OFFSET 1 0 0", "OFFSET 1 0"), 9, "OFFSET z"),
])
def test_malformed_files_name_file_and_line(edit, line, words):
    with pytest.raises(InputError) as info:
        parse_bvh(edit(TWO_JOINTS), "bad.bvh")
    message = str(info.value)
    assert message.startswith(f"bad.bvh, line {line}:"), message
    assert words.lower() in message.lower()


def test_missing_file_is_an_input_error(tmp_path):
    with pytest.raises(InputError, match="cannot read"):
        read_bvh(tmp_path / "none.bvh")


@pytest.mark.parametrize("relative, n_joints, fps, hips, hips_height", [
    ("bandai/dataset-1/data/dataset-1_walk_normal_001.bvh", 27, 30, "Hips", (80, 110)),
    ("cmu/walk/07_01.bvh", 57, 120, "hip", (80, 110)),
    ("cmu/walk/16_01.bvh", 38, 30, "hip", (14, 24)),  # ASF-style names: lfemur, ltibia...
    ("cmu/interaction/75_17.bvh", 38, 60, "Hips", (14, 20)),
])
def test_real_files_of_the_three_skeletons(mocap_dir, relative, n_joints, fps, hips, hips_height):
    bvh = read_bvh(mocap_dir / relative)
    assert len(bvh.joint_names) == n_joints
    assert bvh.fps == pytest.approx(fps, rel=1e-3)
    pos, rot = bvh.forward_kinematics()
    assert np.isfinite(pos).all()
    np.testing.assert_allclose(np.einsum("fjab,fjcb->fjac", rot, rot), np.broadcast_to(np.eye(3), rot.shape), atol=1e-9)
    # Y is up in all of them: the standing hips height (90th percentile, some clips sit).
    lo, hi = hips_height
    assert lo < np.percentile(pos[:, bvh.index(hips), 1], 90) < hi


def test_cmu_120fps_file_parses_fast(mocap_dir):
    path = max((mocap_dir / "cmu" / "walk").glob("07_*.bvh"), key=lambda p: p.stat().st_size)
    start = time.perf_counter()
    bvh = read_bvh(path)
    bvh.forward_kinematics()
    elapsed = time.perf_counter() - start
    assert bvh.fps == pytest.approx(120, rel=1e-3)
    assert elapsed < 0.5, f"{path.name}: {elapsed:.2f} s"


def test_resampling_interpolates_rotations_on_the_sphere():
    text = """HIERARCHY
ROOT a
{
  OFFSET 0 0 0
  CHANNELS 3 Zrotation Xrotation Yrotation
  End Site
  {
    OFFSET 1 0 0
  }
}
MOTION
Frames: 2
Frame Time: 0.5
0 0 0
90 0 0
"""
    bvh = parse_bvh(text)
    pos, _ = bvh.resampled_kinematics(4.0)  # 0, 0.25, 0.5 s
    assert pos.shape == (3, 2, 3)
    half = np.sqrt(0.5)
    np.testing.assert_allclose(pos[:, 1], [[1, 0, 0], [half, half, 0], [0, 1, 0]], atol=1e-9)
