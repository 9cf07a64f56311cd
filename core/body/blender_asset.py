"""The body asset for Blender: skeleton, mesh and skin in one small .npz, and the conversion of a
Motion into per-bone rotations for baking. Reading and converting need numpy only (Blender's
Python); writing needs the body model (core runtime).

ASSET FRAME
-----------
Blender's world: Z up, metres. The character stands at the origin in its rest pose (SMPL-X's
T-pose), upright, FACING +Y (its left hand towards -x), pelvis above the origin (x = y = 0) and
the lowest rest vertex (the soles) at z = 0. A body-frame point x (core.body.forward_kinematics)
sits in the asset at
    a = C @ x + d,    C = UPRIGHT_FACING_Y = [[-1, 0, 0], [0, 0, 1], [0, 1, 0]],
with d = frame_offset stored in the file. Every joint's rest frame is aligned with these asset
axes (no rest rotation): the armature object goes at the world origin, unrotated.

FROM SMPL-X PARAMETERS TO BONE ROTATIONS
----------------------------------------
FK gives, per joint j, the world rotation G_j (G_pelvis = R(root_orient)) and position p_j.
Skinning in the asset frame moves a rest point a bound to joint j to
    D_j (a - A_j) + p_j,   with D_j = G_j @ C^T and A_j the asset rest joint.
motion_to_asset_pose() returns, per frame,
    R_pelvis = D_pelvis = R(root_orient) @ C^T                  (rotation of the whole body)
    R_j      = D_parent^T D_j = C @ L_j @ C^T   (j > 0)         (SMPL-X local rotation L_j in asset axes)
    pelvis_offset = p_pelvis - A_pelvis = trans + J_pelvis - A_pelvis
so that chaining R along the hierarchy reproduces FK exactly (asset_forward_kinematics):
    D_j = D_parent R_j,   P_pelvis = A_pelvis + pelvis_offset,   P_j = P_parent + D_parent (A_j - A_parent).
A Blender pose bone whose rest (armature space) rotation is B_j takes the key
B_j^T R_j B_j (rotation_quaternion), and the root bone's location key is B_root^T pelvis_offset
(bone_pose_keys()); with B_j = identity the keys are R_j themselves.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from core.body import rotations as rot
from core.body import skeleton
from core.body.model_npz import key_error, read_model_npz
from core.errors import InputError

FORMAT_VERSION = 1
UPRIGHT_FACING_Y = np.array([[-1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 1.0, 0.0]])
SKIN_INFLUENCES = 4


@dataclass(frozen=True)
class BodyAsset:
    joint_names: tuple[str, ...]
    parents: np.ndarray            # (J,) int64, -1 for the pelvis; parents precede children
    rest_joints: np.ndarray        # (J, 3) asset frame
    vertices: np.ndarray           # (V, 3) rest mesh, asset frame
    faces: np.ndarray              # (F, 3) int64
    skin_joints: np.ndarray        # (V, 4) int64 joint indices
    skin_weights: np.ndarray       # (V, 4) float, rows sum to 1
    betas: np.ndarray              # (10,)
    gender: str
    frame_rotation: np.ndarray     # C (3, 3)
    frame_offset: np.ndarray       # d (3,)
    relaxed_hand_pose: np.ndarray  # (30, 3) absolute hand pose used when a motion has none
    source: str

    @property
    def rest_pelvis_body_frame(self) -> np.ndarray:
        """J_pelvis(betas) in the SMPL-X body frame (what SMPL-X's trans is relative to)."""
        return self.frame_rotation.T @ (self.rest_joints[0] - self.frame_offset)


# ---------------------------------------------------------------------- writing (core runtime)


def export_body_asset(betas, path, model_path=None, gender: str = "neutral") -> Path:
    """Write the body asset for one body shape (betas (10,)); model_path: an SMPL-X file or None
    for the mannequin. Returns the path written (a .npz of about 1 MB)."""
    from core.body.model import BodyModel, check_betas

    betas = check_betas(betas)
    if betas.ndim != 1:
        raise ValueError("export_body_asset takes one body shape: betas (10,)")
    body = BodyModel.load(model_path)
    vertices_body = body.rest_vertices(betas)
    joints_body = body.rest_joints(betas)
    vertices = vertices_body @ UPRIGHT_FACING_Y.T
    joints = joints_body @ UPRIGHT_FACING_Y.T
    offset = np.array([-joints[0, 0], -joints[0, 1], -vertices[:, 2].min()])
    skin_joints, skin_weights = _top_influences(body.dense_skin_weights(), SKIN_INFLUENCES)
    count = body.num_joints
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "wb") as handle:
        np.savez_compressed(
            handle,
            format_version=np.array(FORMAT_VERSION),
            joint_names=np.array(body.joint_names),
            parents=body.parents.astype(np.int16),
            rest_joints=(joints + offset).astype(np.float32),
            vertices=(vertices + offset).astype(np.float32),
            faces=body.faces.astype(np.uint16 if len(vertices) < 2 ** 16 else np.uint32),
            skin_joints=skin_joints.astype(np.uint8 if count < 256 else np.uint16),
            skin_weights=skin_weights.astype(np.float32),
            betas=betas.astype(np.float32),
            gender=np.array(gender),
            frame_rotation=UPRIGHT_FACING_Y,
            frame_offset=offset,
            relaxed_hand_pose=body.relaxed_hand_pose.astype(np.float32),
            source=np.array(body.source),
        )
    return path


def _top_influences(dense: np.ndarray, k: int) -> tuple[np.ndarray, np.ndarray]:
    """The k strongest joints per vertex, renormalised (Blender's Armature modifier sums the
    vertex groups; more than 4 would also be dropped by most game exporters)."""
    order = np.argsort(-dense, axis=1, kind="stable")[:, :k]
    weights = np.take_along_axis(dense, order, axis=1)
    weights = weights / weights.sum(1, keepdims=True)
    return order, weights


# ---------------------------------------------------------------------- reading (numpy only)

_REQUIRED = ("joint_names", "parents", "rest_joints", "vertices", "faces", "skin_joints", "skin_weights",
             "betas", "frame_rotation", "frame_offset")


def load_body_asset(path) -> BodyAsset:
    """Read and check a body asset; ModelFileError names the file and the bad key."""
    path = Path(path)
    data = read_model_npz(path, "body asset", _REQUIRED)

    def fail(key, why):
        raise key_error("body asset", path, key, why)

    version = int(data.get("format_version", 1))
    if version > FORMAT_VERSION:
        fail("format_version", f"is {version}; this version reads up to {FORMAT_VERSION}")
    names = tuple(str(n) for n in np.asarray(data["joint_names"]).reshape(-1))
    count = len(names)
    parents = np.asarray(data["parents"]).astype(np.int64)
    if parents.shape != (count,) or parents[0] != -1 or np.any(parents[1:] < 0) or np.any(parents[1:] >= np.arange(1, count)):
        fail("parents", f"must be ({count},), -1 first, each parent before its child")
    arrays = {}
    for key, shape in (("rest_joints", (count, 3)), ("vertices", (None, 3)), ("faces", (None, 3)),
                       ("skin_joints", (None, SKIN_INFLUENCES)), ("skin_weights", (None, SKIN_INFLUENCES)),
                       ("betas", (None,)), ("frame_rotation", (3, 3)), ("frame_offset", (3,))):
        value = np.asarray(data[key])
        if value.ndim != len(shape) or any(s is not None and s != v for s, v in zip(shape, value.shape)):
            fail(key, f"must have shape {tuple('N' if s is None else s for s in shape)}, got {value.shape}")
        if value.dtype.kind not in "fiu":
            fail(key, f"must be numeric, got dtype {value.dtype}")
        arrays[key] = value
    n_verts = len(arrays["vertices"])
    if len(arrays["skin_joints"]) != n_verts or len(arrays["skin_weights"]) != n_verts:
        fail("skin_joints", f"and 'skin_weights' must have one row per vertex ({n_verts})")
    faces = arrays["faces"].astype(np.int64)
    if faces.size and (faces.min() < 0 or faces.max() >= n_verts):
        fail("faces", f"index vertices outside 0..{n_verts - 1}")
    skin_joints = arrays["skin_joints"].astype(np.int64)
    if skin_joints.size and (skin_joints.min() < 0 or skin_joints.max() >= count):
        fail("skin_joints", f"index joints outside 0..{count - 1}")
    unknown = [n for n in names if n not in skeleton.JOINT_INDEX]
    if unknown:
        fail("joint_names", f"has names that are not SMPL-X joints: {unknown[:3]}")
    hands = np.asarray(data.get("relaxed_hand_pose", np.zeros((30, 3))), dtype=np.float64).reshape(30, 3)
    return BodyAsset(
        joint_names=names, parents=parents, rest_joints=arrays["rest_joints"].astype(np.float64),
        vertices=arrays["vertices"].astype(np.float64), faces=faces, skin_joints=skin_joints,
        skin_weights=arrays["skin_weights"].astype(np.float64), betas=arrays["betas"].astype(np.float64),
        gender=str(data.get("gender", "neutral")), frame_rotation=arrays["frame_rotation"].astype(np.float64),
        frame_offset=arrays["frame_offset"].astype(np.float64), relaxed_hand_pose=hands,
        source=str(data.get("source", "")),
    )


# ---------------------------------------------------------------------- motion -> bone keys (numpy only)


def motion_to_asset_pose(motion, asset: BodyAsset, hands: str = "relaxed", betas_tolerance: float = 1e-4):
    """Per-frame joint rotations in the asset frame and the pelvis offset (see module docstring).

    motion: a core.body.motion_io.Motion. hands: where the motion has no pose_hand, 'relaxed'
    (the asset's relaxed hand) or 'flat'. Returns (rotations (T, J, 3, 3), pelvis_offset (T, 3)),
    joints in asset.joint_names order. The motion's betas must be the asset's: the skeleton
    (and so SMPL-X's trans) depends on them.
    """
    own = np.zeros(10)
    own[:min(10, len(motion.betas))] = motion.betas[:10]
    asset_betas = np.zeros(10)
    asset_betas[:min(10, len(asset.betas))] = asset.betas[:10]
    if np.abs(own - asset_betas).max() > betas_tolerance:
        raise InputError(f"motion betas {np.round(own, 3).tolist()} differ from the body asset's "
                         f"{np.round(asset_betas, 3).tolist()}: export an asset for this body shape")
    if hands not in ("relaxed", "flat"):
        raise ValueError(f"hands must be 'relaxed' or 'flat', got {hands!r}")
    frames = motion.num_frames
    if motion.pose_hand is not None:
        hand_pose = motion.pose_hand.reshape(frames, 30, 3)
    elif hands == "relaxed":
        hand_pose = np.broadcast_to(asset.relaxed_hand_pose, (frames, 30, 3))
    else:
        hand_pose = np.zeros((frames, 30, 3))
    full = np.zeros((frames, skeleton.NUM_JOINTS, 3))
    full[:, 1:22] = motion.pose_body.reshape(frames, 21, 3)
    if motion.pose_jaw is not None:
        full[:, 22] = motion.pose_jaw
    if motion.pose_eye is not None:
        full[:, 23:25] = motion.pose_eye.reshape(frames, 2, 3)
    full[:, 25:] = hand_pose
    local = rot.axis_angle_to_matrix(full[:, skeleton.joint_indices(asset.joint_names)])  # (T, J, 3, 3)
    c = asset.frame_rotation
    rotations = c @ local @ c.T
    rotations[:, 0] = rot.axis_angle_to_matrix(motion.root_orient) @ c.T
    pelvis_world = motion.trans + asset.rest_pelvis_body_frame
    return rotations, pelvis_world - asset.rest_joints[0]


def asset_forward_kinematics(asset: BodyAsset, rotations: np.ndarray, pelvis_offset: np.ndarray):
    """World joint positions (T, J, 3) and world rotations D_j (T, J, 3, 3) from the asset-frame
    joint rotations; what a Blender armature built from the asset shows."""
    frames, count = rotations.shape[0], rotations.shape[1]
    world = np.empty_like(rotations)
    positions = np.empty((frames, count, 3))
    world[:, 0] = rotations[:, 0]
    positions[:, 0] = asset.rest_joints[0] + pelvis_offset
    for j in range(1, count):
        p = asset.parents[j]
        world[:, j] = world[:, p] @ rotations[:, j]
        positions[:, j] = positions[:, p] + world[:, p] @ (asset.rest_joints[j] - asset.rest_joints[p])
    return positions, world


def bone_pose_keys(rotations: np.ndarray, pelvis_offset: np.ndarray, bone_rest_rotations: np.ndarray | None = None):
    """Blender pose-bone keys: rotation_quaternion (T, J, 4) (w, x, y, z), continuous in time,
    and the root bone's location (T, 3), for bones whose armature-space rest rotations are
    bone_rest_rotations (J, 3, 3) (None: identity)."""
    if bone_rest_rotations is None:
        basis, location = rotations, pelvis_offset
    else:
        b = np.asarray(bone_rest_rotations, dtype=np.float64)
        basis = np.swapaxes(b, -1, -2)[None] @ rotations @ b[None]
        location = pelvis_offset @ b[0]
    quats = rot.matrix_to_quaternion(basis)
    # q and -q are one rotation, but Blender interpolates components: keep neighbours on one side
    if len(quats) > 1:
        flips = np.cumprod(np.where(np.sum(quats[1:] * quats[:-1], axis=-1) < 0, -1.0, 1.0), axis=0)
        quats[1:] *= flips[..., None]
    return quats, location


def asset_skin_vertices(asset: BodyAsset, world_rotations: np.ndarray, positions: np.ndarray) -> np.ndarray:
    """Posed asset mesh (T, V, 3) by linear blend skinning with the top-4 weights, as Blender's
    Armature modifier computes it."""
    out = np.zeros((positions.shape[0], len(asset.vertices), 3))
    for k in range(asset.skin_joints.shape[1]):
        j = asset.skin_joints[:, k]
        rel = asset.vertices - asset.rest_joints[j]
        moved = np.einsum("tvab,vb->tva", world_rotations[:, j], rel) + positions[:, j]
        out += asset.skin_weights[:, k, None] * moved
    return out
