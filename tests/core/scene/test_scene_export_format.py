"""The add-on's scene export: write/read round trip, load_scene on it, strict validation."""
import json
import subprocess
import sys

import numpy as np
import pytest

from core.errors import InputError
from core.scene.export_format import (ExportedObject, ExportFormatError, read_scene_export,
                                      write_scene_export)
from core.scene.loading import load_scene


def _objects():
    floor_v = np.array([[-2, -2, 0], [2, -2, 0], [2, 2, 0], [-2, 2, 0]], dtype=np.float64)
    floor_f = np.array([[0, 1, 2], [0, 2, 3]], dtype=np.int64)
    # a closed tetrahedron standing on the floor
    chair_v = np.array([[0, 0, 0], [0.5, 0, 0], [0, 0.5, 0], [0.1, 0.1, 0.9]], np.float32)
    chair_f = np.array([[0, 2, 1], [0, 1, 3], [1, 2, 3], [2, 0, 3]], np.int32)
    return [ExportedObject("Plane", floor_v, floor_f, category="floor"),
            ExportedObject("Chair.001", chair_v, chair_f),
            ExportedObject("Sofa", chair_v + np.float32([1, 1, 0]), chair_f, category="sofa")]


def test_round_trip_keeps_everything(tmp_path):
    json_path = write_scene_export(tmp_path / "job", _objects(), source={"app": "Blender 5.0"})
    assert json_path.name == "scene.json" and (tmp_path / "job" / "scene.npz").is_file()
    exported = read_scene_export(tmp_path / "job")
    assert [o.name for o in exported.objects] == ["Plane", "Chair.001", "Sofa"]
    assert [o.category for o in exported.objects] == ["floor", None, "sofa"]
    assert exported.up_axis == "Z" and exported.unit == "m"
    assert exported.source == {"app": "Blender 5.0"}
    for original, read in zip(_objects(), exported.objects):
        assert read.vertices.dtype == np.float32 and read.faces.dtype == np.int32
        np.testing.assert_array_equal(read.vertices, original.vertices.astype(np.float32))
        np.testing.assert_array_equal(read.faces, original.faces)
    # the JSON names the format, version and array keys
    header = json.loads(json_path.read_text())
    assert header["format"] == "dimos-scene" and header["version"] == 1
    assert set(header["objects"][0]) == {"name", "category", "vertices", "faces"}


def test_load_scene_reads_the_export(tmp_path):
    write_scene_export(tmp_path, _objects())
    for path in (tmp_path, tmp_path / "scene.json"):
        scene = load_scene(path)
        assert {o.name: o.category for o in scene.objects} == {
            "Plane": "floor", "Chair.001": "chair", "Sofa": "sofa"}
        assert scene.metadata["kind"] == "export" and scene.metadata["floor"] == "detected"
        np.testing.assert_allclose(scene.object("Chair.001").mesh.bounds[1], [0.5, 0.5, 0.9],
                                   atol=1e-6)


def test_y_up_export_is_converted(tmp_path):
    objects = _objects()
    for obj in objects:  # Z-up -> Y-up: (x, y, z) -> (x, z, -y)
        v = obj.vertices.copy()
        obj.vertices = np.stack([v[:, 0], v[:, 2], -v[:, 1]], axis=1)
    write_scene_export(tmp_path, objects, up_axis="Y")
    scene = load_scene(tmp_path)
    np.testing.assert_allclose(scene.object("Chair.001").mesh.bounds[1], [0.5, 0.5, 0.9],
                               atol=1e-6)


def test_module_imports_without_trimesh_or_torch(tmp_path):
    code = ("import sys; import core.scene.export_format, core.scene; "
            "core.scene.default_room_path(); "
            "bad = {'trimesh', 'torch', 'shapely', 'scipy'} & set(sys.modules); "
            "sys.exit(f'imported {bad}' if bad else 0)")
    subprocess.run([sys.executable, "-c", code], check=True, timeout=60)


# ---------------------------------------------------------------- writer refuses bad input

@pytest.mark.parametrize("change, message", [
    (lambda o: setattr(o[1], "vertices", np.zeros((4, 2))), "'Chair.001': vertices must be"),
    (lambda o: setattr(o[1], "faces", np.zeros((2, 4), int)), "'Chair.001': faces must be"),
    (lambda o: setattr(o[1], "faces", np.array([[0, 1, 9]])), "'Chair.001': face indices"),
    (lambda o: setattr(o[1], "name", "Plane"), "'Plane' appears twice"),
    (lambda o: setattr(o[2], "name", ""), r"objects\[2\]: 'name'"),
    (lambda o: o[2].vertices.__setitem__((0, 0), np.nan), "'Sofa': 1 vertices are NaN"),
])
def test_writer_validation(tmp_path, change, message):
    objects = _objects()
    change(objects)
    with pytest.raises(ExportFormatError, match=message):
        write_scene_export(tmp_path, objects)


def test_writer_needs_objects_and_known_axis(tmp_path):
    with pytest.raises(ExportFormatError, match="at least one object"):
        write_scene_export(tmp_path, [])
    with pytest.raises(ExportFormatError, match="up_axis"):
        write_scene_export(tmp_path, _objects(), up_axis="X")


# ---------------------------------------------------------------- reader refuses bad files

def _edit_json(folder, edit):
    path = folder / "scene.json"
    header = json.loads(path.read_text())
    edit(header)
    path.write_text(json.dumps(header))


def _edit_arrays(folder, edit):
    path = folder / "scene.npz"
    with np.load(path) as archive:
        arrays = dict(archive)
    edit(arrays)
    np.savez(path, **arrays)


@pytest.mark.parametrize("edit, message", [
    (lambda h: h.pop("version"), "missing key 'version'"),
    (lambda h: h.update(format="other"), "'format' must be 'dimos-scene'"),
    (lambda h: h.update(version=2), "'version' 2 is not supported"),
    (lambda h: h.update(unit="cm"), "'unit' must be"),
    (lambda h: h.update(up_axis="X"), "'up_axis' must be"),
    (lambda h: h.update(objects=[]), "'objects' must be a non-empty list"),
    (lambda h: h["objects"][1].pop("faces"), "object 'Chair.001' is missing key 'faces'"),
    (lambda h: h["objects"][1].update(vertices="nope"), "'Chair.001': array 'nope'"),
    (lambda h: h["objects"][2].update(category=3), "'Sofa': 'category' must be"),
    (lambda h: h["objects"][2].update(name="Plane"), "'Plane' appears twice"),
])
def test_reader_validates_the_header(tmp_path, edit, message):
    write_scene_export(tmp_path, _objects())
    _edit_json(tmp_path, edit)
    with pytest.raises(ExportFormatError, match=message):
        read_scene_export(tmp_path)


@pytest.mark.parametrize("edit, message", [
    (lambda a: a.update(o0001_vertices=a["o0001_vertices"].astype(np.float64)),
     "'Chair.001': vertices must be float32, got float64"),
    (lambda a: a.update(o0001_faces=a["o0001_faces"].astype(np.int64)),
     "'Chair.001': faces must be int32"),
    (lambda a: a.update(o0002_vertices=a["o0002_vertices"][:, :2].copy()),
     r"'Sofa': vertices must have shape \(n, 3\), got \(4, 2\)"),
    (lambda a: a.update(o0002_faces=a["o0002_faces"] + 3),
     "'Sofa': faces index vertices 3..6 but there are only 4"),
    (lambda a: a["o0001_vertices"].__setitem__((2, 1), np.inf), "'Chair.001': 1 vertices"),
])
def test_reader_validates_the_arrays(tmp_path, edit, message):
    write_scene_export(tmp_path, _objects())
    _edit_arrays(tmp_path, edit)
    with pytest.raises(ExportFormatError, match=message):
        read_scene_export(tmp_path)


def test_reader_reports_broken_files(tmp_path):
    write_scene_export(tmp_path, _objects())
    (tmp_path / "scene.npz").write_bytes(b"broken")
    with pytest.raises(ExportFormatError, match="scene.npz: not a readable .npz"):
        read_scene_export(tmp_path)
    (tmp_path / "scene.npz").unlink()
    with pytest.raises(ExportFormatError, match="scene.npz: file not found"):
        read_scene_export(tmp_path)
    (tmp_path / "scene.json").write_text("{not json")
    with pytest.raises(ExportFormatError, match="scene.json: not readable JSON"):
        read_scene_export(tmp_path)


def test_export_errors_are_input_errors(tmp_path):
    write_scene_export(tmp_path, _objects())
    _edit_json(tmp_path, lambda h: h.update(unit="ft"))
    with pytest.raises(InputError):  # load_scene lets the format error through as it is
        load_scene(tmp_path)
