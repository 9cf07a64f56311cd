"""The core's Scene from the add-on's scene export: each exported object becomes a scene
object; the floor is the object marked "floor", else the lowest large level faces."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import SceneError

UPWARD_NORMAL_Z = 0.95
FLOOR_LEVEL_TOLERANCE = 0.02
MIN_FLOOR_AREA = 1.0  # m²: a room floor is larger than any seat
FLOOR_MAX_THICKNESS = 0.05


def load_exported_scene(path: Path):
    import trimesh

    from ..scene.export_format import read_scene_export
    from ..scene.model import Scene, SceneObject

    exported = read_scene_export(path)
    objects = []
    for obj in exported.objects:
        mesh = trimesh.Trimesh(np.asarray(obj.vertices, dtype=np.float64), np.asarray(obj.faces),
                               process=False)
        objects.append(SceneObject(name=obj.name, mesh=mesh, category=obj.category or "other"))
    floors = [o for o in objects if o.category == "floor"]
    if not floors:
        # A thin slab at the lowest level is the floor even when nobody said so; without the
        # category, path errors would call every goal "inside object 'Floor'".
        lowest = min(float(o.mesh.bounds[0][2]) for o in objects)
        for o in objects:
            low, high = o.mesh.bounds
            if high[2] - low[2] <= FLOOR_MAX_THICKNESS and low[2] - lowest <= FLOOR_MAX_THICKNESS \
                    and o.mesh.area >= MIN_FLOOR_AREA:
                o.category = "floor"
        floors = [o for o in objects if o.category == "floor"]
    floor = trimesh.util.concatenate([o.mesh for o in floors]) if floors else _floor_faces(objects, path)
    return Scene(objects=objects, floor=floor, name=Path(path).parent.name if Path(path).is_file() else Path(path).name)


def _floor_faces(objects, path):
    import trimesh
    soup = trimesh.util.concatenate([o.mesh for o in objects])
    normals, areas = soup.face_normals, soup.area_faces
    centroid_z = soup.triangles_center[:, 2]
    up = normals[:, 2] > UPWARD_NORMAL_Z
    if not up.any():
        raise SceneError(f"scene export '{path}' has no upward-facing faces: there is no floor to walk on")
    lowest = centroid_z[up].min()
    level = up & (np.abs(centroid_z - lowest) <= FLOOR_LEVEL_TOLERANCE)
    if areas[level].sum() < MIN_FLOOR_AREA:
        raise SceneError(f"scene export '{path}': the lowest level surface at z = {lowest:.2f} m covers only "
                         f"{areas[level].sum():.2f} m², too small for a floor (add a floor, or set the custom "
                         "property dimos_category = \"floor\" on it)")
    return soup.submesh([np.flatnonzero(level)], append=True)
