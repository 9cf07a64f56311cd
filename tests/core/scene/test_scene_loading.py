"""load_scene on every supported format, axis and unit conversion, floor detection, and the
errors for files that cannot be used."""
import numpy as np
import pytest
import trimesh

from core.errors import InputError, SceneError
from core.scene.loading import category_from_name, load_scene


def _box(extents, centre):
    return trimesh.creation.box(extents=extents,
                                transform=trimesh.transformations.translation_matrix(centre))


def _room_parts(z0=0.0):
    """A 4 x 3 m floor slab (top at z0) with a chair-sized box and a table-sized box on it."""
    return {
        "Floor": _box([4.0, 3.0, 0.05], [0.0, 0.0, z0 - 0.025]),
        "Chair.001": _box([0.45, 0.45, 0.9], [1.0, 0.5, z0 + 0.45]),
        "dining_table": _box([1.2, 0.8, 0.75], [-1.0, -0.5, z0 + 0.375]),
    }


def _scene(parts, to_y_up=False):
    scene = trimesh.Scene()
    for name, mesh in parts.items():
        mesh = mesh.copy()
        if to_y_up:  # Z-up -> Y-up: (x, y, z) -> (x, z, -y)
            mesh.apply_transform(np.array([[1, 0, 0, 0], [0, 0, 1, 0], [0, -1, 0, 0],
                                           [0, 0, 0, 1]], dtype=float))
        scene.add_geometry(mesh, node_name=name, geom_name=name)
    return scene


@pytest.mark.parametrize("suffix", ["glb", "gltf", "obj"])
def test_multi_object_formats_keep_names_and_categories(tmp_path, suffix):
    path = tmp_path / f"room.{suffix}"
    _scene(_room_parts(z0=0.7)).export(path)
    scene = load_scene(path, up_axis="Z")
    names = {o.name: o.category for o in scene.objects}
    assert names == {"Floor": "floor", "Chair.001": "chair", "dining_table": "table"}
    assert scene.metadata["floor"] == "detected"
    # the floor slab's top was at 0.7: it is now at 0, the chair stands on it
    assert abs(scene.floor.bounds[:, 2]).max() < 1e-6
    chair = scene.object("Chair.001").mesh
    np.testing.assert_allclose(chair.bounds, [[0.775, 0.275, 0.0], [1.225, 0.725, 0.9]],
                               atol=1e-5)
    # the floor is not an obstacle
    assert len(scene.obstacle_mesh().faces) == 24


@pytest.mark.parametrize("suffix", ["ply", "stl"])
def test_single_mesh_formats_are_named_after_the_file(tmp_path, suffix):
    path = tmp_path / f"OfficeChair.{suffix}"
    _box([0.5, 0.5, 0.9], [0, 0, 0.45 + 0.2]).export(path)
    scene = load_scene(path)
    assert [o.name for o in scene.objects] == ["OfficeChair"]
    assert scene.objects[0].category == "chair"
    # no floor in the file: one is made from the bounds, at the object's lowest point
    assert scene.metadata["floor"] == "bounds"
    assert scene.objects[0].mesh.bounds[0, 2] == pytest.approx(0.0, abs=1e-9)
    assert scene.floor.bounds[0, 0] < -0.25 - 0.5 and scene.floor.bounds[1, 1] > 0.25 + 0.5


def test_folder_of_files_one_object_per_file(tmp_path):
    parts = _room_parts()
    for name, mesh in parts.items():
        mesh.export(tmp_path / f"{name.replace('.', '_')}.stl")
    (tmp_path / "notes.txt").write_text("not a mesh")
    scene = load_scene(tmp_path)
    assert sorted(o.name for o in scene.objects) == ["Chair_001", "Floor", "dining_table"]
    assert scene.object("Chair_001").category == "chair"
    assert scene.metadata["kind"] == "folder"


def test_y_up_glb_is_turned_z_up_by_default(tmp_path):
    path = tmp_path / "room.glb"
    _scene(_room_parts(), to_y_up=True).export(path)
    scene = load_scene(path)  # glTF is Y-up by its standard
    assert scene.metadata["up_axis"] == "Y"
    table = scene.object("dining_table").mesh
    np.testing.assert_allclose(table.bounds, [[-1.6, -0.9, 0.0], [-0.4, -0.1, 0.75]], atol=1e-5)


def test_unit_scale_turns_centimetres_into_metres(tmp_path):
    path = tmp_path / "room_cm.obj"
    parts = {k: m.copy().apply_scale(100.0) for k, m in _room_parts().items()}
    _scene(parts).export(path)
    scene = load_scene(path, up_axis="Z", unit_scale=0.01)
    extent = scene.object("Chair.001").mesh.extents
    np.testing.assert_allclose(extent, [0.45, 0.45, 0.9], atol=1e-5)


def test_duplicate_names_get_blender_suffixes(tmp_path):
    (tmp_path / "a").mkdir()
    for folder in ("a",):
        for i, name in enumerate(["Chair.obj", "chair.ply"]):
            _box([0.4, 0.4, 0.8], [i * 1.0, 0, 0.4]).export(tmp_path / folder / name)
    scene = load_scene(tmp_path / "a")
    names = [o.name for o in scene.objects]
    assert len(set(names)) == len(names) == 2
    assert all(o.category == "chair" for o in scene.objects)
    again = load_scene(tmp_path / "a")
    assert [o.name for o in again.objects] == names  # stable between loads


def test_obvious_walls_are_found_by_shape(tmp_path):
    parts = _room_parts()
    parts["Mesh_17"] = _box([4.0, 0.12, 2.5], [0.0, 1.56, 1.25])
    path = tmp_path / "room.glb"
    _scene(parts).export(path)
    assert load_scene(path, up_axis="Z").object("Mesh_17").category == "wall"


@pytest.mark.parametrize("name, category", [
    ("Chair.001", "chair"), ("OfficeChair", "chair"), ("arm_chair", "chair"),
    ("Armchair.002", "armchair"), ("bar-stool", "stool"), ("Couch", "sofa"),
    ("SOFA_3seat", "sofa"), ("Bed.001", "bed"), ("double_bed", "bed"), ("WritingDesk", "desk"),
    ("dining_table_2", "table"), ("Bedside table", "other"), ("Lamp", "other"),
    ("Wall.003", "wall"), ("Floor", "floor"), ("Cube.004", "other"),
])
def test_categories_from_names(name, category):
    assert category_from_name(name) == category


# ---------------------------------------------------------------- bad input

def test_missing_file(tmp_path):
    with pytest.raises(InputError, match="no such file"):
        load_scene(tmp_path / "nothing.glb")


def test_unreadable_file_names_the_file(tmp_path):
    path = tmp_path / "broken.glb"
    path.write_bytes(b"this is not a glb")
    with pytest.raises(InputError, match="broken.glb: cannot read"):
        load_scene(path)


def test_unsupported_suffix(tmp_path):
    path = tmp_path / "room.fbx"
    path.write_bytes(b"\x00")
    with pytest.raises(InputError, match="unsupported file type"):
        load_scene(path)


def test_empty_file(tmp_path):
    path = tmp_path / "empty.obj"
    path.write_text("# no geometry\n")
    with pytest.raises(InputError, match="empty.obj: contains no triangles"):
        load_scene(path)


def test_empty_folder(tmp_path):
    with pytest.raises(InputError, match="no mesh files"):
        load_scene(tmp_path)


def test_nan_vertices_name_the_object(tmp_path):
    path = tmp_path / "nan.obj"
    path.write_text("o Table\nv 0 0 0\nv 1 0 0\nv nan 1 0\nv 0 0 1\nf 1 2 3\nf 1 2 4\n")
    with pytest.raises(InputError, match="nan.obj: object 'Table' has 1 NaN or infinite"):
        load_scene(path)


def test_infinite_vertices(tmp_path):
    path = tmp_path / "inf.obj"
    path.write_text("o Sofa\nv 0 0 0\nv 1 0 0\nv inf 1 0\nf 1 2 3\n")
    with pytest.raises(InputError, match="'Sofa'.*NaN or infinite"):
        load_scene(path)


def test_absurd_scale_suggests_unit_scale(tmp_path):
    path = tmp_path / "room_cm.glb"
    parts = {k: m.copy().apply_scale(100.0) for k, m in _room_parts().items()}  # 400 cm wide
    _scene(parts).export(path)
    with pytest.raises(SceneError, match=r"too large for a room.*unit_scale=0\.01"):
        load_scene(path, up_axis="Z")


def test_tiny_scale(tmp_path):
    path = tmp_path / "room_km.stl"
    _box([0.004, 0.003, 0.0025], [0, 0, 0]).export(path)
    with pytest.raises(SceneError, match="too small for a room"):
        load_scene(path)


def test_wrong_up_axis_gives_no_floor_with_a_hint(tmp_path):
    path = tmp_path / "room.obj"
    _scene(_room_parts(), to_y_up=True).export(path)  # a Y-up file read as Z-up
    with pytest.raises(SceneError, match=r"no floor found.*up_axis='Y'"):
        load_scene(path, up_axis="Z")
    assert load_scene(path, up_axis="Y").metadata["floor"] == "detected"


def test_flat_scene_has_no_floor(tmp_path):
    path = tmp_path / "sheet.stl"
    # a vertical sheet only 1 cm thick in y: nothing to stand on
    _box([2.0, 0.01, 1.0], [0, 0, 0.5]).export(path)
    with pytest.raises(SceneError, match="no floor found"):
        load_scene(path)


@pytest.mark.parametrize("kwargs, message", [
    ({"up_axis": "X"}, "up_axis must be"), ({"unit_scale": 0.0}, "unit_scale must be"),
    ({"unit_scale": float("nan")}, "unit_scale must be"),
])
def test_bad_arguments(tmp_path, kwargs, message):
    path = tmp_path / "chair.stl"
    _box([0.5, 0.5, 0.9], [0, 0, 0.45]).export(path)
    with pytest.raises(InputError, match=message):
        load_scene(path, **kwargs)
