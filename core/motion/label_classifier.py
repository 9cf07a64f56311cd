"""A small classifier of motion type (and style) from 1 s of joints, trained on real clips.

It exists to check control: if the model is asked for "walk_back" and a classifier that only
ever saw real data calls the result "walk_back", the label conditioning works. Features are
deliberately simple and physical (pelvis height and travel, turning, joint speeds and heights
in the frame of the window's first pose), so the classifier cannot latch onto artefacts.
"""
from __future__ import annotations

import numpy as np
import torch

from core.motion.canonical import heading_frame, points_to_canonical

WINDOW = 30  # frames (1 s at 30 fps)
SPEED_STEP = 5  # frames


def window_features(joints: np.ndarray) -> np.ndarray:
    """joints (N, WINDOW, 22, 3) world -> (N, F) features."""
    j = torch.as_tensor(np.asarray(joints, dtype=np.float32))
    return window_feature_tensor(j).detach().numpy().astype(np.float64)


def window_feature_tensor(j: torch.Tensor) -> torch.Tensor:
    """The same features as a differentiable function of joints (N, T, 22, 3) (training guidance)."""
    rotation, origin = heading_frame(j[:, 0])
    c = points_to_canonical(j, rotation, origin)
    pelvis = c[:, :, 0]
    forward = heading_frame(c[:, -1])[0][:, :, 1]  # final facing in the first frame's axes
    turn = torch.atan2(-forward[:, 0], forward[:, 1])
    # speeds over a sixth of a second: a limb that trembles from frame to frame does not move
    # faster by this measure, so neither this classifier nor the guidance rewards trembling
    speed = (c[:, SPEED_STEP:] - c[:, :-SPEED_STEP]).norm(dim=-1) * (30.0 / SPEED_STEP)
    rel = c - pelvis[:, :, None]
    feats = [pelvis[:, :, 2].mean(1, keepdim=True), pelvis[:, :, 2].std(1, keepdim=True),
             pelvis[:, -1, :2] - pelvis[:, 0, :2], (pelvis[:, -1, 2] - pelvis[:, 0, 2])[:, None],
             turn[:, None], speed.mean(1), c[:, :, :, 2].mean(1), rel[:, :, 15, 1:].mean(1)]
    return torch.cat(feats, dim=1)


class SoftmaxClassifier:
    """Multinomial logistic regression on standardised features (full-batch L-BFGS)."""

    def __init__(self, n_classes: int, l2: float = 1e-3):
        self.n_classes = n_classes
        self.l2 = l2

    def fit(self, x: np.ndarray, y: np.ndarray, class_weight: bool = True) -> "SoftmaxClassifier":
        self.mean = x.mean(0)
        self.std = x.std(0) + 1e-6
        xt = torch.as_tensor((x - self.mean) / self.std, dtype=torch.float64)
        yt = torch.as_tensor(y, dtype=torch.long)
        counts = torch.bincount(yt, minlength=self.n_classes).double().clamp_min(1)
        w = (1.0 / counts) if class_weight else torch.ones(self.n_classes, dtype=torch.float64)
        self.weight = torch.zeros(x.shape[1], self.n_classes, dtype=torch.float64, requires_grad=True)
        self.bias = torch.zeros(self.n_classes, dtype=torch.float64, requires_grad=True)
        opt = torch.optim.LBFGS([self.weight, self.bias], max_iter=300, line_search_fn="strong_wolfe")

        def closure():
            opt.zero_grad()
            loss = torch.nn.functional.cross_entropy(xt @ self.weight + self.bias, yt, weight=w / w.mean())
            loss = loss + self.l2 * self.weight.pow(2).sum()
            loss.backward()
            return loss

        opt.step(closure)
        return self

    def predict(self, x: np.ndarray) -> np.ndarray:
        xt = torch.as_tensor((x - self.mean) / self.std, dtype=torch.float64)
        with torch.no_grad():
            return (xt @ self.weight + self.bias).argmax(1).numpy()


def clip_windows(joints: np.ndarray, labels: np.ndarray, stride: int = 15):
    """Cut (T, 22, 3) joints with (T,) labels into windows; label = the middle frame's label."""
    starts = np.arange(0, len(joints) - WINDOW + 1, stride)
    if len(starts) == 0:
        return np.zeros((0, WINDOW, 22, 3)), np.zeros(0, dtype=int)
    return np.stack([joints[s:s + WINDOW] for s in starts]), labels[starts + WINDOW // 2]
