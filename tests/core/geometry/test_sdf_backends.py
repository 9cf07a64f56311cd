"""Both backends against the exact brute-force reference, on closed and broken meshes."""
import numpy as np
import pytest
import trimesh

from core.geometry import compute_sdf_grid, signed_distance
from core.geometry.sdf_reference import reference_distance_and_winding, reference_signed_distance
from sdf_shapes import box_chair, box_sdf, holed_sphere, non_manifold_boxes, open_box

IRREGULAR = {"open box": open_box, "holed sphere": holed_sphere, "non-manifold boxes": non_manifold_boxes,
             "box chair": box_chair}


def query_points(mesh, count, seed):
    """Half uniform in the padded box, half within 5 cm of the surface."""
    rng = np.random.default_rng(seed)
    lo, hi = mesh.bounds[0] - 0.2, mesh.bounds[1] + 0.2
    surface, _ = trimesh.sample.sample_surface(mesh, count // 2, seed=seed)
    return np.concatenate([rng.uniform(lo, hi, (count - count // 2, 3)),
                           surface + rng.normal(scale=0.02, size=surface.shape)])


def test_reference_matches_analytic_box_and_trimesh():
    box = trimesh.creation.box((0.3, 0.5, 0.7))
    points = np.random.default_rng(0).uniform(-0.6, 0.6, (800, 3))
    assert np.allclose(reference_signed_distance(box, points), box_sdf(points, 0, (0.3, 0.5, 0.7)), atol=1e-12)
    distance, winding = reference_distance_and_winding(holed_sphere(), points)
    _, trimesh_distance, _ = trimesh.proximity.closest_point(holed_sphere(), points)
    assert np.allclose(distance, trimesh_distance, atol=1e-9)
    assert winding.min() > -0.6 and winding.max() < 1.1


@pytest.mark.parametrize("shape", sorted(IRREGULAR))
def test_igl_matches_reference_on_irregular_meshes(shape):
    mesh = IRREGULAR[shape]()
    points = query_points(mesh, 1500, seed=3)
    values, gradients = signed_distance(mesh, points, backend="igl", include_floor=False, name=shape)
    distance, winding = reference_distance_and_winding(mesh, points)
    # the magnitude is exact; the (fast) winding number may only flip the sign where the
    # exact winding number is itself close to the 1/2 threshold
    assert np.allclose(np.abs(values), distance, atol=1e-9)
    clear = np.abs(winding - 0.5) > 0.05
    assert np.array_equal(values[clear] < 0, winding[clear] > 0.5)
    assert clear.mean() > 0.9
    assert np.allclose(np.linalg.norm(gradients, axis=1), 1, atol=1e-6)


def test_exact_winding_option_agrees_everywhere():
    mesh = holed_sphere()
    points = query_points(mesh, 1000, seed=4)
    values, _ = signed_distance(mesh, points, backend="igl", include_floor=False, sign="winding_number")
    assert np.allclose(values, reference_signed_distance(mesh, points), atol=1e-9)


def test_igl_sign_on_open_box():
    # inside the open box (below its rim), the winding number is above 1/2: inside
    values, _ = signed_distance(open_box(), np.array([[0, 0, 0.1], [0, 0, 1.0], [0.5, 0, 0.25]]), include_floor=False)
    assert values[0] < 0 and values[1] > 0 and values[2] > 0


def test_mesh_to_sdf_sample_backend_small_grid():
    mesh = trimesh.creation.box((0.4, 0.3, 0.5), trimesh.transformations.translation_matrix((0, 0, 0.45)))
    grid = compute_sdf_grid(mesh, resolution=32, margin=0.2, backend="mesh_to_sdf", include_floor=False,
                            name="box", progress=False, sample_point_count=100_000)
    exact = box_sdf(grid.node_positions(), (0, 0, 0.45), (0.4, 0.3, 0.5))
    error = np.abs(grid.values - exact)
    # distance to the nearest sample overestimates by up to about the sample spacing
    assert error.mean() < 0.005 and error.max() < 0.03
    far = np.abs(exact) > 0.02
    assert np.mean((grid.values[far] < 0) != (exact[far] < 0)) < 0.01
    assert grid.backend == "mesh_to_sdf"


def test_backends_agree_on_furniture_away_from_surface():
    chair = box_chair()
    points = query_points(chair, 2000, seed=5)
    igl_values, _ = signed_distance(chair, points, backend="igl")
    m2s_values, _ = signed_distance(chair, points, backend="mesh_to_sdf", sample_point_count=200_000)
    reference = reference_signed_distance(chair, points, include_floor=True)
    assert np.abs(igl_values - reference).max() < 1e-6
    assert np.median(np.abs(m2s_values - reference)) < 0.003
