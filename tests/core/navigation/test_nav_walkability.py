"""Walkability maps: the raster lookup against exact point-in-triangle tests, the exact tests
against brute force, the cell ordering, torch input, bad headings."""
import numpy as np
import pytest
import shapely

from core.errors import InputError
from core.navigation import SceneNavigation, WalkabilityMapper
from core.navigation.walkability import cell_centres_world
from core.scene.synthetic import generate_room
from nav_scenes import hand_room


@pytest.fixture(scope="module", params=["hand", "room4"])
def nav(request):
    scene = hand_room() if request.param == "hand" else generate_room(4)
    return SceneNavigation.build(scene)


@pytest.fixture(scope="module")
def mapper(nav):
    return WalkabilityMapper(nav.tight_mesh)


def random_bodies(mesh, n, seed):
    rng = np.random.default_rng(seed)
    pelvis, _ = mesh.sample_points(n, rng)
    angle = rng.uniform(0, 2 * np.pi, n)
    return pelvis[:, :2], np.stack([np.cos(angle), np.sin(angle)], axis=1)


def boundary_distance(mesh, points):
    """Distance from each point to the nearest boundary edge (an edge of one triangle only)."""
    edges = np.sort(mesh.triangles[:, [[0, 1], [1, 2], [2, 0]]].reshape(-1, 2), axis=1)
    unique, counts = np.unique(edges, axis=0, return_counts=True)
    boundary = mesh.vertices[unique[counts == 1]][:, :, :2]
    lines = shapely.linestrings(boundary)
    return shapely.distance(shapely.union_all(lines), shapely.points(points))


def test_raster_agrees_with_exact_tests_except_within_1cm_of_edges(nav, mapper):
    pelvis, forward = random_bodies(nav.tight_mesh, 256, seed=0)
    fast = mapper.maps(pelvis, forward)
    exact = mapper.maps(pelvis, forward, exact=True)
    assert fast.shape == (256, 16, 16) and fast.dtype == np.float32
    assert set(np.unique(fast)) <= {-1.0, 1.0}
    agreement = np.mean(fast == exact)
    assert agreement >= 0.995, f"raster agrees on {agreement:.4%} of cells"
    walkable_share = np.mean(exact > 0)
    assert 0.2 < walkable_share < 0.99, "maps must show both walkable and occupied cells"
    centres = cell_centres_world(pelvis, forward).reshape(-1, 2)
    differ = (fast != exact).reshape(-1)
    if differ.any():
        assert boundary_distance(nav.tight_mesh, centres[differ]).max() <= 0.01


def test_exact_maps_match_brute_force_over_all_triangles(nav, mapper):
    pelvis, forward = random_bodies(nav.tight_mesh, 64, seed=1)
    exact = mapper.maps(pelvis, forward, exact=True).reshape(-1) > 0
    centres = cell_centres_world(pelvis, forward).reshape(-1, 2)
    # independent reference: barycentric coordinates against every triangle, no binning
    tri = nav.tight_mesh.vertices[nav.tight_mesh.triangles][:, :, :2]
    a, b, c = tri[:, 0], tri[:, 1], tri[:, 2]
    v0, v1 = b - a, c - a
    den = v0[:, 0] * v1[:, 1] - v1[:, 0] * v0[:, 1]
    rel = centres[:, None, :] - a[None]
    u = (rel[..., 0] * v1[None, :, 1] - v1[None, :, 0] * rel[..., 1]) / den
    v = (v0[None, :, 0] * rel[..., 1] - rel[..., 0] * v0[None, :, 1]) / den
    brute = np.any((u >= -1e-9) & (v >= -1e-9) & (u + v <= 1 + 1e-9), axis=1)
    differ = brute != exact
    assert differ.sum() == 0 or boundary_distance(nav.tight_mesh, centres[differ]).max() < 1e-5


def test_cell_ordering_rows_forward_columns_right():
    nav = SceneNavigation.build(hand_room())
    mapper = WalkabilityMapper(nav.tight_mesh)
    # at (0.72, 2.03) facing +y the bed (y >= 2.5) is ahead; the west wall (x = 0) is to the left
    facing_north = mapper.maps(np.array([[0.72, 2.03]]), np.array([[0.0, 1.0]]))[0]
    assert np.all(facing_north[15, 4:] == -1), "row 15 is ahead: the bed"
    assert np.all(facing_north[0:4, 4:12] == 1), "rows behind are open floor"
    assert np.all(facing_north[4:10, 0] == -1), "column 0 is to the left: the wall"
    assert np.all(facing_north[4:10, 15] == 1), "column 15 is to the right: open floor"
    # turning left to face -x (west) turns the world right in the map: a 90° rotation
    facing_west = mapper.maps(np.array([[0.72, 2.03]]), np.array([[-1.0, 0.0]]))[0]
    assert np.array_equal(facing_west, np.rot90(facing_north, k=1))


def test_torch_tensors_in_and_out(mapper, nav):
    torch = pytest.importorskip("torch")
    pelvis, forward = random_bodies(nav.tight_mesh, 8, seed=3)
    out = mapper.maps(torch.from_numpy(pelvis).float(), torch.from_numpy(forward).float())
    assert isinstance(out, torch.Tensor) and out.shape == (8, 16, 16) and out.dtype == torch.float32
    assert np.mean(out.numpy() == mapper.maps(pelvis, forward)) > 0.99


def test_bad_headings_are_refused(mapper):
    with pytest.raises(InputError, match="forward_xy"):
        mapper.maps(np.zeros((2, 2)), np.array([[0.0, 0.0], [1.0, 0.0]]))
    with pytest.raises(InputError, match="must both be"):
        mapper.maps(np.zeros((2, 2)), np.ones((3, 2)))
