"""SMPL-X motions and their AMASS-style .npz files, readable by other SMPL-X tools.

File keys (as AMASS's SMPL-X release): trans (T, 3), root_orient (T, 3), pose_body (T, 63),
pose_hand (T, 90), pose_jaw (T, 3), pose_eye (T, 6), poses (T, 165) = all of them in SMPL-X
joint order, betas (B,), gender, mocap_frame_rate, surface_model_type = 'smplx', num_betas.
Any other key is kept in Motion.extras and written back. Hand poses are absolute (flat hand
mean). Frames: see core.body.forward_kinematics.

Only numpy and the standard library are imported: Blender's Python (numpy < 2) uses this too.
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from core.errors import InputError

# keys written by save_motion and interpreted by load_motion; anything else is an extra
_KNOWN_KEYS = {"trans", "root_orient", "pose_body", "pose_hand", "pose_jaw", "pose_eye", "poses", "betas",
               "gender", "mocap_frame_rate", "mocap_framerate", "surface_model_type", "num_betas"}
_GENDERS = ("neutral", "male", "female")


@dataclass
class Motion:
    """One SMPL-X motion: T frames at fps, one body shape."""
    trans: np.ndarray                 # (T, 3) world, metres (SMPL-X translation)
    root_orient: np.ndarray           # (T, 3) axis-angle
    pose_body: np.ndarray             # (T, 63) 21 body joints, axis-angle
    betas: np.ndarray = field(default_factory=lambda: np.zeros(10))  # (B,) usually 10
    gender: str = "neutral"
    fps: float = 30.0
    pose_hand: np.ndarray | None = None   # (T, 90) left 15 joints, then right 15 joints
    pose_jaw: np.ndarray | None = None    # (T, 3)
    pose_eye: np.ndarray | None = None    # (T, 6) left eye, right eye
    extras: dict = field(default_factory=dict)

    def __post_init__(self):
        self.trans = np.asarray(self.trans, dtype=np.float64)
        self.root_orient = np.asarray(self.root_orient, dtype=np.float64)
        self.pose_body = np.asarray(self.pose_body, dtype=np.float64)
        self.betas = np.asarray(self.betas, dtype=np.float64).reshape(-1)
        for name in ("pose_hand", "pose_jaw", "pose_eye"):
            value = getattr(self, name)
            if value is not None:
                setattr(self, name, np.asarray(value, dtype=np.float64))
        self.fps = float(self.fps)
        self.validate("Motion")

    @property
    def num_frames(self) -> int:
        return len(self.trans)

    @property
    def duration(self) -> float:
        """Seconds from the first frame to the last."""
        return (self.num_frames - 1) / self.fps if self.num_frames else 0.0

    @property
    def poses(self) -> np.ndarray:
        """(T, 165): root, body, jaw, eyes, left hand, right hand (zeros where not given)."""
        t = self.num_frames
        parts = [self.root_orient, self.pose_body,
                 np.zeros((t, 3)) if self.pose_jaw is None else self.pose_jaw,
                 np.zeros((t, 6)) if self.pose_eye is None else self.pose_eye,
                 np.zeros((t, 90)) if self.pose_hand is None else self.pose_hand]
        return np.concatenate(parts, axis=1)

    def slice(self, start: int, stop: int | None = None) -> "Motion":
        """Frames start..stop-1 as a new Motion (extras are kept as they are)."""
        cut = slice(start, stop)
        opt = {name: None if getattr(self, name) is None else getattr(self, name)[cut]
               for name in ("pose_hand", "pose_jaw", "pose_eye")}
        return Motion(self.trans[cut], self.root_orient[cut], self.pose_body[cut], self.betas.copy(),
                      self.gender, self.fps, extras=dict(self.extras), **opt)

    def validate(self, where: str) -> None:
        """Raise InputError naming `where` (a file or 'Motion') and the bad field."""
        _check_fields(where, {name: getattr(self, name) for name in _ARRAY_WIDTHS}, self.betas, self.fps, self.gender)


_ARRAY_WIDTHS = {"trans": 3, "root_orient": 3, "pose_body": 63, "pose_hand": 90, "pose_jaw": 3, "pose_eye": 6}


def _check_fields(where: str, arrays: dict, betas, fps, gender) -> None:
    t = len(arrays["trans"]) if np.ndim(arrays["trans"]) else 0
    for name, width in _ARRAY_WIDTHS.items():
        value = arrays.get(name)
        if value is None:
            continue
        if value.ndim != 2 or value.shape[1] != width:
            raise InputError(f"{where}: '{name}' must have shape (T, {width}), got {value.shape}")
        if len(value) != t:
            raise InputError(f"{where}: '{name}' has {len(value)} frames but 'trans' has {t}")
        if not np.all(np.isfinite(value)):
            raise InputError(f"{where}: '{name}' contains NaN or infinite values")
    betas = np.asarray(betas)
    if betas.ndim != 1 or len(betas) == 0 or not np.all(np.isfinite(betas)):
        raise InputError(f"{where}: 'betas' must be a non-empty vector of finite numbers, got shape {betas.shape}")
    if not (np.isfinite(fps) and fps > 0):
        raise InputError(f"{where}: frame rate must be positive, got {fps}")
    if gender not in _GENDERS:
        raise InputError(f"{where}: 'gender' must be one of {', '.join(_GENDERS)}, got {gender!r}")


def save_motion(motion: Motion, path) -> Path:
    """Write an AMASS-style SMPL-X .npz (extras included); returns the path written."""
    path = Path(path)
    motion.validate(str(path))
    data = {key: np.asarray(value) for key, value in motion.extras.items() if key not in _KNOWN_KEYS}
    t = motion.num_frames
    data.update(
        trans=motion.trans, root_orient=motion.root_orient, pose_body=motion.pose_body,
        pose_hand=np.zeros((t, 90)) if motion.pose_hand is None else motion.pose_hand,
        pose_jaw=np.zeros((t, 3)) if motion.pose_jaw is None else motion.pose_jaw,
        pose_eye=np.zeros((t, 6)) if motion.pose_eye is None else motion.pose_eye,
        poses=motion.poses, betas=motion.betas, gender=np.array(motion.gender),
        mocap_frame_rate=np.array(motion.fps), surface_model_type=np.array("smplx"),
        num_betas=np.array(len(motion.betas)),
    )
    if motion.pose_hand is None:
        # written as zeros for other tools; remember that they were not given
        data["dimos_hands_given"] = np.array(False)
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "wb") as handle:  # a file object: np.savez would otherwise append '.npz'
        np.savez(handle, **data)
    return path


def load_motion(path) -> Motion:
    """Read an AMASS-style SMPL-X .npz. Needs trans, betas, a frame rate and either
    root_orient + pose_body or poses (T, 165); raises InputError naming the file and key."""
    path = Path(path)
    if not path.is_file():
        raise InputError(f"motion file not found: {path}")
    try:
        archive = np.load(path, allow_pickle=False)
    except Exception as err:
        raise InputError(f"motion file {path} cannot be read as .npz: {err}") from None
    data = {}
    with archive:
        for key in archive.files:
            try:
                data[key] = archive[key]
            except ValueError:  # pickled objects: refused for safety, and not SMPL-X data
                warnings.warn(f"motion file {path}: key '{key}' holds pickled objects and is skipped")

    def need(key):
        if key not in data:
            raise InputError(f"motion file {path}: key '{key}' is missing")
        return data[key]

    def numeric(key, value):
        value = np.asarray(value)
        if value.dtype.kind not in "fiu":
            raise InputError(f"motion file {path}: key '{key}' must be numeric, got dtype {value.dtype}")
        return value.astype(np.float64)

    trans = numeric("trans", need("trans"))
    if "root_orient" in data and "pose_body" in data:
        root_orient = numeric("root_orient", data["root_orient"])
        pose_body = numeric("pose_body", data["pose_body"])
    elif "poses" in data:
        poses = numeric("poses", data["poses"])
        if poses.ndim != 2 or poses.shape[1] < 66:
            raise InputError(f"motion file {path}: key 'poses' must have shape (T, 165), got {poses.shape}")
        root_orient, pose_body = poses[:, :3], poses[:, 3:66]
        if poses.shape[1] == 165:
            data.setdefault("pose_jaw", poses[:, 66:69])
            data.setdefault("pose_eye", poses[:, 69:75])
            data.setdefault("pose_hand", poses[:, 75:165])
    else:
        raise InputError(f"motion file {path}: key 'root_orient' and 'pose_body' (or 'poses') are missing")
    if "mocap_frame_rate" in data:
        fps_key = "mocap_frame_rate"
    elif "mocap_framerate" in data:  # AMASS's SMPL-H files spell it so
        fps_key = "mocap_framerate"
    else:
        raise InputError(f"motion file {path}: key 'mocap_frame_rate' is missing")
    fps_value = numeric(fps_key, data[fps_key])
    if fps_value.size != 1:
        raise InputError(f"motion file {path}: key '{fps_key}' must be one number, got shape {fps_value.shape}")
    surface = data.get("surface_model_type")
    if surface is not None and _text(surface) not in ("smplx", ""):
        raise InputError(f"motion file {path}: key 'surface_model_type' is {_text(surface)!r}, expected 'smplx'")
    gender = _text(data["gender"]) if "gender" in data else "neutral"
    optional = {}
    hands_given = bool(data["dimos_hands_given"]) if "dimos_hands_given" in data else True
    for key in ("pose_hand", "pose_jaw", "pose_eye"):
        if key in data:
            optional[key] = numeric(key, data[key])
    if not hands_given:
        optional.pop("pose_hand", None)
    extras = {k: v for k, v in data.items() if k not in _KNOWN_KEYS and k != "dimos_hands_given"}
    betas = numeric("betas", need("betas")).reshape(-1)
    fps = float(fps_value.reshape(-1)[0])
    arrays = dict(trans=trans, root_orient=root_orient, pose_body=pose_body, **optional)
    _check_fields(f"motion file {path}", arrays, betas, fps, gender)
    return Motion(betas=betas, gender=gender, fps=fps, extras=extras, **arrays)


def _text(value) -> str:
    value = np.asarray(value)
    item = value.reshape(-1)[0] if value.size else ""
    return item.decode() if isinstance(item, bytes) else str(item)
