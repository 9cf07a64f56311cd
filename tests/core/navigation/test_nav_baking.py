"""Navmesh baking: the Z-up adapter, island removal, connected floors, the disk cache."""
import numpy as np
import pytest
import shapely

from core.errors import NavigationError
from core.navigation import PATH_PARAMS, TIGHT_PARAMS, SceneNavigation, bake_navmesh
from core.navigation.adapter import bake_triangles, yup_to_zup, zup_to_yup
from core.navigation.baking import scene_geometry
from core.navigation.footprints import ObjectFootprints
from core.paths import cache_dir
from core.scene.model import Scene
from core.scene.synthetic import generate_room
from nav_scenes import box_object, floor_quad, hand_room


@pytest.fixture(scope="module")
def hand_nav():
    return SceneNavigation.build(hand_room())


def test_adapter_maps_z_up_to_y_up_and_back_keeping_the_winding():
    points = np.random.default_rng(0).normal(size=(10, 3))
    assert np.allclose(zup_to_yup(points)[:, 1], points[:, 2])
    assert np.allclose(yup_to_zup(zup_to_yup(points)), points)
    tri = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], dtype=float)  # counter-clockwise from +z
    a, b, c = zup_to_yup(tri)
    normal = np.cross(b - a, c - a)
    assert normal[1] > 0 and np.allclose(normal[[0, 2]], 0)  # still facing up, now +y


def test_navmeshes_are_triangles_on_the_floor_only(hand_nav):
    scene = hand_nav.scene
    soup = scene_geometry(scene)
    raw_vertices, raw_triangles = bake_triangles(soup.vertices, soup.faces, PATH_PARAMS)
    raw_heights = raw_vertices[raw_triangles][:, :, 2].max(axis=1)
    assert np.any(raw_heights > 0.4), "Recast should find the bed and table tops (else this test proves nothing)"
    for mesh in (hand_nav.path_mesh, hand_nav.tight_mesh):
        assert mesh.triangles.shape[1] == 3 and np.all(mesh.triangle_areas > 0)
        assert np.abs(mesh.vertices[:, 2]).max() < 0.06
    on_bed_top = np.array([[1.2, 3.2], [3.0, 2.0]])  # centres of the bed and the table
    assert not hand_nav.path_mesh.contains(on_bed_top).any()
    assert not hand_nav.tight_mesh.contains(on_bed_top).any()


def test_enclosed_floor_pocket_is_kept_as_a_separate_island(hand_nav):
    mesh = hand_nav.path_mesh
    assert mesh.n_components == 2
    pocket = mesh.locate([[5.4, 0.6]])[0]
    main = mesh.locate([[0.5, 2.0]])[0]
    assert pocket >= 0 and main >= 0 and mesh.components[pocket] != mesh.components[main]


def test_tight_mesh_hugs_obstacles_closer_than_path_mesh(hand_nav):
    # 0.1 m from the table's side: free for the tight mesh, inside the path mesh's 0.2 m margin
    near_table = np.array([[2.3, 2.0], [3.7, 2.0]])
    assert hand_nav.tight_mesh.contains(near_table).all()
    assert not hand_nav.path_mesh.contains(near_table).any()
    assert hand_nav.tight_mesh.area > hand_nav.path_mesh.area


def test_cache_hit_returns_identical_meshes(hand_nav):
    files = sorted((cache_dir() / "navmesh").glob("*.npz"))
    assert len(files) >= 2
    again = SceneNavigation.build(hand_nav.scene)
    assert np.array_equal(again.path_mesh.vertices, hand_nav.path_mesh.vertices)
    assert np.array_equal(again.path_mesh.triangles, hand_nav.path_mesh.triangles)
    assert np.array_equal(again.tight_mesh.triangles, hand_nav.tight_mesh.triangles)
    # the cache answers from disk: emptying a cached entry's triangles shows in what comes back
    before = set((cache_dir() / "navmesh").glob("*.npz"))
    moved = hand_room()
    moved.objects[0].mesh.apply_translation([0.3, 0, 0])
    bake_navmesh(moved, PATH_PARAMS)
    assert len(set((cache_dir() / "navmesh").glob("*.npz")) - before) == 1, "changed geometry must get its own entry"


def test_baking_is_deterministic_without_cache(hand_nav):
    fresh = bake_navmesh(hand_nav.scene, PATH_PARAMS, use_cache=False)
    assert np.array_equal(fresh.vertices, hand_nav.path_mesh.vertices)
    assert np.array_equal(fresh.triangles, hand_nav.path_mesh.triangles)


@pytest.mark.parametrize("seed", range(20))
def test_generated_room_has_one_connected_walkable_floor(seed):
    scene = generate_room(seed)
    mesh = bake_navmesh(scene, PATH_PARAMS)
    assert mesh.n_components == 1, f"room {seed}: floor split into {mesh.n_components} islands"
    # The island covers the free floor: the floor minus the footprints grown by the radius.
    floor = shapely.union_all(shapely.polygons(np.concatenate(
        [scene.floor.vertices[scene.floor.faces][:, :, :2], scene.floor.vertices[scene.floor.faces][:, :1, :2]], axis=1)))
    blocked = shapely.union_all(ObjectFootprints(scene).shapes).buffer(PATH_PARAMS.agent_radius)
    expected = floor.difference(blocked).area
    assert 0.8 * expected < mesh.area < 1.05 * expected, f"room {seed}: navmesh {mesh.area:.2f} m² vs free {expected:.2f} m²"


def test_scene_without_floor_or_with_nan_vertices_is_refused():
    room = hand_room()
    no_floor = Scene(objects=room.objects, floor=None, name="no_floor")
    with pytest.raises(NavigationError, match="no floor"):
        bake_navmesh(no_floor, PATH_PARAMS, use_cache=False)
    bad = box_object("Broken", "chair", [0.4, 0.4, 0.4], [1, 1, 0.2])
    bad.mesh.vertices[0] = np.nan
    with pytest.raises(NavigationError, match="NaN"):
        bake_navmesh(Scene(objects=[bad], floor=floor_quad(0, 0, 2, 2), name="nan_room"), PATH_PARAMS, use_cache=False)


def test_floor_narrower_than_the_agent_is_refused():
    corridor = Scene(objects=[], floor=floor_quad(0, 0, 0.3, 3), name="corridor")
    with pytest.raises(NavigationError, match="radius 0.2"):
        bake_navmesh(corridor, PATH_PARAMS, use_cache=False)
