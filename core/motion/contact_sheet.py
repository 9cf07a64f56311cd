"""Contact sheets: generated rollouts next to real clips of the same label, as stick figures.

Each row shows poses every half second seen from the side of the body's starting heading, so
gait, crouching and lying read at a glance, and a top view of the pelvis path beside them.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import torch

from core.motion import kinematics
from core.motion.canonical import heading_frame, points_to_canonical

POSES = 10
STEP = 15  # frames between drawn poses (0.5 s)
LOCOMOTION = ("idle", "walk", "turn_left", "turn_right", "side_step", "walk_back")
INTERACTION = ("sit_down", "seated", "stand_up", "lie_down", "lying", "get_up")


def _canonical(joints: np.ndarray) -> np.ndarray:
    j = torch.as_tensor(joints, dtype=torch.float32)[None]
    r, o = heading_frame(j[:, 0])
    return points_to_canonical(j, r, o)[0].numpy()


def _draw_row(ax_poses, ax_top, joints: np.ndarray, title: str, color: str) -> None:
    parents = kinematics.BODY_PARENTS
    c = _canonical(joints)
    for k in range(POSES):
        t = min(k * STEP, len(c) - 1)
        pose = c[t]
        x_shift = k * 0.9 - pose[0, 1]
        for j, p in enumerate(parents):
            if p >= 0:
                ax_poses.plot([pose[p, 1] + x_shift, pose[j, 1] + x_shift], [pose[p, 2], pose[j, 2]],
                              color=color, lw=1.4)
    ax_poses.axhline(0.0, color="0.6", lw=0.8)
    ax_poses.set_xlim(-0.7, POSES * 0.9)
    ax_poses.set_ylim(-0.05, 1.9)
    ax_poses.set_aspect("equal")
    ax_poses.set_xticks([]); ax_poses.set_yticks([])
    ax_poses.set_title(title, fontsize=8, loc="left")
    ax_top.plot(c[:, 0, 0], c[:, 0, 1], color=color, lw=1.0)
    ax_top.plot(c[0, 0, 0], c[0, 0, 1], "o", color=color, ms=3)
    ax_top.set_aspect("equal", adjustable="datalim")
    ax_top.set_xticks([]); ax_top.set_yticks([])


def _real_example(clips, label: int, length: int):
    best = None
    for clip in clips:
        lab = np.asarray(clip.labels)
        mask = np.concatenate([[False], lab == label, [False]])
        edges = np.flatnonzero(np.diff(mask.astype(int)))
        for s, e in zip(edges[::2], edges[1::2]):
            if best is None or e - s > best[2] - best[1]:
                best = (clip, s, e)
    if best is None:
        return None
    clip, s, e = best
    return np.asarray(clip.joints)[s:min(e, s + length)], clip.name


def write_contact_sheets(model, rollouts: dict, clips, out_dir: Path, name: str = "motion_primitive") -> list[str]:
    """rollouts: label -> (joints (N, T, 22, 3), seeds). Writes <name>_locomotion.png and
    <name>_interaction.png in out_dir; returns their file names."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    out_dir.mkdir(parents=True, exist_ok=True)
    written = []
    length = POSES * STEP
    for family, names in (("locomotion", LOCOMOTION), ("interaction", INTERACTION)):
        names = [n for n in names if n in rollouts and n in model.labels]
        if not names:
            continue
        fig = plt.figure(figsize=(10, 1.3 * 2 * len(names)))
        grid = fig.add_gridspec(2 * len(names), 2, width_ratios=[5, 1])
        for i, label in enumerate(names):
            real = _real_example(clips, model.labels.index(label), length)
            ax, top = fig.add_subplot(grid[2 * i, 0]), fig.add_subplot(grid[2 * i, 1])
            if real is not None:
                _draw_row(ax, top, real[0], f"{label}: real ({real[1]})", "tab:blue")
            gen = rollouts[label][0][0]
            ax, top = fig.add_subplot(grid[2 * i + 1, 0]), fig.add_subplot(grid[2 * i + 1, 1])
            _draw_row(ax, top, gen[:length], f"{label}: generated (poses every 0.5 s; top view: 60 s pelvis path)",
                      "tab:red")
            top.plot(*_canonical(gen)[:, 0, :2].T, color="tab:red", lw=0.5, alpha=0.6)
        fig.tight_layout()
        path = out_dir / f"{name}_{family}.png"
        fig.savefig(path, dpi=80)
        plt.close(fig)
        written.append(path.name)
    return written


SHEET_STYLES = ("normal", "old", "exhausted", "happy", "proud")


def _real_style_example(clips, label: int, style: str, length: int):
    return _real_example([c for c in clips if c.style == style], label, length)


def write_style_sheet(model, clips, out_dir: Path, name: str = "motion_primitive", seconds: float = 8.0,
                      styles=SHEET_STYLES, seed: int = 0) -> str | None:
    """Walks asked for each of `styles` from one and the same seed, next to a real walk of
    that style; poses from the third second on, after the switch. Writes <name>_styles.png."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    if "walk" not in model.labels or "walk" not in model.seed_bank:
        return None
    styles = [s for s in styles if s in model.styles]
    walk = model.labels.index("walk")
    length = POSES * STEP
    start = 2 * 30
    n_primitives = int(np.ceil((start + length) / model.n_future))
    seed_frames = model.example_seed("walk")
    rows = []
    for style in styles:
        real = _real_style_example(clips, walk, style, length)
        out = model.rollout(seed_frames, "walk", max(n_primitives, int(seconds * 30 / model.n_future)), style=style,
                            generator=torch.Generator().manual_seed(seed))
        rows.append((style, real, out.joints[0].numpy()[start:start + length]))
    if not rows:
        return None
    fig = plt.figure(figsize=(10, 1.3 * 2 * len(rows)))
    grid = fig.add_gridspec(2 * len(rows), 2, width_ratios=[5, 1])
    for i, (style, real, gen) in enumerate(rows):
        if real is not None:
            _draw_row(fig.add_subplot(grid[2 * i, 0]), fig.add_subplot(grid[2 * i, 1]), real[0],
                      f"walk, {style}: real ({real[1]})", "tab:blue")
        _draw_row(fig.add_subplot(grid[2 * i + 1, 0]), fig.add_subplot(grid[2 * i + 1, 1]), gen,
                  f"walk, {style}: generated from the same seed for every style (poses every 0.5 s from 2 s on)",
                  "tab:red")
    fig.tight_layout()
    path = Path(out_dir) / f"{name}_styles.png"
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=80)
    plt.close(fig)
    return path.name
