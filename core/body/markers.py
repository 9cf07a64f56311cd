"""Body surface points: 67 named markers laid out like the SSM2 mocap marker set the DIMOS paper
uses (head, back, chest, pelvis, shoulders, arms, hands, thighs, knees, shins, ankles, heels,
toes), and a denser, evenly spread set of skin points for penetration measures.

Rule that places each marker (reproducible on any mesh with the body's skin): start at a point
on the rest skeleton (a joint, or a point part-way along a bone), cast a ray in a direction
given in the body frame (x the body's left, y up, z forward), and take the outermost point where
the ray crosses the skin that belongs to the marker's body part (triangles whose vertices are
mostly driven by the listed joints). The marker is that point in barycentric coordinates of its
triangle, so it moves with the skin (linear blend skinning of three vertices). Right-side markers
are the mirror images of the left-side definitions. Markers are placed on the average body
(betas 0); the same barycentric points are used for every body shape.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from core.body.forward_kinematics import skin_vertices
from core.body.model import BodyModel

# name, (joint a, joint b, fraction from a to b), direction (x left, y up, z forward),
# extra joints whose skin counts as the body part, offset of the ray's start (body frame, m)
_LEFT_AND_CENTRE = [
    # head
    ("ARIEL", ("head", "head", 0.0), (0, 1, 0), ("neck",), (0, 0.05, 0)),
    ("LFHD", ("head", "head", 0.0), (0.45, 0.3, 1), ("neck",), (0, 0.08, 0)),
    ("LBHD", ("head", "head", 0.0), (0.45, 0.3, -1), ("neck",), (0, 0.08, 0)),
    # back and chest
    ("C7", ("neck", "neck", 0.0), (0, 0.2, -1), ("spine3", "head"), (0, 0, 0)),
    ("T10", ("spine2", "spine2", 0.0), (0, 0, -1), ("spine3", "spine1"), (0, 0, 0)),
    ("CLAV", ("spine3", "neck", 0.7), (0, 0, 1), ("neck", "spine2"), (0, 0, 0)),
    ("STRN", ("spine3", "spine3", 0.0), (0, 0, 1), ("spine2",), (0, 0, 0)),
    ("NAVE", ("spine1", "spine1", 0.0), (0, 0, 1), ("pelvis", "spine2"), (0, 0, 0)),
    ("LBAK", ("spine3", "left_shoulder", 0.4), (0, 0, -1), ("spine2", "left_collar"), (0, -0.05, 0)),
    # pelvis
    ("SACR", ("pelvis", "pelvis", 0.0), (0, 0, -1), ("spine1",), (0, 0, 0)),
    ("LASI", ("pelvis", "left_hip", 0.9), (0.3, 0, 1), ("spine1",), (0, 0.08, 0)),
    ("LPSI", ("pelvis", "left_hip", 0.5), (0.15, 0, -1), ("spine1",), (0, 0.06, 0)),
    ("LHIP", ("left_hip", "left_hip", 0.0), (1, 0, 0), ("pelvis",), (0, 0, 0)),
    # shoulders and arms (T-pose: the left arm lies along +x, palm down, thumb forward)
    ("LSHO", ("left_shoulder", "left_shoulder", 0.0), (0, 1, 0), ("left_collar",), (0, 0, 0)),
    ("LFSH", ("left_shoulder", "left_shoulder", 0.0), (0, 0, 1), ("left_collar",), (0, 0, 0)),
    ("LBSH", ("left_shoulder", "left_shoulder", 0.0), (0, 0, -1), ("left_collar",), (0, 0, 0)),
    ("LUPA", ("left_shoulder", "left_elbow", 0.5), (0, 0, -1), (), (0, 0, 0)),
    ("LELB", ("left_elbow", "left_elbow", 0.0), (0, 0, -1), ("left_shoulder",), (0, 0, 0)),
    ("LELBIN", ("left_elbow", "left_elbow", 0.0), (0, 0, 1), ("left_shoulder",), (0, 0, 0)),
    ("LFRM", ("left_elbow", "left_wrist", 0.5), (0, 1, 0), (), (0, 0, 0)),
    ("LWRA", ("left_wrist", "left_wrist", 0.0), (0, 0, 1), ("left_elbow",), (0, 0, 0)),
    ("LWRB", ("left_wrist", "left_wrist", 0.0), (0, 0, -1), ("left_elbow",), (0, 0, 0)),
    ("LHND", ("left_wrist", "left_middle1", 0.6), (0, 1, 0), ("left_index1", "left_ring1"), (0, 0, 0)),
    ("LFIN", ("left_middle1", "left_middle2", 0.5), (0, 1, 0), ("left_middle2",), (0, 0, 0)),
    ("LTHM", ("left_thumb2", "left_thumb3", 0.5), (0, 0, 1), ("left_thumb3", "left_thumb1"), (0, 0, 0)),
    # legs
    ("LTHI", ("left_hip", "left_knee", 0.5), (1, 0, 0), (), (0, 0, 0)),
    ("LTHF", ("left_hip", "left_knee", 0.5), (0, 0, 1), (), (0, 0, 0)),
    ("LTHB", ("left_hip", "left_knee", 0.5), (0, 0, -1), (), (0, 0, 0)),
    ("LKNE", ("left_knee", "left_knee", 0.0), (1, 0, 0), ("left_hip",), (0, 0, 0)),
    ("LKNI", ("left_knee", "left_knee", 0.0), (-1, 0, 0), ("left_hip",), (0, 0, 0)),
    ("LSHN", ("left_knee", "left_ankle", 0.5), (0, 0, 1), (), (0, 0, 0)),
    ("LCLF", ("left_knee", "left_ankle", 0.35), (0, 0, -1), (), (0, 0, 0)),
    ("LANK", ("left_ankle", "left_ankle", 0.0), (1, 0, 0), ("left_knee",), (0, 0, 0)),
    ("LMED", ("left_ankle", "left_ankle", 0.0), (-1, 0, 0), ("left_knee",), (0, 0, 0)),
    ("LHEE", ("left_ankle", "left_ankle", 0.0), (0, -0.3, -1), ("left_knee",), (0, -0.04, 0)),
    ("LTOE", ("left_foot", "left_foot", 0.0), (0, 0.3, 1), ("left_ankle",), (0, 0, 0)),
    ("LMT5", ("left_ankle", "left_foot", 0.85), (1, 0, 0), ("left_foot",), (0, -0.02, 0)),
]


def _mirror_definition(item):
    name, (a, b, t), direction, extra, offset = item
    swap = lambda joint: joint.replace("left_", "right_")  # noqa: E731
    return ("R" + name[1:], (swap(a), swap(b), t), (-direction[0], direction[1], direction[2]),
            tuple(swap(j) for j in extra), (-offset[0], offset[1], offset[2]))


MARKER_DEFINITIONS = tuple(
    [d for d in _LEFT_AND_CENTRE if d[0][0] != "L"]
    + [d for d in _LEFT_AND_CENTRE if d[0][0] == "L"]
    + [_mirror_definition(d) for d in _LEFT_AND_CENTRE if d[0][0] == "L"]
)
MARKER_NAMES = tuple(d[0] for d in MARKER_DEFINITIONS)
DENSE_POINT_COUNT = 600


@dataclass(frozen=True)
class SurfacePoints:
    """Points on the skin: point i = sum_k barycentric[i, k] * vertex[vertex_ids[i, k]]."""
    names: tuple[str, ...]
    vertex_ids: np.ndarray     # (M, 3) int64
    barycentric: np.ndarray    # (M, 3) float64, rows sum to 1

    def __len__(self):
        return len(self.names)

    def from_vertices(self, vertices):
        """(..., V, 3) vertices (numpy or torch) -> (..., M, 3) points."""
        unique, inverse = np.unique(self.vertex_ids, return_inverse=True)
        return self._combine(vertices[..., unique, :], inverse.reshape(self.vertex_ids.shape))

    def _combine(self, picked, local_ids):
        weights = self.barycentric
        if type(picked).__module__.startswith("torch"):
            import torch
            weights = torch.as_tensor(weights, dtype=picked.dtype, device=picked.device)
            local_ids = torch.as_tensor(local_ids, device=picked.device)
        gathered = picked[..., local_ids.reshape(-1), :].reshape(*picked.shape[:-2], *self.vertex_ids.shape, 3)
        return (gathered * weights[..., None]).sum(-2)


def _dominant_joints(body: BodyModel) -> np.ndarray:
    return body.skin_joints[np.arange(body.num_vertices), np.argmax(body.skin_weights, axis=1)]


def _symmetric_joints(body: BodyModel, joints: np.ndarray) -> np.ndarray:
    """SMPL-X's rest skeleton is left/right asymmetric by up to ~1 cm while the meshes are
    (nearly) symmetric: cast the rays from the symmetrised skeleton so that left and right
    markers are mirror images."""
    from core.body import skeleton
    mirror = [body.joint_index(skeleton.JOINT_NAMES[skeleton.MIRROR_PERMUTATION[s]]) for s in body.smplx_indices]
    return 0.5 * (joints + joints[mirror] * np.array([-1.0, 1.0, 1.0]))


def _ray_hits(origin, direction, triangles):
    """Distances along the ray and barycentric coordinates of every triangle it crosses."""
    v0, e1, e2 = triangles[:, 0], triangles[:, 1] - triangles[:, 0], triangles[:, 2] - triangles[:, 0]
    p = np.cross(direction, e2)
    det = np.einsum("ij,ij->i", e1, p)
    ok = np.abs(det) > 1e-12
    inv = np.where(ok, 1.0 / np.where(ok, det, 1.0), 0.0)
    s = origin - v0
    u = np.einsum("ij,ij->i", s, p) * inv
    q = np.cross(s, e1)
    v = (q @ direction) * inv
    t = np.einsum("ij,ij->i", e2, q) * inv
    hit = ok & (u >= 0) & (v >= 0) & (u + v <= 1) & (t > 0)
    return np.flatnonzero(hit), t[hit], np.stack([1 - u - v, u, v], 1)[hit]


@lru_cache(maxsize=4)
def marker_set(body: BodyModel) -> SurfacePoints:
    """The 67 markers of MARKER_DEFINITIONS placed on this body's mesh (cached per body)."""
    rest_vertices = body.rest_vertices(np.zeros(10))
    rest_joints = _symmetric_joints(body, body.rest_joints(np.zeros(10)))
    dominant = _dominant_joints(body)
    faces = body.faces
    ids, bary = [], []
    for name, (a, b, t), direction, extra, offset in MARKER_DEFINITIONS:
        ja, jb = body.joint_index(a), body.joint_index(b)
        origin = (1 - t) * rest_joints[ja] + t * rest_joints[jb] + np.asarray(offset, dtype=np.float64)
        direction = np.asarray(direction, dtype=np.float64)
        direction = direction / np.linalg.norm(direction)
        part = {ja, jb} | {body.joint_index(j) for j in extra}
        in_part = np.isin(dominant[faces], list(part)).sum(1) >= 2
        candidates = np.flatnonzero(in_part)
        hit, distance, coords = _ray_hits(origin, direction, rest_vertices[faces[candidates]])
        if len(hit):
            best = np.argmax(distance)  # the outermost crossing: the skin, not an inner part
            ids.append(faces[candidates[hit[best]]])
            bary.append(coords[best])
        else:
            # the ray slips between parts: take the part's vertex farthest along the ray
            # among those within 5 cm of it
            verts = np.unique(faces[candidates])
            rel = rest_vertices[verts] - origin
            along = rel @ direction
            off_ray = np.linalg.norm(rel - along[:, None] * direction, axis=1)
            score = np.where(off_ray < 0.05, along, -np.inf)
            if not np.isfinite(score.max()):
                raise ValueError(f"marker {name}: no skin of {sorted(part)} near its ray on {body.source}")
            vertex = verts[np.argmax(score)]
            ids.append(np.array([vertex, vertex, vertex]))
            bary.append(np.array([1.0, 0.0, 0.0]))
    return SurfacePoints(MARKER_NAMES, np.array(ids, dtype=np.int64), np.array(bary))


@lru_cache(maxsize=4)
def dense_surface_points(body: BodyModel, count: int = DENSE_POINT_COUNT) -> SurfacePoints:
    """`count` skin vertices spread evenly by farthest-point sampling on the average rest body,
    starting from the top of the head (deterministic)."""
    vertices = body.rest_vertices(np.zeros(10))
    count = min(count, len(vertices))
    chosen = np.empty(count, dtype=np.int64)
    chosen[0] = int(np.argmax(vertices[:, 1]))
    distance = np.linalg.norm(vertices - vertices[chosen[0]], axis=1)
    for i in range(1, count):
        chosen[i] = int(np.argmax(distance))
        distance = np.minimum(distance, np.linalg.norm(vertices - vertices[chosen[i]], axis=1))
    ids = np.repeat(chosen[:, None], 3, axis=1)
    bary = np.tile([1.0, 0.0, 0.0], (count, 1))
    return SurfacePoints(tuple(f"p{i}" for i in range(count)), ids, bary)


def surface_point_positions(body: BodyModel, points: SurfacePoints, root_orient, pose_body, trans,
                            betas=None, pose_hand=None):
    """World positions (B, M, 3) of surface points, skinning only the vertices they use.
    numpy or torch (differentiable in the pose), one body shape per call."""
    unique, inverse = np.unique(points.vertex_ids, return_inverse=True)
    moved = skin_vertices(body, root_orient, pose_body, trans, betas, pose_hand, vertex_ids=unique)
    return points._combine(moved, inverse.reshape(points.vertex_ids.shape))


def marker_positions(body: BodyModel, root_orient, pose_body, trans, betas=None, pose_hand=None):
    """World positions (B, 67, 3) of the markers (order MARKER_NAMES)."""
    return surface_point_positions(body, marker_set(body), root_orient, pose_body, trans, betas, pose_hand)
