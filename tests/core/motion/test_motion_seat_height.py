"""Seat-height augmentation on a real sitting clip: the seated pelvis moves by the shift, the
standing part and the feet do not move, only leg rotations change, and the window set grows."""
import numpy as np
import pytest

from core.body.forward_kinematics import forward_kinematics
from core.body.model import BodyModel
from core.mocap.corpus import MOTION_LABELS, STYLES, ClipFile, process_clip
from core.mocap.feet import FOOT_INDICES
from core.motion.seat_height import seat_height_variant, sitting_weight
from core.motion.windows import build_window_set

LABELS = tuple(MOTION_LABELS)
LEG_JOINTS = (1, 2, 4, 5, 7, 8)


@pytest.fixture(scope="module")
def body():
    return BodyModel.load()


@pytest.fixture(scope="module")
def sitting(mocap_dir, body):
    item = ClipFile(mocap_dir / "cmu" / "interaction" / "75_17.bvh", "cmu", "cmu_interaction", None, "none", True)
    record, reason = process_clip(item, body, np.zeros(10))
    assert reason is None, reason
    return record


def test_seated_frames_move_by_the_shift_and_the_feet_stay(sitting, body):
    labels = np.asarray(sitting["labels"])
    weight = sitting_weight(sitting["joints"][:, 0, 2], labels, LABELS)
    assert weight is not None
    seated = labels == LABELS.index("seated")
    assert weight[seated].min() > 0.8 and (weight == 0).any()   # it stands somewhere in the clip
    for shift in (-0.06, 0.06):
        trans, root_orient, pose_body, joints = seat_height_variant(
            sitting["trans"], sitting["root_orient"], sitting["pose_body"], sitting["betas"], weight, shift, body)
        dz = joints[:, 0, 2] - sitting["joints"][:, 0, 2]
        assert np.median(dz[seated]) == pytest.approx(shift, abs=0.01)
        np.testing.assert_allclose(dz, shift * weight, atol=1e-9)   # standing frames (weight 0) stay
        feet = np.linalg.norm(joints[:, FOOT_INDICES] - sitting["joints"][:, FOOT_INDICES], axis=-1)
        assert feet.max() < 0.005
        # only leg joints rotate differently
        change = np.abs(pose_body - sitting["pose_body"]).reshape(-1, 21, 3).max(axis=(0, 2))
        others = [j for j in range(1, 22) if j not in LEG_JOINTS]
        assert change[[j - 1 for j in others]].max() < 1e-5
        np.testing.assert_allclose(root_orient, sitting["root_orient"], atol=1e-6)
        fk = forward_kinematics(body, root_orient, pose_body, trans, sitting["betas"]).positions
        np.testing.assert_allclose(fk, joints, atol=1e-9)


def test_walking_clip_gets_no_seat_variant(mocap_dir, body):
    item = ClipFile(mocap_dir / "cmu" / "walk" / "07_02.bvh", "cmu", "cmu_walk", "walk", "none", False)
    record, _ = process_clip(item, body, np.zeros(10))
    assert sitting_weight(record["joints"][:, 0, 2], np.asarray(record["labels"]), LABELS) is None


def test_window_set_holds_the_seat_variants(sitting):
    from types import SimpleNamespace
    clip = SimpleNamespace(name="75_17", style="none", **{k: sitting[k] for k in
                                                           ("trans", "root_orient", "pose_body", "joints", "betas", "labels")})
    plain = build_window_set([clip], tuple(STYLES), LABELS, time_warp=False, progress=False)
    seats = build_window_set([clip], tuple(STYLES), LABELS, time_warp=False, progress=False, seat_heights=True)
    assert plain.clip_names == ["75_17"]
    assert seats.clip_names == ["75_17", "75_17-6cm", "75_17+6cm"]
    assert len(seats.pelvis) == 3 * len(plain.pelvis)
