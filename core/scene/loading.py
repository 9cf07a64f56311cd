"""Load a user's room into a Scene: Z up, metres, floor at z = 0, one object per node.

Reads what trimesh reads (glb, gltf, obj, ply, stl, off), a folder of such files, and the
add-on's export (a folder with scene.json + scene.npz, see export_format). Objects keep
their names (glTF node names, OBJ object names, file names), made unique Blender-style
("Chair", "Chair.001"), so that later steps can say "sit on Chair.001".
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path
from typing import Optional

import numpy as np
import trimesh

from core.errors import InputError, SceneError
from core.scene.export_format import is_scene_export, read_scene_export
from core.scene.model import Scene, SceneObject
from core.scene.surfaces import estimate_surfaces

MESH_SUFFIXES = (".glb", ".gltf", ".obj", ".ply", ".stl", ".off")
MAX_SCENE_EXTENT = 60.0      # metres; a larger "room" is almost surely in the wrong unit
MIN_SCENE_EXTENT = 0.25     # metres; smaller is a scene in the wrong unit (a stool is 0.3 m)
HORIZONTAL_NZ = 0.99         # |normal z| above this counts as horizontal (about 8 degrees)
FLOOR_MAX_RISE = 0.3         # a floor's top lies at most this far above the lowest point
FLOOR_MIN_SHARE = 0.3        # ... and covers at least this share of the scene's XY bounds
BOUNDS_FLOOR_MARGIN = 1.0    # metres of floor added around a scene that has none

# Y-up to Z-up, as Blender's glTF importer does: (x, y, z) -> (x, -z, y).
_Y_UP_TO_Z_UP = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])


@dataclass
class _RawObject:
    name: str
    vertices: np.ndarray  # (N, 3) float64
    faces: np.ndarray     # (M, 3) int64
    source: Path
    category: Optional[str] = None


def load_scene(path, up_axis: Optional[str] = None, unit_scale: float = 1.0,
               name: Optional[str] = None) -> Scene:
    """Load `path` (a mesh file, a folder of mesh files, or an add-on export) as a Scene.

    up_axis: "Z" or "Y", the file's up axis. None takes it from the format: "Y" for glTF
    (the glTF standard), the header's for an export, "Z" for everything else.
    unit_scale: metres per file unit (0.01 for centimetres, 0.001 for millimetres).
    The result is Z-up, in metres, with its floor at z = 0. Raises InputError for files
    that cannot be used and SceneError for a scene that makes no sense as a room.
    """
    path = Path(path)
    if up_axis is not None and up_axis not in ("Z", "Y"):
        raise InputError(f"{path}: up_axis must be 'Z' or 'Y', got {up_axis!r}")
    if isinstance(unit_scale, bool) or not isinstance(unit_scale, (int, float, np.floating)) \
            or not np.isfinite(unit_scale) or unit_scale <= 0:
        raise InputError(f"{path}: unit_scale must be a positive number (metres per file unit),"
                         f" got {unit_scale!r}")
    if not path.exists():
        raise InputError(f"{path}: no such file or folder")

    if is_scene_export(path):
        exported = read_scene_export(path)
        file_axis = exported.up_axis
        raw = [_RawObject(o.name, o.vertices.astype(np.float64), o.faces.astype(np.int64),
                          exported.path, o.category) for o in exported.objects]
        kind = "export"
    elif path.is_dir():
        files = sorted(p for p in path.iterdir() if p.suffix.lower() in MESH_SUFFIXES)
        if not files:
            raise InputError(f"{path}: the folder holds no mesh files "
                             f"({', '.join(MESH_SUFFIXES)}) and no scene.json")
        raw = [obj for f in files for obj in _read_mesh_file(f, single_name=f.stem)]
        suffixes = {f.suffix.lower() for f in files}
        file_axis = "Y" if suffixes <= {".glb", ".gltf"} else "Z"
        kind = "folder"
    else:
        if path.suffix.lower() not in MESH_SUFFIXES:
            raise InputError(f"{path}: unsupported file type '{path.suffix}' (supported: "
                             f"{', '.join(MESH_SUFFIXES)}, or a folder with scene.json)")
        raw = _read_mesh_file(path, single_name=path.stem)
        file_axis = "Y" if path.suffix.lower() in (".glb", ".gltf") else "Z"
        kind = path.suffix.lower().lstrip(".")
    if not raw:
        raise InputError(f"{path}: contains no triangles (no mesh objects, or only points "
                         f"and lines)")
    axis = up_axis or file_axis

    for obj in raw:
        bad = ~np.isfinite(obj.vertices).all(axis=1)
        if bad.any():
            raise InputError(f"{obj.source}: object '{obj.name}' has {int(bad.sum())} NaN or "
                             f"infinite vertices")
    rotation = _Y_UP_TO_Z_UP if axis == "Y" else np.eye(3)
    for obj in raw:
        obj.vertices = (obj.vertices @ rotation.T) * float(unit_scale)

    _check_scale(path, raw, unit_scale)
    floor_z, floor_mesh, floor_faces, how = _find_floor(path, raw, axis)
    for obj in raw:
        obj.vertices[:, 2] -= floor_z
    floor_mesh.vertices[:, 2] -= floor_z

    names = _unique_names([obj.name for obj in raw])
    room_centre = floor_mesh.bounds[:, :2].mean(axis=0)  # fronts face the room by default
    objects = []
    for obj, unique in zip(raw, names):
        mesh = trimesh.Trimesh(vertices=obj.vertices, faces=obj.faces, process=False)
        category = obj.category or category_from_name(unique)
        if category == "other":
            category = _category_from_shape(mesh, floor_faces.get(id(obj), 0.0))
        surfaces, front = estimate_surfaces(mesh, category, toward=room_centre)
        objects.append(SceneObject(name=unique, mesh=mesh, category=category,
                                   surfaces=surfaces, front=front))
    metadata = {"source": str(path), "kind": kind, "up_axis": axis,
                "unit_scale": float(unit_scale), "floor": how, "floor_offset": float(floor_z)}
    return Scene(objects=objects, floor=floor_mesh, name=name or path.stem, metadata=metadata)


# ---------------------------------------------------------------- reading

def _read_mesh_file(path: Path, single_name: str) -> list[_RawObject]:
    try:
        # split_objects: without it trimesh merges an OBJ's objects that share a material.
        loaded = trimesh.load_scene(path, process=False, split_objects=True,
                                    group_material=False)
    except Exception as error:  # trimesh raises many types for broken files
        raise InputError(f"{path}: cannot read the file ({type(error).__name__}: {error})") \
            from None
    objects = []
    for node in loaded.graph.nodes_geometry:
        transform, geometry_name = loaded.graph[node]
        geometry = loaded.geometry.get(geometry_name)
        if not isinstance(geometry, trimesh.Trimesh) or len(geometry.faces) == 0:
            continue  # points, lines and empty meshes are not obstacles
        vertices = np.asarray(geometry.vertices, dtype=np.float64)
        with np.errstate(invalid="ignore"):
            vertices = trimesh.transform_points(vertices, transform)
        faces = np.asarray(geometry.faces, dtype=np.int64)
        if faces.shape[1] != 3:
            raise InputError(f"{path}: object '{node}' has faces that are not triangles")
        objects.append(_RawObject(str(node), vertices, faces, path))
    if len(objects) == 1 and path.suffix.lower() in (".ply", ".stl", ".off"):
        objects[0].name = single_name  # these formats name nothing; the file name does
    return sorted(objects, key=lambda o: o.name)


def _unique_names(names: list[str]) -> list[str]:
    """Blender-style: a repeated name gets .001, .002, ... in order of appearance."""
    taken = set()
    out = []
    for name in names:
        base = name.strip() or "Object"
        candidate, n = base, 0
        while candidate in taken:
            n += 1
            candidate = f"{base}.{n:03d}"
        taken.add(candidate)
        out.append(candidate)
    return out


# ---------------------------------------------------------------- checks

def _check_scale(path: Path, raw: list[_RawObject], unit_scale: float) -> None:
    points = np.concatenate([o.vertices for o in raw])
    extent = points.max(axis=0) - points.min(axis=0)
    largest = float(extent.max())
    size = " x ".join(f"{v:.3g}" for v in extent)
    if largest > MAX_SCENE_EXTENT:
        hint = _unit_hint(largest, unit_scale)
        raise SceneError(f"{path}: the scene is {size} m (x, y, z) after unit_scale={unit_scale:g}"
                         f", too large for a room (at most {MAX_SCENE_EXTENT:g} m). {hint}")
    if largest < MIN_SCENE_EXTENT:
        raise SceneError(f"{path}: the scene is only {size} m (x, y, z) after unit_scale="
                         f"{unit_scale:g}, too small for a room. If the file is not in metres, "
                         f"pass unit_scale (metres per file unit).")


def _unit_hint(largest: float, unit_scale: float) -> str:
    for factor, unit in ((0.01, "centimetres"), (0.001, "millimetres"), (0.0254, "inches")):
        if largest * factor <= MAX_SCENE_EXTENT:
            return (f"If the file is in {unit}, pass unit_scale={unit_scale * factor:g} "
                    f"(metres per file unit).")
    return "Check the file's unit and pass unit_scale (metres per file unit)."


# ---------------------------------------------------------------- floor and categories

def _face_geometry(obj: _RawObject):
    tri = obj.vertices[obj.faces]
    cross = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    norm = np.linalg.norm(cross, axis=1)
    area = norm / 2
    with np.errstate(invalid="ignore", divide="ignore"):
        normal = np.where(norm[:, None] > 0, cross / norm[:, None], 0.0)
    return tri, normal, area


def _find_floor(path: Path, raw: list[_RawObject], axis: str):
    """The floor height, a floor mesh, the floor area found in each object, and how.

    The floor is the lowest group of upward horizontal faces (within 1 cm of each other)
    that covers FLOOR_MIN_SHARE of the scene's XY bounds and lies within FLOOR_MAX_RISE of
    the lowest point, counting a rise only for objects that are entirely below the group
    (a floor slab), not for furniture tops. Without one, the floor is derived from the
    bounds; a scene whose largest flat surface stands upright is refused (wrong up axis).
    """
    points = np.concatenate([o.vertices for o in raw])
    lo, hi = points.min(axis=0), points.max(axis=0)
    xy_area = float((hi[0] - lo[0]) * (hi[1] - lo[1]))
    zmin = float(lo[2])

    heights, areas, owners, tris = [], [], [], []
    for index, obj in enumerate(raw):
        tri, normal, area = _face_geometry(obj)
        up = (normal[:, 2] > HORIZONTAL_NZ) & (area > 0)
        if up.any():
            heights.append(tri[up][:, :, 2].mean(axis=1))
            areas.append(area[up])
            owners.append(np.full(int(up.sum()), index))
            tris.append(tri[up])
    if heights:
        h = np.concatenate(heights)
        a = np.concatenate(areas)
        owner = np.concatenate(owners)
        t = np.concatenate(tris)
        order = np.argsort(h, kind="stable")
        h, a, owner, t = h[order], a[order], owner[order], t[order]
        start = 0
        while start < len(h):
            level = h[start]
            if level > zmin + FLOOR_MAX_RISE:
                break
            group = (h >= level - 1e-6) & (h <= level + 0.01)
            if a[group].sum() >= FLOOR_MIN_SHARE * xy_area and a[group].sum() >= 0.25:
                owner_ids = np.unique(owner[group])
                slab_ok = level <= zmin + 0.02 or all(
                    raw[i].vertices[:, 2].max() <= level + 0.011 for i in owner_ids)
                if slab_ok:
                    floor_z = float(np.median(h[group]))
                    faces = np.arange(int(group.sum()) * 3).reshape(-1, 3)
                    floor = trimesh.Trimesh(vertices=t[group].reshape(-1, 3).copy(),
                                            faces=faces, process=False)
                    per_object = {id(raw[i]): float(a[group & (owner == i)].sum())
                                  for i in owner_ids}
                    return floor_z, floor, per_object, "detected"
            start = int(np.searchsorted(h, level + 0.01, side="right"))

    _refuse_upright_floor(path, raw, axis, lo, hi)
    if min(hi[0] - lo[0], hi[1] - lo[1]) < 0.1:
        raise SceneError(f"{path}: no floor found: the scene is only "
                         f"{hi[0] - lo[0]:.3g} x {hi[1] - lo[1]:.3g} m across in x, y "
                         f"(is the up axis right? up_axis='{axis}' was used)")
    m = BOUNDS_FLOOR_MARGIN
    vertices = np.array([[lo[0] - m, lo[1] - m, zmin], [hi[0] + m, lo[1] - m, zmin],
                         [hi[0] + m, hi[1] + m, zmin], [lo[0] - m, hi[1] + m, zmin]])
    floor = trimesh.Trimesh(vertices=vertices, faces=[[0, 1, 2], [0, 2, 3]], process=False)
    return zmin, floor, {}, "bounds"


def _refuse_upright_floor(path: Path, raw, axis: str, lo, hi) -> None:
    """A big plane that stands upright and spans the scene's two largest extents is a floor
    read with the wrong up axis. Walls are told apart by their company: a room's walls face
    both X and Y, a fallen floor has no partner facing the other way."""
    extent = hi - lo
    span = np.sort(extent)[-2:].prod()
    facing = np.zeros((2, 2))  # [axis x/y, sign +/-] -> area of upright faces
    horizontal = 0.0
    for obj in raw:
        _, normal, area = _face_geometry(obj)
        horizontal += float(area[np.abs(normal[:, 2]) > HORIZONTAL_NZ].sum())
        for k in range(2):
            facing[k, 0] += float(area[normal[:, k] > HORIZONTAL_NZ].sum())
            facing[k, 1] += float(area[normal[:, k] < -HORIZONTAL_NZ].sum())
    k, sign = np.unravel_index(np.argmax(facing), facing.shape)
    best = facing[k, sign]
    across = facing[1 - k].max()
    if best >= 0.5 * span and best > 2 * horizontal and across < 0.3 * best:
        other = "Y" if axis == "Z" else "Z"
        direction = ("+" if sign == 0 else "-") + "XY"[k]
        raise SceneError(f"{path}: no floor found: the largest flat surface ({best:.3g} m²) "
                         f"stands upright, facing {direction}, and nothing horizontal is "
                         f"large enough. The file is probably {other}-up: pass "
                         f"up_axis='{other}'.")


_NAME_RULES = (  # checked in order on the name's words; the first match wins
    ("armchair", ("armchair", "recliner", "fauteuil")),
    ("stool", ("stool", "barstool", "ottoman", "pouf")),
    ("sofa", ("sofa", "couch", "settee", "loveseat")),
    ("bed", ("bed", "mattress", "futon")),
    ("desk", ("desk",)),
    ("table", ("table",)),
    ("chair", ("chair", "seat")),
    ("wall", ("wall",)),
    ("floor", ("floor", "ground", "carpet", "rug")),
)
_NOT_FURNITURE = ("bedside", "nightstand", "tablecloth", "lamp")


def category_from_name(name: str) -> str:
    """A category from an object's name: "Chair.001" -> chair, "OfficeChair" -> chair,
    "dining_table_2" -> table, "Sofa-3seat" -> sofa, "Bedside table" -> other."""
    words = [w.lower() for w in re.findall(r"[A-Z]+(?![a-z])|[A-Z]?[a-z]+", name)]
    joined = "".join(words)
    if any(bad in joined for bad in _NOT_FURNITURE):
        return "other"
    for category, stems in _NAME_RULES:
        for word in words:
            if any(word == s or word == s + "s" for s in stems):
                return category
    for category, stems in _NAME_RULES:  # compounds such as "armchair" inside "blackarmchair"
        if any(s in joined for s in stems if len(s) >= 5):
            return category
    return "other"


def _category_from_shape(mesh: trimesh.Trimesh, floor_area: float) -> str:
    """Only the obvious cases: the floor itself, and tall thin slabs standing on it (walls)."""
    lo, hi = mesh.bounds
    extent = hi - lo
    if floor_area > 0 and floor_area >= 0.5 * extent[0] * extent[1] and extent[2] < 0.35:
        return "floor"
    thin, long_ = sorted(extent[:2])
    if extent[2] >= 1.8 and thin <= 0.35 and long_ >= 1.0 and lo[2] <= 0.1:
        return "wall"
    return "other"
