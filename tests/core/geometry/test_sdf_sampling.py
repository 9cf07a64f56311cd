"""Trilinear sampling of SDF grids against direct evaluation, inside and outside the grid."""
import numpy as np
import pytest
import torch

from core.geometry import compute_sdf_grid, signed_distance
from sdf_shapes import box_chair


@pytest.fixture(scope="module")
def chair_grid():
    return compute_sdf_grid(box_chair(), resolution=48, margin=0.3, name="chair", progress=False)


def test_nodes_sample_to_their_own_values(chair_grid):
    # align_corners: the first and last nodes lie on the box faces
    nodes = chair_grid.node_positions()[::5, ::7, ::3].reshape(-1, 3)
    index = np.stack(np.meshgrid(np.arange(48)[::5], np.arange(48)[::7], np.arange(48)[::3], indexing="ij"), -1)
    values, gradients = chair_grid.sample(nodes)
    expected = chair_grid.values[index[..., 0], index[..., 1], index[..., 2]].reshape(-1)
    assert np.abs(values - expected).max() < 1e-5
    corners = np.array([chair_grid.box_min, chair_grid.box_max])
    assert np.allclose(chair_grid.sample(corners)[0], [chair_grid.values[0, 0, 0], chair_grid.values[-1, -1, -1]],
                       atol=1e-5)


def test_sampling_agrees_with_direct_evaluation(chair_grid):
    rng = np.random.default_rng(7)
    points = rng.uniform(chair_grid.box_min, chair_grid.box_max, (4000, 3))
    values, gradients = chair_grid.sample(points)
    direct, direct_gradients = signed_distance(box_chair(), points, include_floor=True)
    spacing = chair_grid.spacing.max()
    assert np.abs(values - direct).max() < spacing
    assert np.abs(values - direct).mean() < 0.1 * spacing
    # gradients agree wherever the field is smooth over a voxel (off surfaces and medial axes)
    cosine = np.einsum("ij,ij->i", gradients, direct_gradients) / np.linalg.norm(gradients, axis=1)
    assert np.median(cosine) > 0.999
    assert np.mean(cosine > 0.9) > 0.95


def test_numpy_and_torch_inputs_and_shapes(chair_grid):
    points = np.random.default_rng(8).uniform(-0.5, 0.5, (4, 67, 3))
    values, gradients = chair_grid.sample(points)
    assert values.shape == (4, 67) and gradients.shape == (4, 67, 3) and values.dtype == np.float32
    t_values, t_gradients = chair_grid.sample(torch.tensor(points, dtype=torch.float64))
    assert t_values.dtype == torch.float64 and t_gradients.shape == (4, 67, 3)
    assert np.allclose(t_values.numpy(), values, atol=1e-6)
    assert np.allclose(t_gradients.numpy(), gradients, atol=1e-6)


def test_outside_the_grid(chair_grid):
    chair = box_chair()
    above = np.array([[0.0, 0.0, chair_grid.box_max[2] + 1.0]])
    side = np.array([[chair_grid.box_max[0] + 0.3, 0.0, 0.9]])  # nearer the chair than the floor
    under = np.array([[chair_grid.box_max[0] + 2.0, 0.0, -0.8]])
    for point, outward in ((above, (0, 0, 1)), (side, (1, 0, 0))):
        value, gradient = chair_grid.sample(point)
        exact, _ = signed_distance(chair, point)
        # an upper bound of the true distance, continuous with the grid, pointing outward
        assert exact[0] - 1e-4 <= value[0] <= exact[0] + 0.35
        assert np.allclose(gradient[0], outward, atol=1e-6)
    value, gradient = chair_grid.sample(under)
    assert value[0] == pytest.approx(-0.8, abs=1e-6)  # under the floor stays inside
    assert np.allclose(gradient[0], (0, 0, 1))
    # continuity across the box face
    inner = np.array([[chair_grid.box_max[0] - 1e-4, 0.1, 0.6]])
    outer = inner + [2e-4, 0, 0]
    assert abs(chair_grid.sample(inner)[0][0] - chair_grid.sample(outer)[0][0]) < 1e-3


def test_clip_and_normalise(chair_grid):
    points = np.array([[0.0, 0.0, 3.0], [0.0, 0.0, -2.0], [0.1, 0.1, 0.6]])
    values, gradients = chair_grid.sample(points, clip=0.5, normalize_gradients=True)
    assert values[0] == pytest.approx(0.5) and values[1] == pytest.approx(-0.5)
    assert np.allclose(np.linalg.norm(gradients, axis=1), 1, atol=1e-5)
