"""Training data: clips of the corpus cut into windows of seed frames + primitives.

Clips are kept whole (concatenated, with an index of valid window starts), so a window of any
length can be drawn at any frame: 12 frames for one primitive, 2 + 10·K frames for rollout
fine-tuning. Augmentation is only what real people do: the corpus is already mirrored, clips
are replayed a little faster or slower (time warping) within natural speeds, and sitting clips
are replayed on seats a few centimetres higher and lower (core.motion.seat_height).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

from core.errors import InputError
from core.motion import kinematics
from core.motion.features import BodyFrames, N_BODY

# Speed factors for time warping. Walking cadence varies by about ±10-15 % between people and
# moods; sitting down and lying down vary more, and there are few such clips, so they get more.
LOCOMOTION_WARPS = (0.9, 1.1)
INTERACTION_WARPS = (0.8, 0.9, 1.12, 1.25)
INTERACTION_LABELS = ("sit_down", "seated", "stand_up", "lie_down", "lying", "get_up")


@dataclass
class WindowSet:
    """All frames of a set of clips, in world coordinates, ready to gather windows from."""
    pelvis: torch.Tensor       # (N, 3)
    root6d: torch.Tensor       # (N, 6)
    pose6d: torch.Tensor       # (N, 21, 6)
    joints: torch.Tensor       # (N, 22, 3)
    labels: torch.Tensor       # (N,) int64 into MOTION_LABELS
    clip_of_frame: torch.Tensor  # (N,) int64
    clip_start: torch.Tensor   # (C,) first frame of each clip
    clip_length: torch.Tensor  # (C,)
    clip_style: torch.Tensor   # (C,) int64 into styles
    clip_betas: torch.Tensor   # (C, 10)
    rest_joints: torch.Tensor  # (C, 22, 3) unposed joints of each clip's body
    clip_names: list[str]

    def valid_starts(self, length: int) -> torch.Tensor:
        """Every frame at which a window of `length` frames fits inside one clip."""
        starts = [torch.arange(s, s + n - length + 1) for s, n in
                  zip(self.clip_start.tolist(), self.clip_length.tolist()) if n >= length]
        if not starts:
            raise InputError(f"no clip has {length} frames: windows cannot be cut")
        return torch.cat(starts)

    def gather(self, starts: torch.Tensor, length: int) -> tuple[BodyFrames, torch.Tensor, torch.Tensor]:
        """Windows (B,) starting at `starts` -> (world frames, per-frame labels (B, L), clip ids (B,))."""
        idx = starts[:, None] + torch.arange(length)[None, :]
        b = starts.shape[0]
        root = kinematics.matrix_from_6d(self.root6d[idx])
        pose = kinematics.matrix_from_6d(self.pose6d[idx].reshape(b, length, N_BODY, 6))
        frames = BodyFrames(self.pelvis[idx], root, pose, self.joints[idx])
        return frames, self.labels[idx], self.clip_of_frame[starts]


def _resample(values: np.ndarray, speed: float) -> np.ndarray:
    """Linear resampling along time of (T, ...) values at `speed` times the original pace."""
    t_old = np.arange(values.shape[0])
    t_new = np.arange(0.0, values.shape[0] - 1 + 1e-9, speed)
    flat = values.reshape(values.shape[0], -1)
    out = np.stack([np.interp(t_new, t_old, flat[:, k]) for k in range(flat.shape[1])], axis=1)
    return out.reshape((len(t_new),) + values.shape[1:])


def _resample_labels(labels: np.ndarray, speed: float) -> np.ndarray:
    t_new = np.arange(0.0, labels.shape[0] - 1 + 1e-9, speed)
    return labels[np.rint(t_new).astype(int)]


def _variants(clip, motion_labels: tuple[str, ...], seat_heights: bool):
    """(name suffix, trans, root_orient, pose_body, joints) of the clip and of its seat-height variants."""
    yield "", np.asarray(clip.trans), np.asarray(clip.root_orient), np.asarray(clip.pose_body), np.asarray(clip.joints)
    if not seat_heights:
        return
    from core.motion.seat_height import SEAT_SHIFTS_M, seat_height_variant, sitting_weight
    weight = sitting_weight(np.asarray(clip.joints)[:, 0, 2], np.asarray(clip.labels), motion_labels)
    if weight is None:
        return
    for shift in SEAT_SHIFTS_M:
        variant = seat_height_variant(clip.trans, clip.root_orient, clip.pose_body, clip.betas, weight, shift,
                                      kinematics.body_model())
        if variant is not None:
            yield f"{100 * shift:+.0f}cm", *variant


def build_window_set(clips, styles: tuple[str, ...], motion_labels: tuple[str, ...],
                     time_warp: bool = True, progress: bool = True, seat_heights: bool = False) -> WindowSet:
    """Clips of the corpus (world frame, 30 fps) -> WindowSet, with time-warped copies.

    Rotations are resampled in 6D and re-orthonormalised: between neighbouring frames at 30 fps
    the difference from a true slerp is far below mocap noise. Joints of warped copies come from
    forward kinematics of the warped parameters, so parameters and joints stay consistent.
    """
    from tqdm import tqdm

    interaction = {motion_labels.index(name) for name in INTERACTION_LABELS if name in motion_labels}
    style_index = {name: i for i, name in enumerate(styles)}
    parts = {k: [] for k in ("pelvis", "root6d", "pose6d", "joints", "labels", "clip")}
    starts, lengths, clip_styles, clip_betas, names = [], [], [], [], []
    rest = []
    n = 0
    for clip in tqdm(clips, desc="windows", disable=not progress):
        if clip.style not in style_index:
            raise InputError(f"clip {clip.name}: style {clip.style!r} is not one of the corpus styles")
        betas = torch.as_tensor(np.asarray(clip.betas, dtype=np.float32))[None]
        rest_joints = kinematics.rest_joints(betas)[0]
        labels = np.asarray(clip.labels, dtype=np.int64)
        warps = [1.0]
        if time_warp:
            has_interaction = bool(set(np.unique(labels).tolist()) & interaction)
            warps += list(INTERACTION_WARPS if has_interaction else LOCOMOTION_WARPS)
        for suffix, _, root_orient, pose_body, clip_joints in _variants(clip, motion_labels, seat_heights):
            root6d = kinematics.matrix_to_6d(kinematics.matrix_from_axis_angle(
                torch.as_tensor(np.asarray(root_orient, dtype=np.float32)))).numpy()
            pose6d = kinematics.matrix_to_6d(kinematics.matrix_from_axis_angle(
                torch.as_tensor(np.asarray(pose_body, dtype=np.float32)).reshape(-1, N_BODY, 3))).numpy()
            pelvis = np.asarray(clip_joints, dtype=np.float32)[:, 0]
            for speed in warps:
                if speed == 1.0:
                    p, r, q, lab = pelvis, root6d, pose6d, labels
                    joints = np.asarray(clip_joints, dtype=np.float32)
                else:
                    p = _resample(pelvis, speed).astype(np.float32)
                    r = _resample(root6d, speed).astype(np.float32)
                    q = _resample(pose6d, speed).astype(np.float32)
                    lab = _resample_labels(labels, speed)
                    # re-orthonormalise the interpolated rotations before they are used for joints
                    r = kinematics.matrix_to_6d(kinematics.matrix_from_6d(torch.as_tensor(r))).numpy()
                    q = kinematics.matrix_to_6d(kinematics.matrix_from_6d(torch.as_tensor(q))).numpy()
                    joints = kinematics.joints_from_matrices(
                        kinematics.matrix_from_6d(torch.as_tensor(r))[None],
                        kinematics.matrix_from_6d(torch.as_tensor(q))[None],
                        torch.as_tensor(p)[None], betas)[0].numpy()
                t = p.shape[0]
                c = len(starts)
                parts["pelvis"].append(p); parts["root6d"].append(r); parts["pose6d"].append(q)
                parts["joints"].append(joints); parts["labels"].append(lab)
                parts["clip"].append(np.full(t, c, dtype=np.int64))
                starts.append(n); lengths.append(t); n += t
                clip_styles.append(style_index[clip.style])
                clip_betas.append(np.asarray(clip.betas, dtype=np.float32))
                rest.append(rest_joints)
                names.append(clip.name + suffix + ("" if speed == 1.0 else f"@{speed:g}x"))
    if n == 0:
        raise InputError("no clips given: the corpus split is empty")
    cat = {k: torch.as_tensor(np.concatenate(v)) for k, v in parts.items()}
    return WindowSet(cat["pelvis"], cat["root6d"], cat["pose6d"], cat["joints"], cat["labels"],
                     cat["clip"], torch.tensor(starts), torch.tensor(lengths), torch.tensor(clip_styles),
                     torch.as_tensor(np.stack(clip_betas)), torch.stack(rest), names)


def balanced_weights(window_set: WindowSet, starts: torch.Tensor, label_frame: int,
                     n_labels: int, power: float = 0.5) -> torch.Tensor:
    """Sampling weight per window start, ∝ count(label)^-power: rare labels (sitting, lying)
    are drawn more often without drowning the plentiful walking data."""
    labels = window_set.labels[starts + label_frame]
    counts = torch.bincount(labels, minlength=n_labels).float().clamp_min(1.0)
    return counts[labels].pow(-power)
