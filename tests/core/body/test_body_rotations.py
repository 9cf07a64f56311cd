"""Rotation conversions: numpy and torch agree, round trips hold, edge angles stay finite."""
import itertools
import math

import numpy as np
import pytest
import torch

from core.body import rotations as rot

RNG = np.random.default_rng(7)


def random_axis_angle(n, max_angle=math.pi):
    axis = RNG.normal(size=(n, 3))
    axis /= np.linalg.norm(axis, axis=1, keepdims=True)
    return axis * RNG.uniform(0, max_angle, size=(n, 1))


def edge_axis_angles():
    """Zero, tiny, near-pi and exactly-pi rotations about a few axes."""
    axes = np.array([[1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 1]], float)
    axes /= np.linalg.norm(axes, axis=1, keepdims=True)
    angles = [0.0, 1e-9, 1e-4, math.pi - 1e-6, math.pi]
    return np.array([a * ax for a in angles for ax in axes])


def scipy_matrix(aa):
    from scipy.spatial.transform import Rotation
    return Rotation.from_rotvec(aa).as_matrix()


def test_axis_angle_to_matrix_matches_scipy():
    aa = np.concatenate([random_axis_angle(200), edge_axis_angles()])
    np.testing.assert_allclose(rot.axis_angle_to_matrix(aa), scipy_matrix(aa), atol=1e-12)
    np.testing.assert_allclose(rot.axis_angle_to_matrix(torch.tensor(aa)).numpy(), scipy_matrix(aa), atol=1e-12)


def test_matrix_axis_angle_round_trip_including_pi():
    aa = np.concatenate([random_axis_angle(300), edge_axis_angles()])
    back = rot.matrix_to_axis_angle(rot.axis_angle_to_matrix(aa))
    # compare as rotations (at exactly pi, +axis and -axis are the same rotation)
    np.testing.assert_allclose(rot.axis_angle_to_matrix(back), scipy_matrix(aa), atol=1e-9)
    assert np.all(np.linalg.norm(back, axis=1) <= math.pi + 1e-9)
    inside = np.linalg.norm(aa, axis=1) < math.pi - 1e-3
    np.testing.assert_allclose(back[inside], aa[inside], atol=1e-9)


def test_quaternion_conventions_are_wxyz():
    q = rot.axis_angle_to_quaternion(np.array([0.0, 0.0, math.pi / 2]))
    np.testing.assert_allclose(q, [math.cos(math.pi / 4), 0, 0, math.sin(math.pi / 4)], atol=1e-12)
    m = rot.quaternion_to_matrix(q)
    np.testing.assert_allclose(m @ np.array([1.0, 0, 0]), [0, 1, 0], atol=1e-12)


def test_quaternion_round_trips_numpy_and_torch_agree():
    aa = np.concatenate([random_axis_angle(200), edge_axis_angles()])
    m = rot.axis_angle_to_matrix(aa)
    q = rot.matrix_to_quaternion(m)
    assert np.all(q[:, 0] >= 0)
    np.testing.assert_allclose(np.linalg.norm(q, axis=1), 1.0, atol=1e-12)
    np.testing.assert_allclose(rot.quaternion_to_matrix(q), m, atol=1e-12)
    q_aa = rot.axis_angle_to_quaternion(aa)
    np.testing.assert_allclose(rot.quaternion_to_matrix(q_aa), m, atol=1e-12)
    q_t = rot.matrix_to_quaternion(torch.tensor(m)).numpy()
    np.testing.assert_allclose(q_t, q, atol=1e-12)
    aa_t = rot.quaternion_to_axis_angle(torch.tensor(q_aa)).numpy()
    np.testing.assert_allclose(rot.axis_angle_to_matrix(aa_t), m, atol=1e-9)


def test_quaternion_multiply_composes_like_matrices():
    a, b = random_axis_angle(50), random_axis_angle(50)
    qa, qb = rot.axis_angle_to_quaternion(a), rot.axis_angle_to_quaternion(b)
    ma, mb = rot.axis_angle_to_matrix(a), rot.axis_angle_to_matrix(b)
    np.testing.assert_allclose(rot.quaternion_to_matrix(rot.quaternion_multiply(qa, qb)), ma @ mb, atol=1e-12)
    identity = rot.quaternion_multiply(qa, rot.quaternion_conjugate(qa))
    np.testing.assert_allclose(rot.standardize_quaternion(identity), np.tile([1.0, 0, 0, 0], (50, 1)), atol=1e-12)


def test_rot6d_round_trip_and_gram_schmidt():
    m = rot.axis_angle_to_matrix(random_axis_angle(100))
    r6 = rot.matrix_to_rot6d(m)
    assert r6.shape == (100, 6)
    np.testing.assert_allclose(r6[:, :3], m[:, :, 0])
    np.testing.assert_allclose(rot.rot6d_to_matrix(r6), m, atol=1e-12)
    noisy = rot.rot6d_to_matrix(torch.tensor(r6 * 3.0 + RNG.normal(scale=0.1, size=r6.shape)))
    eye = noisy.transpose(-1, -2) @ noisy
    np.testing.assert_allclose(eye.numpy(), np.broadcast_to(np.eye(3), eye.shape), atol=1e-12)
    np.testing.assert_allclose(torch.linalg.det(noisy).numpy(), 1.0, atol=1e-12)


def test_torch_gradients_are_finite_at_zero_and_pi():
    aa = torch.tensor(edge_axis_angles(), requires_grad=True)
    loss = rot.matrix_to_rot6d(rot.axis_angle_to_matrix(aa)).sum() + rot.axis_angle_to_quaternion(aa).sum()
    loss.backward()
    assert torch.isfinite(aa.grad).all()
    m = torch.tensor(rot.axis_angle_to_matrix(edge_axis_angles()), requires_grad=True)
    rot.matrix_to_axis_angle(m).sum().backward()
    assert torch.isfinite(m.grad).all()


def test_torch_gradient_matches_finite_differences():
    aa = torch.tensor(np.concatenate([random_axis_angle(3), [[1e-5, 0, 0]]]), requires_grad=True)
    assert torch.autograd.gradcheck(rot.axis_angle_to_matrix, (aa,))
    m = rot.axis_angle_to_matrix(torch.tensor(random_axis_angle(3, max_angle=3.0))).requires_grad_(True)
    assert torch.autograd.gradcheck(rot.matrix_to_axis_angle, (m,))


def test_float32_is_kept():
    aa = random_axis_angle(5).astype(np.float32)
    assert rot.axis_angle_to_matrix(aa).dtype == np.float32
    assert rot.axis_angle_to_matrix(torch.tensor(aa)).dtype == torch.float32


def test_slerp_halfway_and_endpoints():
    q0 = rot.axis_angle_to_quaternion(np.array([0.0, 0, 0]))
    q1 = rot.axis_angle_to_quaternion(np.array([0.0, 0, 2.0]))
    np.testing.assert_allclose(rot.quaternion_to_axis_angle(rot.quaternion_slerp(q0, q1, 0.5)), [0, 0, 1.0], atol=1e-12)
    np.testing.assert_allclose(rot.quaternion_slerp(q0, q1, 0.0), q0, atol=1e-12)
    np.testing.assert_allclose(rot.quaternion_slerp(q0, q1, 1.0), q1, atol=1e-12)
    # shorter arc: interpolating to -q1 gives the same result
    np.testing.assert_allclose(rot.quaternion_slerp(q0, -q1, 0.25), rot.quaternion_slerp(q0, q1, 0.25), atol=1e-12)
    # nearly equal keys take the linear fallback and stay unit
    q2 = rot.axis_angle_to_quaternion(np.array([0.0, 0, 1e-7]))
    np.testing.assert_allclose(np.linalg.norm(rot.quaternion_slerp(q0, q2, 0.3)), 1.0, atol=1e-12)


def test_resample_axis_angle_constant_speed_rotation():
    # a rotation about z at constant speed 1 rad/s sampled at 40 fps, resampled to 30 fps
    src_t = np.arange(41) / 40.0
    aa = np.zeros((41, 2, 3))
    aa[:, 0, 2] = src_t
    aa[:, 1, 0] = -src_t
    dst_t = np.arange(31) / 30.0
    out = rot.resample_axis_angle(aa, src_t, dst_t)
    assert out.shape == (31, 2, 3)
    np.testing.assert_allclose(out[:, 0, 2], dst_t, atol=1e-12)
    np.testing.assert_allclose(out[:, 1, 0], -dst_t, atol=1e-12)
    out_t = rot.resample_axis_angle(torch.tensor(aa), src_t, dst_t)
    np.testing.assert_allclose(out_t.numpy(), out, atol=1e-12)
    with pytest.raises(ValueError, match="increasing"):
        rot.resample_axis_angle(aa, src_t[::-1], dst_t)


@pytest.mark.parametrize("order", ["".join(p) for p in itertools.permutations("XYZ")])
def test_euler_round_trip_every_order(order):
    from scipy.spatial.transform import Rotation
    angles = RNG.uniform(-math.pi, math.pi, size=(100, 3))
    angles[:, 1] = RNG.uniform(-math.pi / 2 + 1e-3, math.pi / 2 - 1e-3, size=100)
    m = rot.euler_to_matrix(angles, order)
    # upper-case scipy orders are intrinsic, the same composition as ours
    np.testing.assert_allclose(m, Rotation.from_euler(order, angles).as_matrix(), atol=1e-12)
    back = rot.matrix_to_euler(m, order)
    np.testing.assert_allclose(back, angles, atol=1e-9)
    locked = angles.copy()
    locked[:, 1] = math.pi / 2
    m_locked = rot.euler_to_matrix(locked, order)
    np.testing.assert_allclose(rot.euler_to_matrix(rot.matrix_to_euler(m_locked, order), order), m_locked, atol=1e-9)
    deg = rot.matrix_to_euler(torch.tensor(m), order, degrees=True).numpy()
    np.testing.assert_allclose(deg, np.degrees(angles), atol=1e-7)
    np.testing.assert_allclose(rot.euler_to_matrix(np.degrees(angles), order, degrees=True), m, atol=1e-12)


def test_bad_shapes_and_orders_are_rejected():
    with pytest.raises(ValueError, match="axis_angle"):
        rot.axis_angle_to_matrix(np.zeros((4, 4)))
    with pytest.raises(ValueError, match="Euler order"):
        rot.euler_to_matrix(np.zeros(3), "XXY")
