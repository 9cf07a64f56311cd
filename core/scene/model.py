"""The scene as every other part of the core sees it: named objects, each a triangle mesh in
world coordinates (Z up, metres, floor at z = 0), with what is known about its use."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Optional

import numpy as np
import trimesh

# Categories the rest of the core understands; "other" is anything not recognised.
CATEGORIES = ("chair", "stool", "armchair", "sofa", "bed", "desk", "table", "wall", "floor", "other")


@dataclass
class Surface:
    """A usable horizontal surface of an object: a seat top, a mattress top, a table top.

    `polygon` is its outline in world XY (N, 2), `height` its z in metres, `kind` one of
    "seat", "mattress", "table". `front` (unit 2D vector) is the side a person approaches from.
    """
    kind: str
    polygon: np.ndarray
    height: float
    front: Optional[np.ndarray] = None


@dataclass
class SceneObject:
    name: str
    mesh: trimesh.Trimesh
    category: str = "other"
    surfaces: list[Surface] = field(default_factory=list)
    front: Optional[np.ndarray] = None  # unit 2D vector in world XY, for furniture with a front

    def surfaces_of(self, kind: str) -> list[Surface]:
        return [s for s in self.surfaces if s.kind == kind]


@dataclass
class Scene:
    """A room: its objects (furniture, walls) and the floor extent.

    `floor` is the walkable ground as a mesh at z = 0 (a generated room makes one; a loaded
    scene gets one from its lowest large horizontal faces or from its bounds).
    """
    objects: list[SceneObject]
    floor: trimesh.Trimesh
    name: str = "scene"
    # Where the scene came from (file, up axis, scale; or the generator's seed and sizes).
    metadata: dict = field(default_factory=dict)

    def object(self, name: str) -> SceneObject:
        for obj in self.objects:
            if obj.name == name:
                return obj
        from core.errors import InputError
        known = ", ".join(o.name for o in self.objects) or "none"
        raise InputError(f"scene '{self.name}' has no object named '{name}' (objects: {known})")

    @property
    def bounds(self) -> np.ndarray:
        meshes = [self.floor] + [o.mesh for o in self.objects]
        return np.array([np.min([m.bounds[0] for m in meshes], axis=0),
                         np.max([m.bounds[1] for m in meshes], axis=0)])

    def obstacle_mesh(self) -> trimesh.Trimesh:
        """All objects merged (floor excluded): what the navmesh and collision checks see."""
        meshes = [o.mesh for o in self.objects if o.category != "floor"]
        return trimesh.util.concatenate(meshes) if meshes else trimesh.Trimesh()
