"""The shipped motion-primitive weights: they load, walk with feet on the floor, roll out long
motion without seams or explosions, and are deterministic for a seed."""
import numpy as np
import pytest
import torch

from core.metrics.motion_quality import contact_score
from core.motion import kinematics
from core.motion.generator import DEFAULT_WEIGHTS, MotionPrimitiveModel

pytestmark = pytest.mark.skipif(
    not DEFAULT_WEIGHTS.is_file(),
    reason=f"models/{DEFAULT_WEIGHTS.name} is absent (train it: python -m core.motion.train --out models/{DEFAULT_WEIGHTS.name})")


@pytest.fixture(scope="module")
def model():
    torch.set_num_threads(1)
    return MotionPrimitiveModel.load()


@pytest.fixture(scope="module")
def walking(model):
    seed = model.example_seed("walk", batch=4, position=(1.0, 2.0), heading=0.7)
    return seed, model.rollout(seed, "walk", 30, generator=torch.Generator().manual_seed(0))


def test_weights_describe_themselves(model):
    assert "walk" in model.labels and "sit_down" in model.labels
    assert model.meta["training_command"].startswith("python -m core.motion.train")
    assert model.meta["training_minutes"] <= 90
    assert DEFAULT_WEIGHTS.stat().st_size < 10e6


def test_walking_rollout_keeps_feet_on_the_floor(walking):
    _, out = walking
    joints = out.joints.numpy()
    assert np.isfinite(joints).all()
    scores = [contact_score(j, 30, kinematics.JOINT_NAMES) for j in joints]
    assert np.mean(scores) > 0.9, scores
    travelled = np.linalg.norm(joints[:, -1, 0, :2] - joints[:, 0, 0, :2], axis=-1)
    assert np.all(travelled > 3.0), travelled  # 10 s of walking goes somewhere


def test_rollout_starts_where_the_seed_ends(model, walking):
    seed, out = walking
    frames, _ = model.seed_frames(seed)
    first_step = (out.joints[:, 0] - frames.joints[:, -1]).norm(dim=-1).mean(-1)
    seed_step = (frames.joints[:, -1] - frames.joints[:, -2]).norm(dim=-1).mean(-1)
    # a walking body moves its joints ~4 cm a frame: the first new frame continues at that pace
    assert torch.all(first_step <= 1.5 * seed_step + 0.005), (first_step, seed_step)


def test_no_jumps_at_primitive_seams(model, walking):
    _, out = walking
    step = (out.joints[:, 1:] - out.joints[:, :-1]).norm(dim=-1).mean(-1)  # (B, T-1) metres per frame
    n = model.n_future
    seams = torch.arange(n - 1, step.shape[1], n)  # step from the last frame of one primitive to the next
    for s in seams.tolist():
        around = torch.cat([step[:, s - 2:s], step[:, s + 1:s + 3]], dim=1).max(dim=1).values
        assert torch.all(step[:, s] <= 1.5 * around + 0.005), (s, step[:, s], around)


def test_fixed_generator_seed_is_deterministic(model):
    seed = model.example_seed("walk", batch=2)
    a = model.rollout(seed, "walk", 5, generator=torch.Generator().manual_seed(3))
    b = model.rollout(seed, "walk", 5, generator=torch.Generator().manual_seed(3))
    assert torch.equal(a.joints, b.joints) and torch.equal(a.z, b.z)


def test_every_label_rolls_out_without_exploding(model):
    for label in model.seed_bank:
        seed = model.example_seed(label, batch=2)
        out = model.rollout(seed, label, 20, generator=torch.Generator().manual_seed(1))
        joints = out.joints.numpy()
        assert np.isfinite(joints).all(), label
        reach = np.linalg.norm(joints - joints[:, :, :1], axis=-1).max()
        assert reach < 1.6, (label, reach)
        # the pelvis stays between lying on the floor (~0 m, its joint sinks a little) and standing
        assert joints[:, :, 0, 2].min() > -0.05 and joints[:, :, 0, 2].max() < 1.4, label
