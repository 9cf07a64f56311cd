"""The scene export of the Blender add-on: a folder with `scene.json` and `scene.npz`.

This module is imported both by the core and by the add-on inside Blender's own Python
(numpy < 2), so it uses only numpy, json and the standard library; the same code writes and
reads the files. The format is described in docs/formats.md.

scene.json:
    {"format": "dimos-scene", "version": 1, "unit": "m", "up_axis": "Z",
     "objects": [{"name": "Chair.001", "category": "chair",
                  "vertices": "o0000_vertices", "faces": "o0000_faces"}, ...],
     "source": {...}}                      # optional, free-form (application, file name)
scene.npz: for each object, world-space float32 vertices (N, 3) and int32 triangles (M, 3)
under the keys named in scene.json.
"""
from __future__ import annotations

import json
import os
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterable, Optional, Union

import numpy as np

from ..errors import InputError  # relative: inside Blender this package is the extension's own copy

FORMAT_NAME = "dimos-scene"
FORMAT_VERSION = 1
JSON_NAME = "scene.json"
ARRAYS_NAME = "scene.npz"
UNITS = ("m",)
UP_AXES = ("Z", "Y")


class ExportFormatError(InputError):
    """A scene export that breaks the format: the message names the file, object and field."""


@dataclass
class ExportedObject:
    name: str
    vertices: np.ndarray            # (N, 3) float32, world space, `unit` metres
    faces: np.ndarray               # (M, 3) int32, indices into vertices
    category: Optional[str] = None


@dataclass
class ExportedScene:
    objects: list
    unit: str = "m"
    up_axis: str = "Z"
    source: dict = field(default_factory=dict)
    path: Optional[Path] = None


def write_scene_export(folder: Union[str, os.PathLike], objects: Iterable[ExportedObject],
                       up_axis: str = "Z", unit: str = "m",
                       source: Optional[dict] = None) -> Path:
    """Write `objects` into `folder` (created if needed) as scene.json + scene.npz.

    Vertices are converted to float32 and faces to int32 (faces must be triangles whose
    indices fit int32 and the vertex count). Returns the path of scene.json.
    """
    folder = Path(folder)
    objects = list(objects)
    if up_axis not in UP_AXES:
        raise ExportFormatError(f"up_axis must be one of {UP_AXES}, got {up_axis!r}")
    if unit not in UNITS:
        raise ExportFormatError(f"unit must be one of {UNITS} (convert to metres first), "
                                f"got {unit!r}")
    if not objects:
        raise ExportFormatError("a scene export needs at least one object")
    arrays = {}
    entries = []
    seen = set()
    for index, obj in enumerate(objects):
        _check_name(obj.name, index, seen)
        vertices = np.asarray(obj.vertices)
        faces = np.asarray(obj.faces)
        if vertices.ndim != 2 or vertices.shape[1] != 3 or not np.issubdtype(vertices.dtype,
                                                                              np.number):
            raise ExportFormatError(f"object '{obj.name}': vertices must be a numeric (N, 3) "
                                    f"array, got shape {vertices.shape} {vertices.dtype}")
        if faces.ndim != 2 or faces.shape[1] != 3 or not np.issubdtype(faces.dtype, np.integer):
            raise ExportFormatError(f"object '{obj.name}': faces must be an integer (M, 3) "
                                    f"array of triangles, got shape {faces.shape} {faces.dtype}")
        vertices32 = vertices.astype(np.float32)
        if faces.size and (faces.min() < 0 or faces.max() >= len(vertices)):
            raise ExportFormatError(f"object '{obj.name}': face indices must lie in "
                                    f"[0, {len(vertices) - 1}], got {faces.min()}..{faces.max()}")
        _check_finite(obj.name, vertices32)
        v_key, f_key = f"o{index:04d}_vertices", f"o{index:04d}_faces"
        arrays[v_key] = vertices32
        arrays[f_key] = faces.astype(np.int32)
        entry = {"name": obj.name, "vertices": v_key, "faces": f_key}
        if obj.category is not None:
            if not isinstance(obj.category, str) or not obj.category:
                raise ExportFormatError(f"object '{obj.name}': category must be a non-empty "
                                        f"string, got {obj.category!r}")
            entry["category"] = obj.category
        entries.append(entry)
    header = {"format": FORMAT_NAME, "version": FORMAT_VERSION, "unit": unit,
              "up_axis": up_axis, "objects": entries}
    if source:
        header["source"] = dict(source)
    folder.mkdir(parents=True, exist_ok=True)
    # Arrays first, JSON last: a reader that finds scene.json finds complete arrays.
    tmp_arrays = folder / (ARRAYS_NAME + ".tmp")
    with open(tmp_arrays, "wb") as handle:
        np.savez(handle, **arrays)
    os.replace(tmp_arrays, folder / ARRAYS_NAME)
    tmp_json = folder / (JSON_NAME + ".tmp")
    tmp_json.write_text(json.dumps(header, indent=1), encoding="utf-8")
    os.replace(tmp_json, folder / JSON_NAME)
    return folder / JSON_NAME


def is_scene_export(path: Union[str, os.PathLike]) -> bool:
    """True for a folder holding scene.json, or a path to a scene.json file."""
    path = Path(path)
    return (path.is_dir() and (path / JSON_NAME).is_file()) or \
        (path.is_file() and path.name == JSON_NAME)


def read_scene_export(path: Union[str, os.PathLike]) -> ExportedScene:
    """Read and validate an export (its folder or its scene.json). Every problem raises
    ExportFormatError naming the file, object and field."""
    path = Path(path)
    json_path = path / JSON_NAME if path.is_dir() else path
    arrays_path = json_path.parent / ARRAYS_NAME
    if not json_path.is_file():
        raise ExportFormatError(f"{json_path}: file not found")
    try:
        header = json.loads(json_path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as error:
        raise ExportFormatError(f"{json_path}: not readable JSON ({error})") from None
    where = str(json_path)
    if not isinstance(header, dict):
        raise ExportFormatError(f"{where}: the top level must be an object, "
                                f"got {type(header).__name__}")
    for key in ("format", "version", "unit", "up_axis", "objects"):
        if key not in header:
            raise ExportFormatError(f"{where}: missing key '{key}'")
    if header["format"] != FORMAT_NAME:
        raise ExportFormatError(f"{where}: 'format' must be '{FORMAT_NAME}', "
                                f"got {header['format']!r}")
    if header["version"] != FORMAT_VERSION or isinstance(header["version"], bool):
        raise ExportFormatError(f"{where}: 'version' {header['version']!r} is not supported "
                                f"(this reader knows version {FORMAT_VERSION})")
    if header["unit"] not in UNITS:
        raise ExportFormatError(f"{where}: 'unit' must be one of {UNITS}, got {header['unit']!r}")
    if header["up_axis"] not in UP_AXES:
        raise ExportFormatError(f"{where}: 'up_axis' must be one of {UP_AXES}, "
                                f"got {header['up_axis']!r}")
    entries = header["objects"]
    if not isinstance(entries, list) or not entries:
        raise ExportFormatError(f"{where}: 'objects' must be a non-empty list")
    source = header.get("source", {})
    if not isinstance(source, dict):
        raise ExportFormatError(f"{where}: 'source' must be an object, got {type(source).__name__}")
    if not arrays_path.is_file():
        raise ExportFormatError(f"{arrays_path}: file not found (it holds the meshes that "
                                f"{json_path.name} lists)")
    try:
        archive = np.load(arrays_path, allow_pickle=False)
    except (OSError, ValueError, zipfile.BadZipFile) as error:
        raise ExportFormatError(f"{arrays_path}: not a readable .npz archive ({error})") from None
    objects = []
    seen: set = set()
    with archive:
        for index, entry in enumerate(entries):
            objects.append(_read_object(entry, index, seen, archive, where, arrays_path))
    return ExportedScene(objects=objects, unit=header["unit"], up_axis=header["up_axis"],
                         source=source, path=json_path)


def _read_object(entry, index: int, seen: set, archive, where: str,
                 arrays_path: Path) -> ExportedObject:
    if not isinstance(entry, dict):
        raise ExportFormatError(f"{where}: objects[{index}] must be an object, "
                                f"got {type(entry).__name__}")
    for key in ("name", "vertices", "faces"):
        if key not in entry:
            label = f"'{entry['name']}'" if isinstance(entry.get("name"), str) else f"[{index}]"
            raise ExportFormatError(f"{where}: object {label} is missing key '{key}'")
    name = entry["name"]
    _check_name(name, index, seen, where)
    category = entry.get("category")
    if category is not None and (not isinstance(category, str) or not category):
        raise ExportFormatError(f"{where}: object '{name}': 'category' must be a non-empty "
                                f"string, got {category!r}")
    arrays = {}
    for field_name, dtype in (("vertices", np.float32), ("faces", np.int32)):
        key = entry[field_name]
        if not isinstance(key, str):
            raise ExportFormatError(f"{where}: object '{name}': '{field_name}' must name an "
                                    f"array in {arrays_path.name}, got {key!r}")
        if key not in archive.files:
            raise ExportFormatError(f"{arrays_path}: object '{name}': array '{key}' "
                                    f"({field_name}) not found")
        try:
            array = archive[key]
        except (OSError, ValueError, zipfile.BadZipFile) as error:
            raise ExportFormatError(f"{arrays_path}: object '{name}': array '{key}' "
                                    f"({field_name}) is unreadable ({error})") from None
        if array.dtype != dtype:
            raise ExportFormatError(f"{arrays_path}: object '{name}': {field_name} must be "
                                    f"{np.dtype(dtype).name}, got {array.dtype}")
        if array.ndim != 2 or array.shape[1] != 3:
            raise ExportFormatError(f"{arrays_path}: object '{name}': {field_name} must have "
                                    f"shape (n, 3), got {array.shape}")
        arrays[field_name] = array
    vertices, faces = arrays["vertices"], arrays["faces"]
    _check_finite(name, vertices, str(arrays_path))
    if faces.size and (faces.min() < 0 or faces.max() >= len(vertices)):
        raise ExportFormatError(f"{arrays_path}: object '{name}': faces index vertices "
                                f"{faces.min()}..{faces.max()} but there are only "
                                f"{len(vertices)} vertices")
    return ExportedObject(name=name, vertices=vertices, faces=faces, category=category)


def _check_name(name, index: int, seen: set, where: str = "") -> None:
    prefix = f"{where}: " if where else ""
    if not isinstance(name, str) or not name.strip():
        raise ExportFormatError(f"{prefix}objects[{index}]: 'name' must be a non-empty string, "
                                f"got {name!r}")
    if name in seen:
        raise ExportFormatError(f"{prefix}object name '{name}' appears twice (names must be "
                                f"unique)")
    seen.add(name)


def _check_finite(name: str, vertices: np.ndarray, where: str = "") -> None:
    bad = ~np.isfinite(vertices).all(axis=1)
    if bad.any():
        prefix = f"{where}: " if where else ""
        first = int(np.flatnonzero(bad)[0])
        raise ExportFormatError(f"{prefix}object '{name}': {int(bad.sum())} vertices are NaN or "
                                f"infinite (first: vertex {first})")


__all__ = ["FORMAT_NAME", "FORMAT_VERSION", "ExportFormatError", "ExportedObject",
           "ExportedScene", "write_scene_export", "read_scene_export", "is_scene_export"]
