"""AMASS-style motion files: round trips, extra keys, clear errors, numpy-only import."""
import subprocess
import sys

import numpy as np
import pytest

from core.body.motion_io import Motion, load_motion, save_motion
from core.errors import InputError
from core.paths import REPO_ROOT

REPO = REPO_ROOT
RNG = np.random.default_rng(11)


def make_motion(frames=12, hands=True):
    return Motion(trans=RNG.normal(size=(frames, 3)), root_orient=RNG.normal(size=(frames, 3)),
                  pose_body=RNG.normal(size=(frames, 63)), betas=RNG.normal(size=10), gender="female",
                  fps=30.0, pose_hand=RNG.normal(size=(frames, 90)) if hands else None,
                  extras={"source_clip": np.array("cmu/01_01"), "labels": np.arange(frames)})


def test_round_trip_keeps_everything(tmp_path):
    motion = make_motion()
    path = save_motion(motion, tmp_path / "take.npz")
    back = load_motion(path)
    for name in ("trans", "root_orient", "pose_body", "betas", "pose_hand"):
        np.testing.assert_array_equal(getattr(back, name), getattr(motion, name))
    assert back.gender == "female" and back.fps == 30.0 and back.num_frames == 12
    assert str(back.extras["source_clip"]) == "cmu/01_01"
    np.testing.assert_array_equal(back.extras["labels"], np.arange(12))
    # what other SMPL-X tools read
    with np.load(path) as data:
        assert str(data["surface_model_type"]) == "smplx"
        assert data["poses"].shape == (12, 165)
        np.testing.assert_array_equal(data["poses"][:, :3], motion.root_orient)
        np.testing.assert_array_equal(data["poses"][:, 3:66], motion.pose_body)
        np.testing.assert_array_equal(data["poses"][:, 75:], motion.pose_hand)
        assert float(data["mocap_frame_rate"]) == 30.0
    # a second round trip is byte-for-byte stable in content
    again = load_motion(save_motion(back, tmp_path / "again.npz"))
    np.testing.assert_array_equal(again.poses, motion.poses)


def test_missing_hands_stay_missing(tmp_path):
    back = load_motion(save_motion(make_motion(hands=False), tmp_path / "no_hands.npz"))
    assert back.pose_hand is None
    assert back.poses[:, 75:].max() == 0.0


def test_reads_files_with_only_poses(tmp_path):
    motion = make_motion()
    path = tmp_path / "poses_only.npz"
    np.savez(path, trans=motion.trans, poses=motion.poses, betas=motion.betas[:16], gender=np.array(b"male"),
             mocap_framerate=np.array(120.0))
    back = load_motion(path)
    np.testing.assert_array_equal(back.pose_body, motion.pose_body)
    np.testing.assert_array_equal(back.pose_hand, motion.pose_hand)
    assert back.gender == "male" and back.fps == 120.0


@pytest.mark.parametrize("change, message", [
    (lambda d: d.pop("trans"), "key 'trans' is missing"),
    (lambda d: d.pop("betas"), "key 'betas' is missing"),
    (lambda d: (d.pop("root_orient"), d.pop("poses")), "'root_orient' and 'pose_body'"),
    (lambda d: d.pop("mocap_frame_rate"), "mocap_frame_rate"),
    (lambda d: d.update(pose_body=np.zeros((12, 60))), "'pose_body' must have shape"),
    (lambda d: d.update(trans=np.zeros((11, 3))), "frames but 'trans' has 11"),
    (lambda d: d.update(pose_hand=np.full((12, 90), np.nan)), "'pose_hand' contains NaN"),
    (lambda d: d.update(gender=np.array("robot")), "'gender'"),
    (lambda d: d.update(surface_model_type=np.array("smplh")), "surface_model_type"),
])
def test_bad_files_name_the_file_and_key(tmp_path, change, message):
    path = save_motion(make_motion(), tmp_path / "good.npz")
    with np.load(path) as archive:
        data = dict(archive)
    change(data)
    bad = tmp_path / "bad.npz"
    np.savez(bad, **data)
    with pytest.raises(InputError, match=message) as err:
        load_motion(bad)
    assert "bad.npz" in str(err.value)


def test_unreadable_and_absent_files(tmp_path):
    with pytest.raises(InputError, match="not found"):
        load_motion(tmp_path / "absent.npz")
    junk = tmp_path / "junk.npz"
    junk.write_text("not a zip")
    with pytest.raises(InputError, match="junk.npz"):
        load_motion(junk)
    with pytest.raises(InputError, match="'pose_body'"):
        Motion(trans=np.zeros((3, 3)), root_orient=np.zeros((3, 3)), pose_body=np.zeros((3, 3)))


def test_slice():
    motion = make_motion()
    part = motion.slice(2, 5)
    assert part.num_frames == 3 and part.pose_hand.shape == (3, 90)
    np.testing.assert_array_equal(part.trans, motion.trans[2:5])
    assert abs(motion.duration - 11 / 30) < 1e-12


def test_imports_only_numpy_and_the_standard_library():
    code = ("import sys; import core.body.motion_io, core.body.blender_asset; "
            "bad = [m for m in ('torch', 'scipy', 'trimesh', 'mannequin') if m in sys.modules]; "
            "assert not bad, bad")
    subprocess.run([sys.executable, "-c", code], check=True, cwd=REPO)


@pytest.mark.parametrize("venv", [".venv-bpy42", ".venv-bpy50"])
def test_works_with_blender_numpy(tmp_path, venv):
    """Blender's Python has numpy < 2: write there, read here, and the other way round."""
    python = REPO / venv / "bin" / "python"
    if not python.exists():
        pytest.skip(f"{venv} is not installed")
    here = save_motion(make_motion(), tmp_path / "here.npz")
    code = ("import sys; from core.body.motion_io import load_motion, save_motion; "
            "m = load_motion(sys.argv[1]); save_motion(m, sys.argv[2]); print(m.num_frames)")
    out = subprocess.run([str(python), "-c", code, str(here), str(tmp_path / "there.npz")], cwd=REPO,
                         env={"PYTHONPATH": str(REPO)}, capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    np.testing.assert_array_equal(load_motion(tmp_path / "there.npz").poses, load_motion(here).poses)
