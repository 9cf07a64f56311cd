"""Foot locking of generated motion: planted feet stop sliding, only the legs change, the motion
stays continuous with its seed, and the pieces behave as documented."""
import numpy as np
import pytest
import torch

from core.body.forward_kinematics import forward_kinematics
from core.body.model import BodyModel
from core.errors import InputError
from core.metrics.motion_quality import foot_sliding
from core.mocap.feet import contact_runs, pin_offsets
from core.motion import kinematics
from core.motion.foot_lock import LEG_CHAINS, lock_feet, split_drifting_runs
from core.motion.generator import DEFAULT_WEIGHTS, MotionPrimitiveModel

NAMES = kinematics.JOINT_NAMES
LEG_JOINTS = sorted({j for chain in LEG_CHAINS.values() for j in chain[:3]})

needs_weights = pytest.mark.skipif(not DEFAULT_WEIGHTS.is_file(), reason=f"models/{DEFAULT_WEIGHTS.name} is absent")


@pytest.fixture(scope="module")
def walk():
    torch.set_num_threads(1)
    model = MotionPrimitiveModel.load()
    seed = model.example_seed("walk", batch=3, position=(0.5, -1.0), heading=1.2)
    decoded = model.rollout(seed, "walk", 30, generator=torch.Generator().manual_seed(4), foot_lock=False)
    return model, seed, decoded, model.lock_feet(decoded, seed)


@needs_weights
def test_lock_removes_most_foot_sliding(walk):
    _, _, decoded, locked = walk
    for raw, done in zip(decoded.joints.numpy(), locked.joints.numpy()):
        before, after = foot_sliding(raw, 30, NAMES), foot_sliding(done, 30, NAMES)
        assert after < 0.5 * before, (before, after)
        assert after < 0.06, after   # cm per contact frame; the real walking clips measure ~0.08


@needs_weights
def test_only_leg_rotations_change(walk):
    _, _, decoded, locked = walk
    changed = (locked.pose_body - decoded.pose_body).reshape(*decoded.pose_body.shape[:2], 21, 3).abs().amax(dim=(0, 1, 3))
    others = [j for j in range(1, 22) if j not in LEG_JOINTS]
    assert float(changed[[j - 1 for j in others]].max()) < 1e-4
    assert float(changed[[j - 1 for j in LEG_JOINTS]].max()) > 1e-3   # the legs did move
    assert torch.allclose(locked.root_orient, decoded.root_orient, atol=1e-4)
    assert float((locked.trans[..., :2] - decoded.trans[..., :2]).abs().max()) < 1e-6   # no horizontal shift


@needs_weights
def test_locked_joints_are_forward_kinematics_of_locked_parameters(walk):
    _, _, _, locked = walk
    body = BodyModel.load()
    b = 1
    fk = forward_kinematics(body, locked.root_orient[b].double().numpy(), locked.pose_body[b].double().numpy(),
                            locked.trans[b].double().numpy(), locked.betas[b].double().numpy()).positions
    assert np.abs(np.asarray(fk) - locked.joints[b].double().numpy()).max() < 1e-4


@needs_weights
def test_locked_motion_continues_its_seed(walk):
    model, seed, decoded, locked = walk
    seed_world, _ = model.seed_frames(seed)
    last = seed_world.joints[:, -1]
    raw_jump = (decoded.joints[:, 0] - last).norm(dim=-1).max()
    locked_jump = (locked.joints[:, 0] - last).norm(dim=-1).max()
    assert float(locked_jump) < float(raw_jump) + 0.01   # metres; a frame of walking moves ~4 cm


@needs_weights
def test_contact_runs_of_the_locked_motion_hold_still(walk):
    _, _, decoded, _ = walk
    d = decoded
    out = lock_feet(d.trans[0].double().numpy(), d.root_orient[0].double().numpy(), d.pose_body[0].double().numpy(),
                    d.betas[0].double().numpy())
    long_runs = 0
    for k, joint in enumerate((7, 8, 10, 11)):
        for start, stop in contact_runs(out.contacts[:, k], min_length=6):
            xy = out.joints[start:stop, joint, :2]
            assert np.linalg.norm(xy - xy.mean(0), axis=-1).max() < 0.005, (joint, start, stop)
            long_runs += 1
    assert long_runs > 10


def test_split_drifting_runs_cuts_a_creeping_foot_into_steps():
    t = np.arange(100)
    track = np.stack([t * 0.002, np.zeros(100), np.zeros(100)], axis=1)   # 20 cm over 100 frames
    flags = np.ones(100, dtype=bool)
    split = split_drifting_runs(track, flags, distance=0.025, gap=4)
    runs = contact_runs(split, min_length=1)
    assert len(runs) >= 6
    for start, stop in runs:
        assert np.abs(track[start:stop, 0] - track[start, 0]).max() <= 0.025 + 1e-9
    assert (~split).sum() >= 4 * (len(runs) - 1)


def test_pin_offsets_keep_a_raised_heel_and_set_a_hovering_foot_down():
    flags = np.zeros(20, dtype=bool)
    flags[5:15] = True
    heel = np.zeros((20, 3)); heel[:, 2] = 0.07 + 0.04      # 4 cm above its planted 7 cm
    hover = np.zeros((20, 3)); hover[:, 2] = 0.07 + 0.01    # 1 cm above
    heel_goal = heel + pin_offsets(heel, flags, 0.07, lift_tolerance=0.02)
    hover_goal = hover + pin_offsets(hover, flags, 0.07, lift_tolerance=0.02)
    assert np.allclose(heel_goal[5:15, 2], 0.09)
    assert np.allclose(hover_goal[5:15, 2], 0.07)
    strict = hover + pin_offsets(hover, flags, 0.07)          # mocap cleanup: exactly planted
    assert np.allclose(strict[5:15, 2], 0.07)


def test_pin_offsets_anchor_a_run_at_the_given_frame():
    track = np.zeros((12, 3)); track[:, 0] = np.arange(12) * 0.001
    flags = np.ones(12, dtype=bool)
    goal = track + pin_offsets(track, flags, 0.0, anchor_frame=1)
    assert np.allclose(goal[:, 0], track[1, 0])


def test_lock_feet_names_bad_shapes():
    with pytest.raises(InputError, match="pose_body"):
        lock_feet(np.zeros((5, 3)), np.zeros((5, 3)), np.zeros((5, 60)), np.zeros(10))
    with pytest.raises(InputError, match="context"):
        lock_feet(np.zeros((5, 3)), np.zeros((5, 3)), np.zeros((5, 63)), np.zeros(10), context=5)


@needs_weights
def test_a_batch_is_locked_as_each_body_alone(walk):
    _, _, decoded, _ = walk
    d = decoded
    args = [x.double().numpy() for x in (d.trans, d.root_orient, d.pose_body)]
    batch = lock_feet(*args, d.betas.double().numpy(), context=2)
    for b in range(d.trans.shape[0]):
        alone = lock_feet(*(a[b] for a in args), d.betas[b].double().numpy(), context=2)
        for key in ("trans", "root_orient", "pose_body", "joints"):
            np.testing.assert_allclose(getattr(batch, key)[b], getattr(alone, key), atol=1e-9)
        assert (batch.contacts[b] == alone.contacts).all()
