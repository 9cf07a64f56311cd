"""Frame-rate conversion of a motion: from the motion's own rate to the scene's.

Scene frame k (counted from the bake's start frame) shows the motion at time k / scene_fps,
in seconds from the motion's first sample. Rotations are slerped between the two neighbouring
samples, translation is interpolated linearly. The bake never extrapolates past the motion's
last sample, so a motion of N samples at rate r covers floor((N - 1) / r * fps) + 1 frames."""
import numpy as np

from ...core.body import rotations

# A scene frame landing this close to the last sample (in seconds) still shows it, so that
# float rounding of (N - 1) / r * fps never drops the final frame (30 -> 60 fps lands exactly).
_END_TOLERANCE_S = 1e-9


def scene_frame_times(num_samples: int, motion_fps: float, scene_fps: float) -> np.ndarray:
    """(K,) motion times, in seconds, of the scene frames a motion of num_samples covers."""
    if num_samples < 1:
        raise ValueError("a motion needs at least one frame")
    if motion_fps <= 0 or scene_fps <= 0:
        raise ValueError(f"frame rates must be positive (motion {motion_fps}, scene {scene_fps})")
    duration = (num_samples - 1) / motion_fps
    count = int(np.floor(duration * scene_fps + _END_TOLERANCE_S * scene_fps)) + 1
    return np.minimum(np.arange(count, dtype=np.float64) / scene_fps, duration)


def resample_motion_channels(quaternions: np.ndarray, translation: np.ndarray, motion_fps: float,
                             scene_fps: float) -> tuple:
    """Per-joint quaternions (N, J, 4) and a translation track (N, 3) at motion_fps ->
    (times (K,), quaternions (K, J, 4), translation (K, 3)) at the scene's frames."""
    num = quaternions.shape[0]
    source_times = np.arange(num, dtype=np.float64) / motion_fps
    times = scene_frame_times(num, motion_fps, scene_fps)
    quats = rotations.resample_quaternions(quaternions, source_times, times)
    trans = np.stack([np.interp(times, source_times, translation[:, axis]) for axis in range(3)], -1)
    return times, quats, trans
