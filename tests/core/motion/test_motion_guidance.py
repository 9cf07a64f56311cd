"""Classifier guidance: the classifiers learn what tells styles and types apart, their losses
prefer the requested class and pass gradients to the joints, and requests are well formed."""
from types import SimpleNamespace

import numpy as np
import pytest
import torch

from core.motion.guidance import Guidance

LABELS = ("idle", "walk", "turn_left", "turn_right", "side_step", "walk_back", "sit_down")
STYLES = ("none", "brisk", "slow")


def _walk_clip(speed: float, style: str, label: int, frames: int = 240, seed: int = 0):
    """A body of 22 joints carried forward at `speed` m/s with a small bounce: enough for the
    window features (travel, speeds, heights) to tell speeds apart."""
    rng = np.random.default_rng(seed)
    rest = rng.normal(0, 0.3, (22, 3))
    rest[:, 2] = np.abs(rest[:, 2]) + 0.5
    rest[1], rest[2] = [-0.1, 0, 0.9], [0.1, 0, 0.9]      # hips: left at -x, right at +x, facing +y
    t = np.arange(frames) / 30.0
    joints = np.repeat(rest[None], frames, axis=0)
    joints[:, :, 1] += speed * t[:, None]
    joints[:, :, 2] += 0.02 * np.sin(2 * np.pi * 2 * speed * t)[:, None]
    return SimpleNamespace(joints=joints, labels=np.full(frames, label), style=style)


@pytest.fixture(scope="module")
def guidance():
    torch.manual_seed(0)
    walk = LABELS.index("walk")
    clips = [_walk_clip(1.6 + 0.05 * i, "brisk", walk, seed=i) for i in range(4)]
    clips += [_walk_clip(0.6 + 0.05 * i, "slow", walk, seed=10 + i) for i in range(4)]
    clips += [_walk_clip(0.0, "none", LABELS.index("idle"), seed=20 + i) for i in range(4)]
    return Guidance.build(clips, LABELS, STYLES, seed=0, steps=300)


def test_classifiers_separate_their_classes(guidance):
    assert guidance.style_accuracy > 0.95
    assert guidance.label_accuracy > 0.95
    assert [STYLES[i] for i in guidance.style_classes] == ["brisk", "slow"]


def test_losses_prefer_the_requested_style_and_reach_the_joints(guidance):
    clip = _walk_clip(1.7, "brisk", LABELS.index("walk"), frames=40, seed=99)
    joints = torch.tensor(clip.joints[None], dtype=torch.float32, requires_grad=True)
    walk = torch.tensor([LABELS.index("walk")])
    _, right = guidance.losses(joints, walk, torch.tensor([STYLES.index("brisk")]))
    _, wrong = guidance.losses(joints, walk, torch.tensor([STYLES.index("slow")]))
    assert float(right.detach()) < float(wrong.detach())
    wrong.backward()
    assert joints.grad is not None and float(joints.grad.abs().sum()) > 0


def test_style_loss_is_zero_without_a_style_request(guidance):
    joints = torch.tensor(_walk_clip(1.0, "none", 1, frames=30).joints[None], dtype=torch.float32)
    label_ce, style_ce = guidance.losses(joints, torch.tensor([LABELS.index("idle")]), torch.tensor([len(STYLES)]))
    assert float(style_ce) == 0.0 and float(label_ce) > 0.0


def test_requests_follow_the_seed(guidance):
    walk, sit = LABELS.index("walk"), LABELS.index("sit_down")
    seeds = torch.tensor([walk] * 400 + [sit] * 50)
    labels, styles, asked = guidance.requests(seeds, len(STYLES), torch.Generator().manual_seed(0))
    assert asked[:400].all() and not asked[400:].any()   # a seed mid-transition gets no request
    names = {LABELS[i] for i in labels[:400].tolist()}
    assert names == {"idle", "walk", "turn_left", "turn_right", "side_step", "walk_back"}
    walking = labels[:400] == walk
    assert set(styles[:400][walking].tolist()) == {STYLES.index("brisk"), STYLES.index("slow")}
    assert set(styles[:400][~walking].tolist()) == {len(STYLES)}


def test_seated_and_lying_seeds_are_asked_to_stay():
    labels = LABELS + ("seated", "lying")
    walk = labels.index("walk")
    clips = [_walk_clip(1.5, "brisk", walk, seed=1), _walk_clip(0.7, "slow", walk, seed=2),
             _walk_clip(0.0, "none", labels.index("seated"), seed=3), _walk_clip(0.0, "none", labels.index("lying"), seed=4)]
    g = Guidance.build(clips, labels, STYLES, seed=0, steps=50)
    seeds = torch.tensor([labels.index("seated"), labels.index("lying")] * 10)
    wanted, styles, asked = g.requests(seeds, len(STYLES), torch.Generator().manual_seed(1))
    assert asked.all() and torch.equal(wanted, seeds) and (styles == len(STYLES)).all()


def test_rollout_training_step_with_guidance(tmp_path):
    """A rollout fine-tuning step with guided rows: both cross-entropies are recorded and finite."""
    from core.motion.train import Trainer, parse_args
    from core.motion.windows import build_window_set
    from tests.core.motion.test_motion_primitive_api import LABELS as API_LABELS, STYLES as API_STYLES, synthetic_clip

    torch.set_num_threads(1)
    clips = [synthetic_clip(frames=80, style="old"), synthetic_clip(name="b", frames=80, heading=-0.5, style="old"),
             synthetic_clip(name="c", frames=80, heading=1.0)]
    data = build_window_set(clips, API_STYLES, API_LABELS, time_warp=False, progress=False)
    args = parse_args(["--out", str(tmp_path / "m.pt"), "--single-iters", "0", "--rollout-iters", "1",
                       "--rollout-primitives", "3", "--batch", "16", "--guidance-share", "0.5",
                       "--label-guidance-weight", "0.3", "--style-guidance-weight", "0.3"])
    trainer = Trainer(args, data, API_LABELS, API_STYLES)
    trainer.guidance = Guidance.build(clips, API_LABELS, API_STYLES, seed=0, steps=50)
    record = trainer.train_step()
    assert record["stage"] == 2
    for key in ("total", "joint_m", "label_ce", "style_ce"):
        assert key in record and np.isfinite(record[key]) and record[key] >= 0.0


def test_data_without_styled_walking_guides_the_type_only():
    walk = LABELS.index("walk")
    clips = [_walk_clip(1.2, "none", walk, seed=1), _walk_clip(0.0, "none", LABELS.index("idle"), seed=2)]
    g = Guidance.build(clips, LABELS, STYLES, seed=0, steps=50)
    assert g.style_classifier is None and len(g.style_classes) == 0
    wanted, styles, asked = g.requests(torch.tensor([walk] * 20), len(STYLES), torch.Generator().manual_seed(0))
    assert (styles == len(STYLES)).all() and asked.all()
    joints = torch.tensor(clips[0].joints[None, :30], dtype=torch.float32)
    label_ce, style_ce = g.losses(joints, torch.tensor([walk]), torch.tensor([len(STYLES)]))
    assert float(style_ce) == 0.0 and torch.isfinite(label_ce)


def test_window_speeds_ignore_trembling():
    """A limb trembling by ±1 cm every frame must not look like a faster walk to the classifiers."""
    from core.motion.label_classifier import window_features
    clip = _walk_clip(1.2, "brisk", LABELS.index("walk"), frames=30, seed=5)
    trembling = clip.joints.copy()
    trembling[:, 20:22, 0] += 0.01 * (-1.0) ** np.arange(30)[:, None]   # both wrists
    a, b = window_features(clip.joints[None]), window_features(trembling[None])
    frame_speed_gain = 0.02 * 30   # what a frame-to-frame speed would add: 0.6 m/s
    assert np.abs(a - b).max() < 0.1 * frame_speed_gain
