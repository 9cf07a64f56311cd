"""Classifier guidance: teaching the decoder to obey a requested motion type and style.

In the corpus every window's seed frames already have the style of its future (a clip has
one style), so a decoder trained on reconstruction alone learns to continue the seed's style
and can ignore the style it is asked for; asked for "elderly" after a brisk walk, it keeps
walking briskly. No clip shows the switch, so the signal has to come from elsewhere: a small
classifier, trained on real windows, reads one second of the decoder's own rollout, and its
cross-entropy against the requested label and style is a training loss. The physical losses
on the same rollouts keep the motion a person's motion while it changes style.

Guidance classifiers are small MLPs on the physical window features of
core.motion.label_classifier; the evaluation judges control with a separately trained
logistic regression, so the decoder is not graded by the network that trained it.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch
from torch import nn

from core.motion.label_classifier import WINDOW, clip_windows, window_feature_tensor

# What guidance asks for, by the seed's own type. A standing body may be asked for any kind of
# locomotion, which it can switch to at once. A seated or lying body is asked to stay so:
# a decoder fed its own frames for a minute drifts out of a pose it saw for seconds, and
# getting up is a transition of its own (stand_up, get_up), asked for in context. Seeds in
# the middle of a transition are not guided.
GUIDED_LABELS = ("idle", "walk", "turn_left", "turn_right", "side_step", "walk_back")
HELD_LABELS = ("seated", "lying")
NO_STYLE = "none"


class WindowClassifier(nn.Module):
    """Standardised window features -> class logits (two hidden layers)."""

    def __init__(self, mean: torch.Tensor, std: torch.Tensor, n_classes: int, hidden: int = 64):
        super().__init__()
        self.register_buffer("mean", mean)
        self.register_buffer("std", std)
        self.net = nn.Sequential(nn.Linear(len(mean), hidden), nn.SiLU(), nn.Dropout(0.1),
                                 nn.Linear(hidden, hidden), nn.SiLU(), nn.Linear(hidden, n_classes))

    def forward(self, features: torch.Tensor) -> torch.Tensor:
        return self.net((features - self.mean) / self.std)


def fit_classifier(x: torch.Tensor, y: torch.Tensor, n_classes: int, seed: int, steps: int = 1500) -> WindowClassifier:
    """Class-balanced cross-entropy, full batch, Adam; frozen afterwards."""
    torch.manual_seed(seed)
    # a floor on the spread: a feature nearly constant in the data must not blow up on new motion
    clf = WindowClassifier(x.mean(0), x.std(0).clamp_min(1e-2), n_classes)
    counts = torch.bincount(y, minlength=n_classes).float().clamp_min(1.0)
    weight = (1.0 / counts) / (1.0 / counts).mean()
    opt = torch.optim.Adam(clf.parameters(), lr=3e-3, weight_decay=1e-4)
    for _ in range(steps):
        opt.zero_grad()
        nn.functional.cross_entropy(clf(x), y, weight=weight).backward()
        opt.step()
    clf.eval()
    for param in clf.parameters():
        param.requires_grad_(False)
    return clf


@dataclass
class Guidance:
    label_classifier: WindowClassifier     # over all model labels
    style_classifier: WindowClassifier | None   # over `style_classes`, trained on walking windows
                                                # (None: no styled walking in the data, e.g. CMU only)
    guided_labels: torch.Tensor            # model label indices a standing seed may be asked for
    held_labels: torch.Tensor              # model label indices a seed of that label is asked to keep
    style_classes: torch.Tensor            # model style index of each style class
    walk: int                              # model label index of walking
    label_accuracy: float                  # on the training windows (a sanity number)
    style_accuracy: float

    @classmethod
    def build(cls, clips, labels: tuple[str, ...], styles: tuple[str, ...], seed: int, steps: int = 1500) -> "Guidance":
        walk = labels.index("walk")
        style_names = [s for s in styles if s != NO_STYLE]
        xs, ys, sx, sy = [], [], [], []
        for clip in clips:
            windows, y = clip_windows(np.asarray(clip.joints), np.asarray(clip.labels))
            if not len(windows):
                continue
            features = window_feature_tensor(torch.as_tensor(windows, dtype=torch.float32))
            xs.append(features); ys.append(torch.as_tensor(y, dtype=torch.long))
            keep = torch.as_tensor(y == walk)
            if clip.style in style_names and bool(keep.any()):
                sx.append(features[keep]); sy.append(torch.full((int(keep.sum()),), style_names.index(clip.style)))
        x, y = torch.cat(xs), torch.cat(ys)
        label_clf = fit_classifier(x, y, len(labels), seed, steps)
        style_clf, style_acc = None, float("nan")
        if sx:
            x_s, y_s = torch.cat(sx), torch.cat(sy)
            present = sorted(set(y_s.tolist()))   # styles with walking windows in this data
            style_names = [style_names[i] for i in present]
            y_s = torch.as_tensor([present.index(v) for v in y_s.tolist()])
            style_clf = fit_classifier(x_s, y_s, len(style_names), seed + 1, steps)
            with torch.no_grad():
                style_acc = float((style_clf(x_s).argmax(1) == y_s).float().mean())
        else:
            style_names = []
        with torch.no_grad():
            label_acc = float((label_clf(x).argmax(1) == y).float().mean())
        guided = torch.tensor([labels.index(n) for n in GUIDED_LABELS if n in labels])
        held = torch.tensor([labels.index(n) for n in HELD_LABELS if n in labels], dtype=torch.long)
        return cls(label_clf, style_clf, guided, held,
                   torch.tensor([styles.index(s) for s in style_names], dtype=torch.long), walk, label_acc, style_acc)

    def requests(self, seed_labels: torch.Tensor, n_styles_any: int,
                 generator: torch.Generator) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        """What to ask of rollouts from seeds whose last frame has `seed_labels` (B,): requested
        labels (B,), styles (B,) (a random style for walking, "any" = n_styles_any otherwise) and
        which rows have a request at all (B,) bool."""
        batch = len(seed_labels)
        labels = self.guided_labels[torch.randint(len(self.guided_labels), (batch,), generator=generator)]
        standing = torch.isin(seed_labels, self.guided_labels)
        held = torch.isin(seed_labels, self.held_labels)
        labels = torch.where(held, seed_labels, labels)
        styles = torch.full_like(labels, n_styles_any)
        if len(self.style_classes):
            pick = self.style_classes[torch.randint(len(self.style_classes), (batch,), generator=generator)]
            styles = torch.where(labels == self.walk, pick, styles)
        return labels, styles, standing | held

    def losses(self, joints: torch.Tensor, labels: torch.Tensor, styles: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """Cross-entropies of the last second of world joints (B, T >= WINDOW, 22, 3) against the
        requested labels (B,) and styles (B,) (style only where walking with a style was asked)."""
        features = window_feature_tensor(joints[:, -WINDOW:])
        label_ce = nn.functional.cross_entropy(self.label_classifier(features), labels)
        match = styles[:, None] == self.style_classes[None]
        styled = match.any(1)
        if self.style_classifier is None or not bool(styled.any()):
            return label_ce, joints.new_zeros(())
        target = match[styled].float().argmax(1)
        style_ce = nn.functional.cross_entropy(self.style_classifier(features[styled]), target)
        return label_ce, style_ce


__all__ = ["GUIDED_LABELS", "HELD_LABELS", "Guidance", "WindowClassifier", "fit_classifier"]
