"""Rotation conversions for numpy arrays and torch tensors alike.

Every function takes either a numpy array or a torch tensor and returns the same kind, with any
number of leading batch dimensions. The torch versions are differentiable, including at angle 0
(Taylor series instead of sin(x)/x) and near angle pi (quaternion route instead of the
ill-conditioned log of the matrix). torch is imported only when a tensor is passed, so this
module works in Blender's Python (numpy only).

Conventions:
- axis-angle: (..., 3), the rotation vector (unit axis times angle in radians), as SMPL-X.
- matrix: (..., 3, 3), acting on column vectors (v' = R @ v).
- quaternion: (..., 4) in (w, x, y, z) order, scalar first (as Blender); unit norm. q and -q are
  the same rotation; functions that return quaternions choose w >= 0.
- 6D: (..., 6), the first two columns of the matrix, concatenated: (R[:,0], R[:,1]) (Zhou et al.,
  "On the continuity of rotation representations", 2019).
- Euler: angles (..., 3) and an order string of three distinct axes such as "ZXY": the matrix is
  R = R_Z(a[0]) @ R_X(a[1]) @ R_Y(a[2]), i.e. intrinsic rotations in the order written, which is
  how a BVH channel list "Zrotation Xrotation Yrotation" composes.
"""
from __future__ import annotations

import math
from typing import Any

import numpy as np

Array = Any  # numpy.ndarray or torch.Tensor

# Below this squared angle the closed forms lose precision (and torch's gradients blow up):
# use the Taylor series, whose truncation error at this size is far below float64 epsilon.
_SMALL_ANGLE_SQ = 1e-6


def _is_torch(x) -> bool:
    return type(x).__module__.startswith("torch")


class _NumpyOps:
    """The handful of array operations used below, numpy spelling."""
    sqrt = staticmethod(np.sqrt)
    sin = staticmethod(np.sin)
    cos = staticmethod(np.cos)
    abs = staticmethod(np.abs)
    where = staticmethod(np.where)
    atan2 = staticmethod(np.arctan2)
    asin = staticmethod(np.arcsin)

    @staticmethod
    def stack(xs, axis):
        return np.stack(xs, axis=axis)

    @staticmethod
    def cat(xs, axis):
        return np.concatenate(xs, axis=axis)

    @staticmethod
    def clip(x, lo, hi):
        return np.clip(x, lo, hi)

    @staticmethod
    def cross(a, b):
        return np.cross(a, b)

    @staticmethod
    def asarray(x, like):
        return np.asarray(x, dtype=like.dtype)

    @staticmethod
    def take_last(x, index):
        """x (..., K, N), index (...) -> x[..., index, :]."""
        return np.take_along_axis(x, index[..., None, None], axis=-2)[..., 0, :]

    @staticmethod
    def argmax(x, axis):
        return np.argmax(x, axis=axis)


class _TorchOps:
    """The same operations, torch spelling."""

    def __init__(self):
        import torch
        self.torch = torch
        self.sqrt = torch.sqrt
        self.sin = torch.sin
        self.cos = torch.cos
        self.abs = torch.abs
        self.where = torch.where
        self.atan2 = torch.atan2
        self.asin = torch.asin
        self.argmax = lambda x, axis: torch.argmax(x, dim=axis)

    def stack(self, xs, axis):
        return self.torch.stack(xs, dim=axis)

    def cat(self, xs, axis):
        return self.torch.cat(xs, dim=axis)

    def clip(self, x, lo, hi):
        return self.torch.clamp(x, lo, hi)

    def cross(self, a, b):
        return self.torch.linalg.cross(a, b, dim=-1)

    def asarray(self, x, like):
        return self.torch.as_tensor(x, dtype=like.dtype, device=like.device)

    def take_last(self, x, index):
        idx = index[..., None, None].expand(*index.shape, 1, x.shape[-1])
        return self.torch.gather(x, -2, idx)[..., 0, :]


_NP = _NumpyOps()
_TORCH = None


def _ops(x):
    global _TORCH
    if _is_torch(x):
        if _TORCH is None:
            _TORCH = _TorchOps()
        return _TORCH
    return _NP


def _float_array(x):
    """Leave tensors alone; make anything else a floating numpy array."""
    if _is_torch(x):
        return x
    x = np.asarray(x)
    return x if np.issubdtype(x.dtype, np.floating) else x.astype(np.float64)


def _check_last(x, shape: tuple, name: str):
    if tuple(x.shape[len(x.shape) - len(shape):]) != shape or len(x.shape) < len(shape):
        raise ValueError(f"{name} must have shape (..., {', '.join(map(str, shape))}), got {tuple(x.shape)}")


def _matrix_from_rows(ops, rows):
    """rows: nine (...,) arrays in row-major order -> (..., 3, 3)."""
    return ops.stack([ops.stack(rows[0:3], -1), ops.stack(rows[3:6], -1), ops.stack(rows[6:9], -1)], -2)


# ----------------------------------------------------------------------------- axis-angle


def axis_angle_to_matrix(axis_angle: Array) -> Array:
    """(..., 3) rotation vectors -> (..., 3, 3) matrices (Rodrigues)."""
    aa = _float_array(axis_angle)
    _check_last(aa, (3,), "axis_angle")
    ops = _ops(aa)
    x, y, z = aa[..., 0], aa[..., 1], aa[..., 2]
    theta_sq = x * x + y * y + z * z
    small = theta_sq < _SMALL_ANGLE_SQ
    # the where() guards keep the untaken branch finite, so its gradient is zero and not NaN
    safe_sq = ops.where(small, ops.asarray(1.0, theta_sq), theta_sq)
    theta = ops.sqrt(safe_sq)
    a = ops.where(small, 1.0 - theta_sq / 6.0 + theta_sq * theta_sq / 120.0, ops.sin(theta) / theta)
    b = ops.where(small, 0.5 - theta_sq / 24.0 + theta_sq * theta_sq / 720.0, (1.0 - ops.cos(theta)) / safe_sq)
    c = 1.0 - b * theta_sq  # = cos(theta)
    return _matrix_from_rows(ops, [
        c + b * x * x, b * x * y - a * z, b * x * z + a * y,
        b * x * y + a * z, c + b * y * y, b * y * z - a * x,
        b * x * z - a * y, b * y * z + a * x, c + b * z * z,
    ])


def axis_angle_to_quaternion(axis_angle: Array) -> Array:
    """(..., 3) rotation vectors -> (..., 4) unit quaternions (w, x, y, z)."""
    aa = _float_array(axis_angle)
    _check_last(aa, (3,), "axis_angle")
    ops = _ops(aa)
    theta_sq = (aa * aa).sum(-1)
    small = theta_sq < _SMALL_ANGLE_SQ
    safe_sq = ops.where(small, ops.asarray(1.0, theta_sq), theta_sq)
    theta = ops.sqrt(safe_sq)
    half_sinc = ops.where(small, 0.5 - theta_sq / 48.0, ops.sin(0.5 * theta) / theta)
    w = ops.where(small, 1.0 - theta_sq / 8.0, ops.cos(0.5 * theta))
    return ops.cat([w[..., None], aa * half_sinc[..., None]], -1)


def quaternion_to_axis_angle(quaternion: Array) -> Array:
    """(..., 4) quaternions (w, x, y, z), any norm -> (..., 3) rotation vectors, angle in [0, pi]."""
    q = _float_array(quaternion)
    _check_last(q, (4,), "quaternion")
    ops = _ops(q)
    q = standardize_quaternion(normalize_quaternion(q))
    w, v = q[..., 0], q[..., 1:]
    s_sq = (v * v).sum(-1)
    small = s_sq < _SMALL_ANGLE_SQ
    s = ops.sqrt(ops.where(small, ops.asarray(1.0, s_sq), s_sq))
    # angle = 2 atan2(|v|, w); for tiny |v| use the series of 2 atan(s/w)/s
    w_safe = ops.where(small, w, ops.asarray(1.0, w))
    scale = ops.where(small, 2.0 / w_safe - (2.0 / 3.0) * s_sq / (w_safe ** 3), 2.0 * ops.atan2(s, w) / s)
    return v * scale[..., None]


def matrix_to_axis_angle(matrix: Array) -> Array:
    """(..., 3, 3) rotation matrices -> (..., 3) rotation vectors; exact near angle pi too."""
    return quaternion_to_axis_angle(matrix_to_quaternion(matrix))


# ----------------------------------------------------------------------------- quaternions


def normalize_quaternion(quaternion: Array) -> Array:
    q = _float_array(quaternion)
    ops = _ops(q)
    norm = ops.sqrt((q * q).sum(-1, keepdims=True))
    return q / ops.where(norm > 0, norm, ops.asarray(1.0, norm))


def standardize_quaternion(quaternion: Array) -> Array:
    """The representative with w >= 0 (q and -q are the same rotation)."""
    q = _float_array(quaternion)
    ops = _ops(q)
    return ops.where(q[..., :1] < 0, -q, q)


def quaternion_multiply(a: Array, b: Array) -> Array:
    """Hamilton product a * b (apply b, then a), (w, x, y, z)."""
    a, b = _float_array(a), _float_array(b)
    ops = _ops(a)
    aw, ax, ay, az = a[..., 0], a[..., 1], a[..., 2], a[..., 3]
    bw, bx, by, bz = b[..., 0], b[..., 1], b[..., 2], b[..., 3]
    return ops.stack([
        aw * bw - ax * bx - ay * by - az * bz,
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
    ], -1)


def quaternion_conjugate(quaternion: Array) -> Array:
    """The inverse of a unit quaternion."""
    q = _float_array(quaternion)
    ops = _ops(q)
    return ops.cat([q[..., :1], -q[..., 1:]], -1)


def quaternion_to_matrix(quaternion: Array) -> Array:
    """(..., 4) quaternions (w, x, y, z), any non-zero norm -> (..., 3, 3)."""
    q = _float_array(quaternion)
    _check_last(q, (4,), "quaternion")
    ops = _ops(q)
    w, x, y, z = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    two_s = 2.0 / (q * q).sum(-1)
    return _matrix_from_rows(ops, [
        1 - two_s * (y * y + z * z), two_s * (x * y - z * w), two_s * (x * z + y * w),
        two_s * (x * y + z * w), 1 - two_s * (x * x + z * z), two_s * (y * z - x * w),
        two_s * (x * z - y * w), two_s * (y * z + x * w), 1 - two_s * (x * x + y * y),
    ])


def matrix_to_quaternion(matrix: Array) -> Array:
    """(..., 3, 3) rotation matrices -> (..., 4) unit quaternions (w, x, y, z) with w >= 0.

    Computes the four candidate quaternions (each well conditioned when its own component is
    large, Shepperd's method) and keeps, per matrix, the one from the largest component.
    """
    m = _float_array(matrix)
    _check_last(m, (3, 3), "matrix")
    ops = _ops(m)
    m00, m01, m02 = m[..., 0, 0], m[..., 0, 1], m[..., 0, 2]
    m10, m11, m12 = m[..., 1, 0], m[..., 1, 1], m[..., 1, 2]
    m20, m21, m22 = m[..., 2, 0], m[..., 2, 1], m[..., 2, 2]
    # 4 * component^2 for w, x, y, z
    four_sq = ops.stack([1 + m00 + m11 + m22, 1 + m00 - m11 - m22,
                         1 - m00 + m11 - m22, 1 - m00 - m11 + m22], -1)
    root = ops.sqrt(ops.clip(four_sq, 1e-12, None))  # 2 * |component|
    candidates = ops.stack([
        ops.stack([root[..., 0] ** 2, m21 - m12, m02 - m20, m10 - m01], -1) / (2 * root[..., 0:1]),
        ops.stack([m21 - m12, root[..., 1] ** 2, m10 + m01, m02 + m20], -1) / (2 * root[..., 1:2]),
        ops.stack([m02 - m20, m10 + m01, root[..., 2] ** 2, m12 + m21], -1) / (2 * root[..., 2:3]),
        ops.stack([m10 - m01, m20 + m02, m21 + m12, root[..., 3] ** 2], -1) / (2 * root[..., 3:4]),
    ], -2)
    best = ops.argmax(four_sq, -1)
    q = ops.take_last(candidates, best)
    return standardize_quaternion(normalize_quaternion(q))


def quaternion_slerp(q0: Array, q1: Array, t: Array | float) -> Array:
    """Spherical linear interpolation from q0 (t=0) to q1 (t=1) along the shorter arc.

    q0, q1 (..., 4) (w, x, y, z); t broadcasts against the batch shape (a float or (...)).
    Falls back to normalised linear interpolation where the two are within 1e-6 rad.
    """
    q0, q1 = normalize_quaternion(_float_array(q0)), normalize_quaternion(_float_array(q1))
    ops = _ops(q0)
    t = ops.asarray(t, q0)
    t = t[..., None] if t.ndim > 0 else t
    dot = (q0 * q1).sum(-1, keepdims=True)
    q1 = ops.where(dot < 0, -q1, q1)
    dot = ops.clip(ops.abs(dot), 0.0, 1.0)
    omega = ops.atan2(ops.sqrt(ops.clip(1.0 - dot * dot, 0.0, None)), dot)
    # below ~1e-6 rad, linear interpolation is exact to ~omega^3 and avoids dividing by ~0
    close = omega < 1e-6
    sin_omega = ops.where(close, ops.asarray(1.0, omega), ops.sin(omega))
    w0 = ops.where(close, 1.0 - t, ops.sin((1.0 - t) * omega) / sin_omega)
    w1 = ops.where(close, t, ops.sin(t * omega) / sin_omega)
    return standardize_quaternion(normalize_quaternion(w0 * q0 + w1 * q1))


def resample_quaternions(quaternions: Array, source_times, target_times) -> Array:
    """Resample a rotation track by slerp between the neighbouring keys.

    quaternions: (T, ..., 4) keys at increasing source_times (T,); returns (N, ..., 4) at
    target_times (N,), clamped to the first/last key outside the source range. numpy or torch
    (the times are plain numpy/sequences either way).
    """
    source_times = np.asarray(source_times, dtype=np.float64)
    target_times = np.asarray(target_times, dtype=np.float64)
    if source_times.ndim != 1 or len(source_times) != quaternions.shape[0]:
        raise ValueError(f"source_times must have shape ({quaternions.shape[0]},), got {source_times.shape}")
    if len(source_times) > 1 and np.any(np.diff(source_times) <= 0):
        raise ValueError("source_times must be strictly increasing")
    if len(source_times) == 1:
        index = np.zeros(len(target_times), dtype=np.int64)
        return quaternions[index]
    clamped = np.clip(target_times, source_times[0], source_times[-1])
    upper = np.clip(np.searchsorted(source_times, clamped, side="right"), 1, len(source_times) - 1)
    lower = upper - 1
    frac = (clamped - source_times[lower]) / (source_times[upper] - source_times[lower])
    frac = frac.reshape((-1,) + (1,) * (quaternions.ndim - 2))
    frac = np.broadcast_to(frac, (len(target_times),) + tuple(quaternions.shape[1:-1]))
    if _is_torch(quaternions):
        import torch
        lower, upper = torch.as_tensor(lower), torch.as_tensor(upper)
    return quaternion_slerp(quaternions[lower], quaternions[upper], np.ascontiguousarray(frac))


def resample_axis_angle(axis_angle: Array, source_times, target_times) -> Array:
    """resample_quaternions for (T, ..., 3) rotation vectors."""
    return quaternion_to_axis_angle(resample_quaternions(axis_angle_to_quaternion(axis_angle),
                                                         source_times, target_times))


# ----------------------------------------------------------------------------- 6D


def matrix_to_rot6d(matrix: Array) -> Array:
    """(..., 3, 3) -> (..., 6): first column, then second column."""
    m = _float_array(matrix)
    _check_last(m, (3, 3), "matrix")
    ops = _ops(m)
    return ops.cat([m[..., :, 0], m[..., :, 1]], -1)


def rot6d_to_matrix(rot6d: Array) -> Array:
    """(..., 6) -> (..., 3, 3) by Gram-Schmidt; any two non-parallel vectors give a rotation."""
    r = _float_array(rot6d)
    _check_last(r, (6,), "rot6d")
    ops = _ops(r)
    a1, a2 = r[..., 0:3], r[..., 3:6]
    b1 = a1 / ops.clip(ops.sqrt((a1 * a1).sum(-1, keepdims=True)), 1e-12, None)
    a2 = a2 - (b1 * a2).sum(-1, keepdims=True) * b1
    b2 = a2 / ops.clip(ops.sqrt((a2 * a2).sum(-1, keepdims=True)), 1e-12, None)
    b3 = ops.cross(b1, b2)
    return ops.stack([b1, b2, b3], -1)


def axis_angle_to_rot6d(axis_angle: Array) -> Array:
    return matrix_to_rot6d(axis_angle_to_matrix(axis_angle))


def rot6d_to_axis_angle(rot6d: Array) -> Array:
    return matrix_to_axis_angle(rot6d_to_matrix(rot6d))


# ----------------------------------------------------------------------------- Euler angles

_AXES = {"X": 0, "Y": 1, "Z": 2}


def _parse_order(order: str) -> tuple[int, int, int]:
    axes = tuple(_AXES.get(c, -1) for c in order.upper())
    if len(axes) != 3 or -1 in axes or len(set(axes)) != 3:
        raise ValueError(f"Euler order must be three distinct axes out of X, Y, Z (e.g. 'ZXY'), got {order!r}")
    return axes


def _axis_rotation(ops, axis: int, angle):
    c, s = ops.cos(angle), ops.sin(angle)
    one, zero = c * 0 + 1, c * 0
    if axis == 0:
        rows = [one, zero, zero, zero, c, -s, zero, s, c]
    elif axis == 1:
        rows = [c, zero, s, zero, one, zero, -s, zero, c]
    else:
        rows = [c, -s, zero, s, c, zero, zero, zero, one]
    return _matrix_from_rows(ops, rows)


def euler_to_matrix(angles: Array, order: str = "XYZ", degrees: bool = False) -> Array:
    """(..., 3) angles -> (..., 3, 3) = R_order[0](a0) @ R_order[1](a1) @ R_order[2](a2)."""
    a = _float_array(angles)
    _check_last(a, (3,), "angles")
    axes = _parse_order(order)
    ops = _ops(a)
    if degrees:
        a = a * (math.pi / 180.0)
    r = _axis_rotation(ops, axes[0], a[..., 0])
    r = r @ _axis_rotation(ops, axes[1], a[..., 1])
    return r @ _axis_rotation(ops, axes[2], a[..., 2])


def matrix_to_euler(matrix: Array, order: str = "XYZ", degrees: bool = False) -> Array:
    """Inverse of euler_to_matrix: the middle angle in [-pi/2, pi/2], the others in (-pi, pi].

    At gimbal lock (middle angle +-90 degrees) the last angle is set to 0.
    """
    m = _float_array(matrix)
    _check_last(m, (3, 3), "matrix")
    i, j, k = _parse_order(order)
    ops = _ops(m)
    # +1 for the cyclic orders XYZ, YZX, ZXY; -1 for the others
    sign = 1.0 if (j - i) % 3 == 1 else -1.0
    sin_b = ops.clip(sign * m[..., i, k], -1.0, 1.0)
    b = ops.asin(sin_b)
    locked = ops.abs(sin_b) > 1.0 - 1e-9
    a_free = ops.atan2(-sign * m[..., j, k], m[..., k, k])
    c_free = ops.atan2(-sign * m[..., i, j], m[..., i, i])
    a_locked = ops.atan2(sign * m[..., k, j], m[..., j, j])
    a = ops.where(locked, a_locked, a_free)
    c = ops.where(locked, c_free * 0, c_free)
    out = ops.stack([a, b, c], -1)
    return out * (180.0 / math.pi) if degrees else out
