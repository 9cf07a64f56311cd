"""Analytic shapes and small furniture-like meshes shared by the SDF tests."""
import numpy as np
import trimesh


def box_sdf(points, centre, size):
    """Exact signed distance of an axis-aligned box."""
    q = np.abs(np.asarray(points) - centre) - np.asarray(size) / 2
    outside = np.linalg.norm(np.maximum(q, 0), axis=-1)
    inside = np.minimum(q.max(axis=-1), 0)
    return outside + inside


def sphere_sdf(points, centre, radius):
    return np.linalg.norm(np.asarray(points) - centre, axis=-1) - radius


def box_chair():
    """A chair from overlapping boxes standing on the floor: seat, back, four legs."""
    parts = [trimesh.creation.box((0.45, 0.45, 0.05), trimesh.transformations.translation_matrix((0, 0, 0.455))),
             trimesh.creation.box((0.45, 0.05, 0.45), trimesh.transformations.translation_matrix((0, -0.2, 0.7)))]
    for x in (-0.2, 0.2):
        for y in (-0.2, 0.2):
            parts.append(trimesh.creation.box((0.04, 0.04, 0.46), trimesh.transformations.translation_matrix((x, y, 0.23))))
    return trimesh.util.concatenate(parts)


def open_box():
    """A unit-ish box with its top removed: open, not watertight."""
    box = trimesh.creation.box((0.6, 0.4, 0.5), trimesh.transformations.translation_matrix((0, 0, 0.25)))
    keep = box.face_normals[:, 2] < 0.5
    return trimesh.Trimesh(box.vertices, box.faces[keep], process=False)


def holed_sphere(seed=0):
    """An icosphere with a tenth of its triangles removed at random: holes everywhere."""
    sphere = trimesh.creation.icosphere(subdivisions=3, radius=0.3)
    sphere.apply_translation((0, 0, 0.5))
    keep = np.random.default_rng(seed).random(len(sphere.faces)) > 0.1
    return trimesh.Trimesh(sphere.vertices, sphere.faces[keep], process=False)


def non_manifold_boxes():
    """Two interpenetrating boxes plus a fin sharing one edge with three faces."""
    a = trimesh.creation.box((0.5, 0.5, 0.3), trimesh.transformations.translation_matrix((0, 0, 0.3)))
    b = trimesh.creation.box((0.3, 0.3, 0.6), trimesh.transformations.translation_matrix((0.1, 0.1, 0.45)))
    fin = trimesh.Trimesh([[0.25, 0.25, 0.15], [0.25, 0.25, 0.45], [0.6, 0.6, 0.3]], [[0, 1, 2]], process=False)
    return trimesh.util.concatenate([a, b, fin])
