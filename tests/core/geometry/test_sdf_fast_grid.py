"""The default igl grid (coarse bounds, far-field bound, sign by components) against the exact
per-node computation: signed_distance at every node, as the grid was built before."""
import numpy as np
import pytest
import trimesh

from core.geometry import compute_sdf_grid, signed_distance
from core.geometry.sdf_backends import closed_surface, signed_distance_grid
from core.geometry.sdf_grid import grid_node_positions
from core.geometry.sdf_reference import reference_signed_distance
from sdf_shapes import box_chair, holed_sphere, non_manifold_boxes, open_box


def sphere():
    mesh = trimesh.creation.icosphere(subdivisions=3, radius=0.3)
    mesh.apply_translation((0, 0, 0.5))
    return mesh


def hollow_box():
    """A closed box inside a larger, inverted-normal box: an enclosed empty pocket."""
    outer = trimesh.creation.box((0.9, 0.9, 0.9), trimesh.transformations.translation_matrix((0, 0, 0.6)))
    inner = trimesh.creation.box((0.5, 0.5, 0.5), trimesh.transformations.translation_matrix((0, 0, 0.6)))
    inner.invert()
    return trimesh.util.concatenate([outer, inner])


MESHES = {"closed chair": box_chair, "closed sphere": sphere, "open box": open_box, "holed sphere": holed_sphere,
          "non-manifold boxes": non_manifold_boxes, "hollow box": hollow_box}


def per_node(mesh, box_min, box_max, resolution, **options):
    nodes = grid_node_positions(box_min, box_max, resolution).reshape(-1, 3)
    values, gradients = signed_distance(mesh, nodes, include_floor=False, **options)
    return nodes, values, gradients


@pytest.mark.parametrize("band", [0.5, 0.1])
@pytest.mark.parametrize("shape", sorted(MESHES))
def test_fast_grid_matches_per_node_computation(shape, band):
    mesh = MESHES[shape]()
    resolution = 40
    box_min, box_max = mesh.bounds[0] - 0.5, mesh.bounds[1] + 0.5
    nodes, exact, exact_gradients = per_node(mesh, box_min, box_max, resolution)
    values, gradients = signed_distance_grid(mesh, box_min, box_max, resolution, include_floor=False,
                                             exact_band=band, grid_method="fast")
    spacing = (box_max - box_min) / (resolution - 1)
    within = exact <= band + np.linalg.norm(spacing)
    # inside the mesh and up to the band (plus one cell diagonal) outside: the very same
    # numbers, sign and gradient
    assert np.array_equal(values[within], exact[within])
    assert np.array_equal(gradients[within], exact_gradients[within])
    # beyond it: outside, an upper bound of the distance, within the documented bound
    beyond = ~within
    assert beyond.sum() > 0.05 * len(nodes) or band == 0.5
    bound = 2 * 4 * np.linalg.norm(spacing) / 2  # 2 |p - c|, c the nearest corner of a 4-node cell
    slack = values[beyond] - exact[beyond]
    assert np.all(slack >= -1e-12) and np.all(slack <= bound)
    assert np.all(values[beyond] > band)
    assert np.allclose(np.linalg.norm(gradients, axis=1), 1, atol=1e-9)
    # clipped at the band, the grid is the exact one everywhere
    assert np.array_equal(np.clip(values, -band, band), np.clip(exact, -band, band))


@pytest.mark.parametrize("shape", sorted(MESHES))
def test_fast_grid_sign_matches_exact_winding_number(shape):
    mesh = MESHES[shape]()
    resolution = 32
    box_min, box_max = mesh.bounds[0] - 0.3, mesh.bounds[1] + 0.3
    nodes = grid_node_positions(box_min, box_max, resolution).reshape(-1, 3)
    values, _ = signed_distance_grid(mesh, box_min, box_max, resolution, include_floor=False,
                                     sign="winding_number", exact_band=np.inf, grid_method="fast")
    some = np.arange(0, len(nodes), 11)  # the brute-force reference is slow: every 11th node
    reference = reference_signed_distance(mesh, nodes[some])
    assert np.abs(values[some] - reference).max() < 1e-9
    assert np.array_equal(values[some] < 0, reference < 0)


def test_closed_surface_check():
    assert closed_surface(np.asarray(box_chair().faces)) and closed_surface(np.asarray(hollow_box().faces))
    assert closed_surface(np.asarray(sphere().faces))
    for broken in (open_box(), holed_sphere(), non_manifold_boxes()):
        assert not closed_surface(np.asarray(broken.faces))
    flipped = sphere()
    faces = np.asarray(flipped.faces).copy()
    faces[0] = faces[0, ::-1]  # one face against its neighbours: not consistently oriented
    assert not closed_surface(faces)


def test_enclosed_pocket_is_outside_and_walls_inside():
    # the pocket of the hollow box is a component that never leaves the mesh's box
    mesh = hollow_box()
    grid = compute_sdf_grid(mesh, resolution=36, margin=0.3, include_floor=False, name="hollow", progress=False,
                            grid_method="fast")
    values, _ = grid.sample(np.array([[0.0, 0.0, 0.6], [0.0, 0.0, 0.18], [0.0, 0.0, 1.5]]))
    assert values[0] > 0.2 and values[1] < 0 and values[2] > 0


def test_floor_and_default_grid_agree_with_per_node_path():
    chair = box_chair()
    grid = compute_sdf_grid(chair, resolution=32, name="chair", progress=False, grid_method="fast")
    nodes = grid.node_positions().reshape(-1, 3)
    exact, _ = signed_distance(chair, nodes, include_floor=True)
    within = np.abs(exact) <= 0.5 + np.linalg.norm(grid.spacing)
    assert np.array_equal(grid.values.reshape(-1)[within], exact[within].astype(np.float32))
    assert np.array_equal(np.clip(grid.values.reshape(-1), -0.5, 0.5), np.clip(exact, -0.5, 0.5).astype(np.float32))


def test_exact_band_is_checked():
    from core.errors import InputError
    with pytest.raises(InputError, match="exact_band"):
        compute_sdf_grid(box_chair(), resolution=8, name="Chair", progress=False, exact_band=-1.0)
    with pytest.raises(InputError, match="unknown igl option"):
        compute_sdf_grid(box_chair(), resolution=8, name="Chair", progress=False, sample_point_count=10)
    with pytest.raises(InputError, match="grid_method"):
        compute_sdf_grid(box_chair(), resolution=8, name="Chair", progress=False, grid_method="voxels")


def test_auto_picks_the_fast_path_for_large_meshes_only():
    from core.geometry import sdf_backends
    small, large = box_chair(), trimesh.creation.icosphere(subdivisions=4, radius=0.3)
    assert len(small.faces) < sdf_backends.FAST_GRID_MIN_FACES <= len(large.faces)
    sdf_backends.LAST_GRID_TIMINGS.clear()
    compute_sdf_grid(small, resolution=12, name="small", progress=False)
    assert not sdf_backends.LAST_GRID_TIMINGS
    compute_sdf_grid(large, resolution=12, name="large", progress=False)
    assert sdf_backends.LAST_GRID_TIMINGS["exact_nodes"] > 0
