"""SDF grids of the default backend against shapes whose distance is known in closed form."""
import numpy as np
import pytest
import trimesh

from core.geometry import compute_sdf_grid
from sdf_shapes import box_chair, box_sdf, sphere_sdf

BOX_CENTRE = np.array([0.1, -0.2, 0.6])
BOX_SIZE = np.array([0.4, 0.3, 0.5])


@pytest.fixture(scope="module")
def box_grid():
    mesh = trimesh.creation.box(BOX_SIZE, trimesh.transformations.translation_matrix(BOX_CENTRE))
    return compute_sdf_grid(mesh, resolution=40, margin=0.3, include_floor=False, name="box", progress=False)


@pytest.fixture(scope="module")
def sphere_grid():
    mesh = trimesh.creation.icosphere(subdivisions=4, radius=0.35)
    mesh.apply_translation((0, 0, 0.5))
    return compute_sdf_grid(mesh, resolution=40, margin=0.3, include_floor=False, name="sphere", progress=False)


def test_box_values_at_nodes_are_exact(box_grid):
    nodes = box_grid.node_positions()
    exact = box_sdf(nodes, BOX_CENTRE, BOX_SIZE)
    assert np.abs(box_grid.values - exact).max() < 1e-5
    # sign everywhere away from the surface
    far = np.abs(exact) > 1e-3
    assert np.array_equal(box_grid.values[far] < 0, exact[far] < 0)
    assert (box_grid.values < 0).sum() > 100  # the grid really has an inside


def test_box_sampled_within_resolution(box_grid):
    rng = np.random.default_rng(1)
    points = rng.uniform(box_grid.box_min, box_grid.box_max, (5000, 3))
    values, _ = box_grid.sample(points)
    error = np.abs(values - box_sdf(points, BOX_CENTRE, BOX_SIZE))
    assert error.max() < box_grid.spacing.max()
    assert error.mean() < 0.05 * box_grid.spacing.max()


def test_sphere_values_and_gradient_direction(sphere_grid):
    centre = np.array([0, 0, 0.5])
    rng = np.random.default_rng(2)
    points = rng.uniform(sphere_grid.box_min, sphere_grid.box_max, (5000, 3))
    values, gradients = sphere_grid.sample(points)
    exact = sphere_sdf(points, centre, 0.35)
    # the icosphere's facets lie up to 1.4 mm inside the true sphere
    assert np.abs(values - exact).max() < sphere_grid.spacing.max()
    # away from the centre (where the direction is undefined) the gradient points radially
    radial = (points - centre) / np.linalg.norm(points - centre, axis=1, keepdims=True)
    usable = np.linalg.norm(points - centre, axis=1) > 0.15
    cosine = np.einsum("ij,ij->i", gradients[usable], radial[usable]) / np.linalg.norm(gradients[usable], axis=1)
    assert np.percentile(cosine, 1) > 0.99
    assert cosine.min() > 0.9


def test_gradient_of_box_points_to_nearest_face(box_grid):
    # straight above the top face, straight off the +x face, and inside near the -y face
    points = BOX_CENTRE + np.array([[0, 0, 0.4], [0.35, 0, 0], [0, -0.12, 0]])
    _, gradients = box_grid.sample(points)
    expected = np.array([[0, 0, 1], [1, 0, 0], [0, -1, 0]])  # inside: towards the nearest face
    assert np.allclose(gradients, expected, atol=1e-3)


def test_floor_is_part_of_the_obstacle():
    chair = box_chair()
    with_floor = compute_sdf_grid(chair, resolution=24, margin=0.3, include_floor=True, name="chair", progress=False)
    without = compute_sdf_grid(chair, resolution=24, margin=0.3, include_floor=False, name="chair", progress=False)
    nodes = with_floor.node_positions()
    below = nodes[..., 2] < -0.05
    assert np.all(with_floor.values[below] < 0)
    # far from the chair, under the floor, the distance is the depth below the floor
    corner = below & (np.abs(nodes[..., 0]) > 0.5)
    assert np.allclose(with_floor.values[corner], nodes[..., 2][corner], atol=1e-6)
    assert np.allclose(with_floor.gradients[corner], (0, 0, 1))
    assert np.all(without.values[corner] > 0)
    # above the floor, next to the chair but nearer the floor than the chair
    values, gradients = with_floor.sample(np.array([[0.55, 0.55, 0.05]]))
    assert values[0] == pytest.approx(0.05, abs=1e-3)
    assert np.allclose(gradients[0], (0, 0, 1), atol=1e-3)


@pytest.mark.slow
def test_full_resolution_grid_of_a_chair():
    grid = compute_sdf_grid(box_chair(), name="chair", progress=False)
    assert grid.values.shape == (128, 128, 128) and grid.gradients.shape == (128, 128, 128, 3)
    seat_centre = np.array([[0.0, 0.0, 0.455]])
    value, _ = grid.sample(seat_centre)
    assert value[0] == pytest.approx(-0.025, abs=0.005)
