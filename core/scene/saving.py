"""Write a Scene as a binary glTF (.glb) that Blender and load_scene read back unchanged:
one named node per object, the floor as a node named "Floor", Y up as glTF requires."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import trimesh

from core.scene.model import Scene

# Z-up (Blender, the core) to Y-up (glTF): (x, y, z) -> (x, z, -y), the inverse of the
# conversion load_scene applies to glTF files.
_Z_UP_TO_Y_UP = np.array([[1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0],
                          [0.0, -1.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]])

# Plain colours per category, so the room reads at a glance in a viewer.
_COLOURS = {"chair": (176, 120, 70), "stool": (150, 100, 60), "armchair": (70, 110, 160),
            "sofa": (60, 120, 120), "bed": (200, 190, 170), "desk": (120, 90, 60),
            "table": (140, 100, 65), "wall": (225, 225, 220), "floor": (180, 170, 150)}


def save_scene_glb(scene: Scene, path, floor_name: str = "Floor") -> Path:
    """Save `scene` to `path` (.glb). Object names become node names (categories are
    recovered from names such as "Chair.001" by load_scene)."""
    path = Path(path)
    out = trimesh.Scene()
    items = [(o.name, o.mesh, o.category) for o in scene.objects]
    if not any(o.category == "floor" for o in scene.objects):
        items.append((floor_name, scene.floor, "floor"))
    for name, mesh, category in items:
        mesh = trimesh.Trimesh(vertices=np.asarray(mesh.vertices, dtype=np.float64),
                               faces=np.asarray(mesh.faces), process=False)
        mesh.apply_transform(_Z_UP_TO_Y_UP)
        colour = _COLOURS.get(category, (160, 160, 160))
        # One material per object (no per-vertex colours): small file, editable in Blender.
        material = trimesh.visual.material.PBRMaterial(
            name=category, baseColorFactor=(*colour, 255), metallicFactor=0.0,
            roughnessFactor=0.8)
        mesh.visual = trimesh.visual.TextureVisuals(material=material)
        out.add_geometry(mesh, node_name=name, geom_name=name)
    path.parent.mkdir(parents=True, exist_ok=True)
    out.export(path, file_type="glb")
    return path
