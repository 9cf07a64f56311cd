"""The physical loss terms of motion-primitive training on hand-made foot trajectories."""
import torch

from core.motion.losses import (FOOT_JOINTS, FOOT_PLANTED_HEIGHT, LossWeights, contact_loss, foot_skate_loss,
                                lowest_foot_loss, physical_losses, planted_floor_loss)


def feet_motion(speeds, heights=FOOT_PLANTED_HEIGHT, frames=12):
    """(1, frames, 22, 3) joints: foot joint k at height heights[k], moving along x at speeds[k] m/frame."""
    joints = torch.zeros(1, frames, 22, 3)
    joints[..., 0, 2] = 0.93
    t = torch.arange(frames, dtype=torch.float32)
    for k, j in enumerate(FOOT_JOINTS):
        joints[0, :, j, 0] = speeds[k] * t
        joints[0, :, j, 2] = heights[k]
    return joints


def test_planted_feet_cost_nothing():
    planted = feet_motion([0.0] * 4)
    assert foot_skate_loss(planted) < 1e-5
    assert contact_loss(planted) == 0
    assert planted_floor_loss(planted) == 0
    assert physical_losses(planted, LossWeights(self_skate=30, contact=1, planted_floor=10))["total"] < 1e-3


def test_sliding_feet_cost_and_less_when_they_slide_less():
    fast, slow = feet_motion([0.01] * 4), feet_motion([0.002] * 4)  # 30 and 6 cm/s
    assert foot_skate_loss(fast) > foot_skate_loss(slow) > 1e-3
    assert contact_loss(fast) > 0.2
    assert contact_loss(slow) == 0  # under the 7.5 cm/s the contact score allows
    # a foot swinging high above the floor is not skating
    swing = feet_motion([0.01] * 4, heights=[h + 0.3 for h in FOOT_PLANTED_HEIGHT])
    assert foot_skate_loss(swing) < 0.01 * foot_skate_loss(fast)
    # nor is a fast swing close to it (2 m/s)
    assert foot_skate_loss(feet_motion([0.067] * 4)) < foot_skate_loss(fast)


def test_one_still_foot_satisfies_contact():
    one_planted = feet_motion([0.0, 0.02, 0.0, 0.02])
    assert contact_loss(one_planted) == 0
    assert foot_skate_loss(one_planted) > 0  # the other foot slides on the floor


def test_contact_loss_for_hovering_feet():
    hover = feet_motion([0.0] * 4, heights=[h + 0.1 for h in FOOT_PLANTED_HEIGHT])
    assert contact_loss(hover) > 0.05
    assert lowest_foot_loss(hover) > 0.05
    assert lowest_foot_loss(feet_motion([0.0] * 4)) == 0
    # one foot planted, the other lifted: on the floor
    assert lowest_foot_loss(feet_motion([0.0] * 4, heights=[0.08, 0.25, 0.02, 0.2])) == 0


def test_floor_loss_for_sunken_feet_only():
    sunk = feet_motion([0.0] * 4, heights=[h - 0.05 for h in FOOT_PLANTED_HEIGHT])
    assert planted_floor_loss(sunk) > 0.02
    raised = feet_motion([0.0] * 4, heights=[h + 0.1 for h in FOOT_PLANTED_HEIGHT])
    assert planted_floor_loss(raised) == 0


def test_gradients_slow_a_sliding_foot():
    joints = feet_motion([0.01] * 4).requires_grad_(True)
    before = foot_skate_loss(joints) + contact_loss(joints)
    before.backward()
    assert torch.isfinite(joints.grad).all()
    with torch.no_grad():
        after = joints - 0.05 * joints.grad / joints.grad.norm()
    assert foot_skate_loss(after) + contact_loss(after) < before
    planted = feet_motion([0.0] * 4).requires_grad_(True)
    foot_skate_loss(planted).backward()
    assert torch.isfinite(planted.grad).all()


def test_training_step_with_prior_rows_and_init(tmp_path):
    """One rollout fine-tuning step from saved weights (--init) with half the rows decoded from
    the prior: finite losses, physical terms recorded, weights changed."""
    from core.motion.generator import MotionPrimitiveModel
    from core.motion.train import Trainer, parse_args
    from core.motion.windows import build_window_set
    from tests.core.motion.test_motion_primitive_api import LABELS, STYLES, synthetic_clip

    torch.set_num_threads(1)
    clips = [synthetic_clip(frames=60), synthetic_clip(name="other", frames=60, heading=-0.5)]
    data = build_window_set(clips, STYLES, LABELS, time_warp=False, progress=False)
    args = parse_args(["--out", str(tmp_path / "m.pt"), "--single-iters", "0", "--rollout-iters", "1",
                       "--rollout-primitives", "2", "--batch", "8", "--prior-share", "0.5",
                       "--self-skate-weight", "30", "--contact-weight", "1", "--planted-floor-weight", "10",
                       "--lowest-foot-weight", "10"])
    first = Trainer(args, data, LABELS, STYLES)
    MotionPrimitiveModel(first.net, LABELS, STYLES, {"training_command": "python -m core.motion.train x",
                                                      "iterations": 5, "training_minutes": 1.0}).save(tmp_path / "a.pt")
    trainer = Trainer(args, data, LABELS, STYLES)
    trainer.init_from(tmp_path / "a.pt")
    assert trainer.commands == ["python -m core.motion.train x"]
    before = [p.detach().clone() for p in trainer.net.parameters()]
    record = trainer.train_step()
    assert record["stage"] == 2
    for key in ("total", "joint_m", "self_skate", "contact", "planted_floor", "lowest_foot"):
        assert key in record and record[key] == record[key] and abs(record[key]) < 1e3
    assert any(not torch.equal(a, b) for a, b in zip(before, trainer.net.parameters()))


def test_contact_skate_counts_only_the_metric_contact_pairs():
    from core.motion.losses import contact_skate_loss
    assert contact_skate_loss(feet_motion([0.0] * 4)) < 1e-5
    # 0.2 cm/frame (6 cm/s) on the floor: the loss is that step, not diluted by swing feet
    slide = contact_skate_loss(feet_motion([0.002] * 4))
    assert abs(float(slide) - 0.002) < 1e-4
    mixed = feet_motion([0.002, 0.05, 0.002, 0.05])  # two feet swing at 1.5 m/s
    assert abs(float(contact_skate_loss(mixed)) - 0.002) < 1e-4
    # a foot 10 cm above its planted height is not in contact
    lifted = feet_motion([0.002] * 4, heights=[h + 0.1 for h in FOOT_PLANTED_HEIGHT])
    assert contact_skate_loss(lifted) == 0
    # gradients slow the planted foot down
    joints = feet_motion([0.002] * 4).requires_grad_(True)
    contact_skate_loss(joints).backward()
    assert joints.grad[0, -1, FOOT_JOINTS[0], 0] > 0  # descent pulls the last frame back
    total = physical_losses(feet_motion([0.002] * 4), LossWeights(contact_skate=100))
    assert abs(float(total["total"]) - 100 * float(slide)) < 1e-3


def test_excess_acceleration_costs_trembling_not_smooth_motion():
    from core.motion.losses import excess_acceleration_loss
    reference = torch.full((22,), 5.0)   # m/s²
    t = torch.arange(40, dtype=torch.float32) / 30.0
    smooth = torch.zeros(2, 40, 22, 3)
    smooth[..., 1] = (1.2 * t)[None, :, None]                      # walking pace, no acceleration
    smooth[..., 2] = 0.02 * torch.sin(2 * torch.pi * 2 * t)[None, :, None]   # 2 Hz bob: ~3 m/s² at most
    assert float(excess_acceleration_loss(smooth, reference)) == 0.0
    trembling = smooth.clone()
    trembling[..., 0] += 0.01 * (-1.0) ** torch.arange(40)[None, :, None]     # ±1 cm every frame: ~36 m/s²
    excess = excess_acceleration_loss(trembling.requires_grad_(True), reference)
    assert float(excess) > 20.0
    excess.backward()
    assert torch.isfinite(trembling.grad).all() and float(trembling.grad.abs().sum()) > 0


def test_held_height_costs_only_leaving_the_seat():
    from core.motion.losses import held_height_loss
    seed = torch.tensor([0.45, 0.15])
    stay = seed[:, None] + 0.02 * torch.sin(torch.linspace(0, 6, 40))[None]   # shifting on the seat
    assert float(held_height_loss(stay, seed)) == 0.0
    rise = seed[:, None] + torch.linspace(0, 0.4, 40)[None]                    # getting up
    assert float(held_height_loss(rise, seed)) > 0.1
