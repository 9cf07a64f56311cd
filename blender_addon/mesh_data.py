"""Triangles of an object as the user sees it: modifiers applied (evaluated depsgraph),
in world space, as numpy arrays."""
import numpy as np


def evaluated_world_mesh(obj, depsgraph):
    """(vertices (N, 3) float64 world, triangles (M, 3) int32) of the evaluated object."""
    evaluated = obj.evaluated_get(depsgraph)
    mesh = evaluated.to_mesh()
    try:
        mesh.calc_loop_triangles()
        vertices = np.empty(len(mesh.vertices) * 3, dtype=np.float64)
        mesh.vertices.foreach_get("co", vertices)
        vertices = vertices.reshape(-1, 3)
        triangles = np.empty(len(mesh.loop_triangles) * 3, dtype=np.int32)
        mesh.loop_triangles.foreach_get("vertices", triangles)
        triangles = triangles.reshape(-1, 3)
        matrix = np.array(evaluated.matrix_world, dtype=np.float64)
    finally:
        evaluated.to_mesh_clear()
    world = vertices @ matrix[:3, :3].T + matrix[:3, 3]
    if np.linalg.det(matrix[:3, :3]) < 0:
        # A mirrored object (negative scale) turns its faces inside out; keep normals outward.
        triangles = triangles[:, ::-1].copy()
    return world, triangles
