"""Foot cleanup on real clips: less sliding on contact frames, feet on (not under, not above) the floor."""
import numpy as np
import pytest

from core.body.model import BodyModel
from core.body.skeleton import BODY_JOINT_NAMES
from core.metrics.motion_quality import FOOT_JOINTS, foot_sliding
from core.mocap.bvh import read_bvh
from core.mocap.feet import FOOT_INDICES, clean_feet, contact_runs, pin_offsets
from core.mocap.retarget import rest_floor_heights, retarget
from core.mocap.source import load_source_motion


@pytest.fixture(scope="module")
def body():
    return BodyModel.load()


@pytest.mark.parametrize("relative", ["cmu/walk/07_03.bvh", "bandai/dataset-2/data/dataset-2_walk-turn-right_normal_002.bvh"])
def test_cleanup_reduces_sliding_without_lifting_the_feet(mocap_dir, body, relative):
    source = load_source_motion(read_bvh(mocap_dir / relative), body.rest_joints()[:22])
    raw = retarget(source, body)
    clean = clean_feet(raw, source, body)
    before = foot_sliding(raw.joints, 30, BODY_JOINT_NAMES, source.contacts)
    after = foot_sliding(clean.joints, 30, BODY_JOINT_NAMES, source.contacts)
    assert after < 0.5 * before and after < 0.1, (before, after)
    heights = rest_floor_heights(body)
    planted = np.array([heights[n] for n in FOOT_JOINTS])
    feet = clean.joints[:, FOOT_INDICES, 2] - planted  # height above the planted height
    assert feet.min() > -1e-3                                 # never under the floor
    assert np.abs(np.median(feet[source.contacts])) < 0.005   # planted feet on it, not above
    # The rest of the body moved little: the cleanup is not a different motion.
    upper = [BODY_JOINT_NAMES.index(n) for n in ("head", "left_wrist", "right_wrist")]
    assert np.abs(clean.joints[:, upper] - raw.joints[:, upper]).max() < 0.15


def test_pins_are_eased_in_and_out():
    track = np.zeros((20, 3))
    track[:, 0] = np.linspace(0, 0.19, 20)  # a joint drifting 1 cm per frame
    flags = np.zeros(20, dtype=bool)
    flags[8:12] = True
    assert contact_runs(flags) == [(8, 12)]
    moved = track + pin_offsets(track, flags, planted=0.05)
    assert np.ptp(moved[8:12, 0]) == pytest.approx(0.0, abs=1e-12)
    np.testing.assert_allclose(moved[8:12, 2], 0.05)
    np.testing.assert_allclose(moved[:3], track[:3])     # far from the run: untouched
    steps = np.abs(np.diff(moved[:, 0]))
    assert steps.max() < 0.02                            # no pop at the run's edges
