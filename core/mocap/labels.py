"""Per-frame motion labels of a retargeted clip.

From the dataset's own label where there is one (Bandai's content label gives the clip's kind
of motion) and from the motion itself: frames where the body stands still are idle; walking
frames whose heading turns faster than TURN_RATE are turns; for sitting and lying clips the
pelvis height splits the clip into standing, going down, down (seated or lying) and getting up.
"""
from __future__ import annotations

import numpy as np
from scipy.ndimage import uniform_filter1d

from .vocabulary import MOTION_LABELS  # shared with the directions file
LABEL_INDEX = {name: i for i, name in enumerate(MOTION_LABELS)}
MIRRORED_LABEL = {"turn_left": "turn_right", "turn_right": "turn_left"}

MOVING_SPEED = 0.15      # m/s of the pelvis over the ground, averaged over half a second
TURN_RATE = np.radians(30.0)  # rad/s of heading, averaged over a second
LYING_PELVIS = 0.3       # m: a pelvis lower than this when down is lying, not sitting
DOWN_DROP = 0.10         # m below standing height before a clip counts as going down at all
LEVEL_BAND = 0.05        # m around the standing and the down height that counts as "at" it
STRAIGHT_THIGH_DEG = 30.0  # thighs closer to vertical than this: standing
SEATED_THIGH_DEG = 40.0    # thighs further from vertical than this (with a low pelvis): seated


def heading(joints: np.ndarray) -> np.ndarray:
    """Unwrapped heading (T,) in radians about +z, from the hip line (0 = facing +y)."""
    left = joints[:, 1] - joints[:, 2]  # SMPL-X left_hip - right_hip
    forward = np.stack([-left[:, 1], left[:, 0]], axis=-1)  # z x left, on the floor
    return np.unwrap(np.arctan2(-forward[:, 0], forward[:, 1]))


def _smooth(x: np.ndarray, frames: int) -> np.ndarray:
    return uniform_filter1d(x, size=max(int(frames), 1), axis=0, mode="nearest")


def locomotion_labels(joints: np.ndarray, fps: float, kind: str) -> np.ndarray:
    """Labels (T,) for a locomotion clip of a given kind: walk, turn_left, turn_right,
    walk_back or side_step (the dataset's label, or walk where there is none).

    Still frames are idle. In walking clips, frames turning faster than TURN_RATE (left is
    counterclockwise seen from above) are turn_left / turn_right, moving or not; in a clip the
    dataset calls a turn, half that rate the labelled way suffices and the rest is walk."""
    if kind not in ("walk", "turn_left", "turn_right", "walk_back", "side_step"):
        raise ValueError(f"not a locomotion kind: {kind!r}")
    pelvis = joints[:, 0]
    speed = np.zeros(len(pelvis))
    if len(pelvis) > 1:
        speed = np.linalg.norm(np.gradient(pelvis[:, :2], 1.0 / fps, axis=0), axis=-1)
    speed = _smooth(speed, fps / 2)
    moving_label = "walk" if kind.startswith("turn") else kind
    labels = np.where(speed > MOVING_SPEED, LABEL_INDEX[moving_label], LABEL_INDEX["idle"])
    if moving_label == "walk" and len(pelvis) > 1:
        rate = _smooth(np.gradient(heading(joints), 1.0 / fps), fps)
        left = TURN_RATE / 2 if kind == "turn_left" else np.inf if kind == "turn_right" else TURN_RATE
        right = TURN_RATE / 2 if kind == "turn_right" else np.inf if kind == "turn_left" else TURN_RATE
        labels = np.where(rate > left, LABEL_INDEX["turn_left"], labels)
        labels = np.where(rate < -right, LABEL_INDEX["turn_right"], labels)
    return labels.astype(np.int64)


def interaction_labels(joints: np.ndarray, fps: float, feet_down: np.ndarray | None = None) -> np.ndarray:
    """Labels (T,) for a clip that sits or lies down: by pelvis height.

    Standing height is the 75th percentile of pelvis height where the thighs hang straight, the down
    height its 5th percentile; down frames also need bent thighs (or a lying pelvis).
    Frames near standing height are locomotion (idle/walk/turns), near the down height seated
    (or lying, below LYING_PELVIS), and the stretches between are sit_down / stand_up (or
    lie_down / get_up) by which way they go; a dip that comes back up is standing.

    `feet_down` (T,) bool, where a foot is on the floor: a stretch of a second or more with no
    foot down is a perch (feet on a stool's rail) and is seated, with the half second before it
    sit_down and the half second after stand_up, wherever the height test saw nothing."""
    labels = _height_labels(joints, fps)
    if feet_down is None:
        return labels
    standing_like = np.isin(labels, [LABEL_INDEX[n] for n in ("idle", "walk", "turn_left", "turn_right")])
    half = int(round(fps / 2))
    padded = np.concatenate([[True], np.asarray(feet_down, dtype=bool), [True]])
    edges = np.flatnonzero(np.diff(padded.astype(np.int8)))
    for start, stop in zip(edges[::2], edges[1::2]):  # runs of feet up
        if stop - start < fps:
            continue
        for a, b, name in ((start - half, start, "sit_down"), (start, stop, "seated"), (stop, stop + half, "stand_up")):
            a, b = max(a, 0), min(b, len(labels))
            labels[a:b] = np.where(standing_like[a:b], LABEL_INDEX[name], labels[a:b])
    return labels


def thigh_flexion(joints: np.ndarray) -> np.ndarray:
    """Mean angle (T,) in degrees of the two thighs from hanging straight down."""
    angles = []
    for hip, knee in ((1, 4), (2, 5)):
        thigh = joints[:, knee] - joints[:, hip]
        cos = -thigh[:, 2] / np.maximum(np.linalg.norm(thigh, axis=-1), 1e-9)
        angles.append(np.degrees(np.arccos(np.clip(cos, -1.0, 1.0))))
    return 0.5 * (angles[0] + angles[1])


def _height_labels(joints: np.ndarray, fps: float) -> np.ndarray:
    z = _smooth(joints[:, 0, 2], fps / 5)
    # Standing height is taken where the thighs hang straight (a perch on a high stool can put
    # the pelvis higher than standing does); down frames need bent thighs or a lying pelvis.
    flexion = _smooth(thigh_flexion(joints), fps / 5)
    upright = flexion < STRAIGHT_THIGH_DEG
    standing = np.percentile(z[upright] if upright.sum() > fps / 2 else z, 75)
    down = np.percentile(z, 5)
    labels = locomotion_labels(joints, fps, "walk")
    if standing - down < DOWN_DROP:
        return labels
    lying = down < LYING_PELVIS
    is_down = (z < down + LEVEL_BAND) & ((flexion > SEATED_THIGH_DEG) | (z < LYING_PELVIS))
    state = np.where(z > standing - LEVEL_BAND, 1, np.where(is_down, -1, 0))
    names = ("lie_down", "lying", "get_up") if lying else ("sit_down", "seated", "stand_up")
    labels = np.where(state == -1, LABEL_INDEX[names[1]], labels)
    n = len(z)
    t = 0
    while t < n:
        if state[t] != 0:
            t += 1
            continue
        stop = t
        while stop < n and state[stop] == 0:
            stop += 1
        before = state[t - 1] if t > 0 else -state[stop] if stop < n else 1
        after = state[stop] if stop < n else -before
        if before == 1 and after == -1:
            labels[t:stop] = LABEL_INDEX[names[0]]
        elif before == -1 and after == 1:
            labels[t:stop] = LABEL_INDEX[names[2]]
        elif before == -1:
            labels[t:stop] = LABEL_INDEX[names[1]]
        t = stop
    return labels.astype(np.int64)


def mirror_labels(labels: np.ndarray) -> np.ndarray:
    """Labels of the left/right mirrored clip (turns swap sides)."""
    table = np.array([LABEL_INDEX[MIRRORED_LABEL.get(name, name)] for name in MOTION_LABELS])
    return table[labels]
