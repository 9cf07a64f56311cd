"""SDF cache round trips and the errors bad meshes and files give."""
import numpy as np
import pytest
import trimesh

from core.errors import InputError
from core.geometry import SDFGrid, cached_sdf_grid, compute_sdf_grid, object_sdf_grid, signed_distance
from core.paths import cache_dir
from core.scene.model import SceneObject
from sdf_shapes import box_chair


def test_save_load_round_trip(tmp_path):
    grid = compute_sdf_grid(box_chair(), resolution=12, name="Chair.001", progress=False)
    loaded = SDFGrid.load(grid.save(tmp_path / "chair.npz"))
    assert np.array_equal(loaded.values, grid.values) and np.array_equal(loaded.gradients, grid.gradients)
    assert np.array_equal(loaded.box_min, grid.box_min) and np.array_equal(loaded.box_max, grid.box_max)
    assert (loaded.name, loaded.backend, loaded.include_floor) == ("Chair.001", "igl", True)
    points = np.random.default_rng(0).uniform(-1, 1, (100, 3))
    assert np.array_equal(loaded.sample(points)[0], grid.sample(points)[0])


def test_cache_is_keyed_by_mesh_and_parameters():
    chair = box_chair()
    first = cached_sdf_grid(chair, resolution=10, name="Chair.001", progress=False)
    files = sorted((cache_dir() / "sdf").glob("Chair.001-*.npz"))
    assert len(files) == 1
    stamp = files[0].stat().st_mtime_ns
    again = cached_sdf_grid(chair, resolution=10, name="Chair.001", progress=False)
    assert np.array_equal(again.values, first.values) and files[0].stat().st_mtime_ns == stamp
    cached_sdf_grid(chair, resolution=10, margin=0.2, name="Chair.001", progress=False)
    moved = chair.copy()
    moved.apply_translation((0.5, 0, 0))
    shifted = object_sdf_grid(SceneObject(name="Chair.001", mesh=moved, category="chair"), resolution=10,
                              progress=False)
    assert len(list((cache_dir() / "sdf").glob("Chair.001-*.npz"))) == 3
    assert np.allclose(shifted.box_min, first.box_min + [0.5, 0, 0])


def test_damaged_cache_entry_is_rebuilt():
    chair = box_chair()
    cached_sdf_grid(chair, resolution=8, name="Damaged", progress=False)
    (path,) = (cache_dir() / "sdf").glob("Damaged-*.npz")
    path.write_bytes(b"not a zip file")
    grid = cached_sdf_grid(chair, resolution=8, name="Damaged", progress=False)
    assert grid.resolution == 8 and SDFGrid.load(path).resolution == 8


def test_unreadable_file_names_it(tmp_path):
    bad = tmp_path / "broken.npz"
    bad.write_bytes(b"garbage")
    with pytest.raises(InputError, match="broken.npz"):
        SDFGrid.load(bad)
    with pytest.raises(InputError, match="does not exist"):
        SDFGrid.load(tmp_path / "missing.npz")


def test_empty_mesh_names_the_object():
    with pytest.raises(InputError, match="Lamp.003.*empty"):
        compute_sdf_grid(trimesh.Trimesh(), name="Lamp.003", progress=False)


def test_nan_vertices_name_the_object():
    chair = box_chair()
    vertices = chair.vertices.copy()
    vertices[5] = np.nan
    broken = trimesh.Trimesh(vertices, chair.faces, process=False)
    with pytest.raises(InputError, match="Chair.002.*NaN"):
        compute_sdf_grid(broken, name="Chair.002", progress=False)
    with pytest.raises(InputError, match="Chair.002"):
        object_sdf_grid(SceneObject(name="Chair.002", mesh=broken), resolution=8, progress=False)


def test_bad_parameters():
    with pytest.raises(InputError, match="backend"):
        compute_sdf_grid(box_chair(), backend="voxels", name="Chair", progress=False)
    with pytest.raises(InputError, match="resolution"):
        compute_sdf_grid(box_chair(), resolution=1, name="Chair", progress=False)
    with pytest.raises(InputError, match="margin"):
        compute_sdf_grid(box_chair(), margin=0.0, name="Chair", progress=False)
    with pytest.raises(InputError, match="zero area"):
        compute_sdf_grid(trimesh.Trimesh([[0, 0, 0], [1, 0, 0], [2, 0, 0]], [[0, 1, 2]], process=False),
                         name="Line", progress=False)


def test_degenerate_and_flat_meshes_work():
    chair = box_chair()
    # add zero-area slivers, a duplicated face and an unreferenced vertex
    vertices = np.vstack([chair.vertices, [[0.0, 0.0, 0.8], [0.1, 0.0, 0.8], [5.0, 5.0, 5.0]]])
    n = len(chair.vertices)
    faces = np.vstack([chair.faces, [[n, n + 1, n + 1], [n, n, n]], chair.faces[:1]])
    messy = trimesh.Trimesh(vertices, faces, process=False)
    values, gradients = signed_distance(messy, np.array([[0.0, 0.0, 0.455], [0.0, 0.0, 1.5]]))
    assert values[0] < 0 < values[1] and np.isfinite(gradients).all()
    # a single flat quad (zero thickness, as a rug or a picture can be) still gets a grid
    quad = trimesh.Trimesh([[0, 0, 0.3], [1, 0, 0.3], [1, 1, 0.3], [0, 1, 0.3]], [[0, 1, 2], [0, 2, 3]], process=False)
    grid = compute_sdf_grid(quad, resolution=16, name="Rug", progress=False)
    assert np.isfinite(grid.values).all() and grid.values.min() < 0  # the floor is below it
    value, _ = grid.sample(np.array([[0.5, 0.5, 0.5]]))
    assert value[0] == pytest.approx(0.2, abs=1e-3)
