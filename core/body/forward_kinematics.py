"""Forward kinematics and skinning of the SMPL-X body, in torch (batched, differentiable) and numpy.

Pass numpy arrays and get numpy back; pass torch tensors and get tensors back (autograd flows
through root_orient, pose_body, trans, pose_hand and, for joints, betas).

FRAMES (everything else in the project relies on this paragraph)
----------------------------------------------------------------
- Body frame: SMPL-X's own. y up, x the body's LEFT, z the way the body FACES, metres. The rest
  pose is SMPL-X's T-pose; the rest pelvis J_pelvis(betas) is NOT at the origin (about
  (0.003, -0.35, 0.012) for betas 0) and the soles are near y = -1.30.
- World: Z up, metres, right-handed (as Blender). Floor at z = 0.
- Parameters are AMASS-style SMPL-X: root_orient (B, 3) axis-angle, pose_body (B, 63) = 21 joints
  x 3 (SMPL-X joints 1..21 in order), trans (B, 3), betas (10,) or (B, 10), optional pose_hand
  (B, 90) = left hand 15 x 3 then right hand 15 x 3 (absolute, zero = flat hand).
- root_orient rotates the body frame into the world, about the pelvis. Its matrix is the pelvis'
  global rotation: the world direction of body axis a is R_root @ a.
  Upright, facing world +y:  R_root = [[-1, 0, 0], [0, 0, 1], [0, 1, 0]]
      (body up +y -> world +z, body forward +z -> world +y, body left +x -> world -x),
      axis-angle (0, pi/sqrt 2, pi/sqrt 2) ~ (0, 2.2214, 2.2214). See upright_root_orient().
  Upright facing world -y (AMASS' usual standing pose) is (pi/2, 0, 0).
  Facing heading psi (counterclockwise about world z from +y): Rz(psi) @ R_root(facing +y).
- trans is SMPL-X's translation: the pelvis' world position is exactly
      pelvis_world = trans + J_pelvis(betas)
  with the rest pelvis J_pelvis added as it is, NOT rotated by root_orient (that is how SMPL-X
  and AMASS define it: the root rotates about the rest pelvis, then everything is translated).
  Any joint: p_j = trans + J_pelvis + G_parent(j) (J_j - J_parent(j)) + ...  (chained), i.e.
      p_j = G_parent(j) @ (J_j - J_parent(j)) + p_parent(j),   G_j = G_parent(j) @ L_j,
  with G_pelvis = R_root and L_j the local rotation of joint j from pose_body / pose_hand.
  Consequence: standing upright on the floor, trans_z = (J_pelvis_y - sole_y) - J_pelvis_z;
  use pelvis_to_trans() / trans_to_pelvis() instead of doing this by hand.
- Vertices (linear blend skinning): v = sum_j w_vj (G_j (v_rest - J_j) + p_j).
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np

from core.body import rotations as rot
from core.body import skeleton
from core.body.model import BodyModel, check_betas

Array = object  # numpy.ndarray or torch.Tensor

# the root_orient matrix of a body standing upright and facing world +y
UPRIGHT_FACING_Y = np.array([[-1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 1.0, 0.0]])


class Kinematics(NamedTuple):
    """World joint positions (B, J, 3) and global rotations (B, J, 3, 3), joints in SMPL-X order."""
    positions: Array
    rotations: Array
    joint_names: tuple[str, ...]


# ---------------------------------------------------------------------- frame helpers


def upright_root_orient(heading):
    """root_orient (..., 3) of a body standing upright with heading psi (radians, about world +z,
    0 = facing +y, pi/2 = facing -x). numpy."""
    heading = np.asarray(heading, dtype=np.float64)
    c, s = np.cos(heading), np.sin(heading)
    rz = np.zeros(heading.shape + (3, 3))
    rz[..., 0, 0], rz[..., 0, 1], rz[..., 1, 0], rz[..., 1, 1], rz[..., 2, 2] = c, -s, s, c, 1.0
    return rot.matrix_to_axis_angle(rz @ UPRIGHT_FACING_Y)


def facing_heading(root_orient):
    """Heading psi (radians) of the body's forward axis projected on the floor (inverse of
    upright_root_orient for upright bodies). numpy or torch, (..., 3) -> (...)."""
    forward = rot.axis_angle_to_matrix(root_orient)[..., :, 2]  # body +z in the world
    if rot._is_torch(forward):
        import torch
        return torch.atan2(-forward[..., 0], forward[..., 1])
    return np.arctan2(-forward[..., 0], forward[..., 1])


def trans_to_pelvis(body: BodyModel, trans, betas=None):
    """World pelvis position from SMPL-X trans: trans + J_pelvis(betas)."""
    return trans + _cast_like(body.rest_joints(betas)[..., 0, :], trans)


def pelvis_to_trans(body: BodyModel, pelvis_world, betas=None):
    """SMPL-X trans that puts the pelvis at pelvis_world."""
    return pelvis_world - _cast_like(body.rest_joints(betas)[..., 0, :], pelvis_world)


def mirror_parameters(body: BodyModel, root_orient, pose_body, trans, betas=None, pose_hand=None):
    """Left/right mirror of a motion about the world plane x = 0 (numpy).

    Returns (root_orient, pose_body, trans, pose_hand); mirroring twice gives the input back.
    The pelvis path is mirrored exactly; the rest of the body is the mirror up to SMPL-X's own
    small left/right asymmetry of the rest skeleton.
    """
    root_orient, pose_body, trans = (np.asarray(x, dtype=np.float64) for x in (root_orient, pose_body, trans))
    # world mirror M and body mirror M are both diag(-1, 1, 1): M R M keeps x and negates y, z
    # of the rotation vector, the same rule as for local joint rotations
    root = root_orient * np.array([1.0, -1.0, -1.0])
    body_pose = skeleton.mirror_joint_rotations(pose_body.reshape(*pose_body.shape[:-1], 21, 3))
    pelvis = trans_to_pelvis(body, trans, betas) * np.array([-1.0, 1.0, 1.0])
    hands = None
    if pose_hand is not None:
        hand = np.asarray(pose_hand, dtype=np.float64).reshape(*pose_body.shape[:-1], 2, 15, 3)
        hands = skeleton.mirror_joint_rotations(hand[..., ::-1, :, :].reshape(*hand.shape[:-3], 30, 3),
                                                np.arange(30)).reshape(*hand.shape[:-3], 90)
    return root, body_pose.reshape(pose_body.shape), pelvis_to_trans(body, pelvis, betas), hands


# ---------------------------------------------------------------------- forward kinematics


def forward_kinematics(body: BodyModel, root_orient, pose_body, trans, betas=None, pose_hand=None,
                       joints: str = "body") -> Kinematics:
    """World joint positions and global rotations.

    joints="body": the 22 body joints; joints="all": every joint of the body model (52 for the
    mannequin, 55 for an SMPL-X file), hands from pose_hand (zero = flat) and jaw/eyes at rest.
    Inputs (B, ...) as in the module docstring; unbatched (3,), (63,), (3,) gives unbatched output.
    """
    pos, glob, _, names = _forward(body, root_orient, pose_body, trans, betas, pose_hand, joints)
    return Kinematics(pos, glob, names)


def _forward(body, root_orient, pose_body, trans, betas, pose_hand, joints):
    if joints not in ("body", "all"):
        raise ValueError(f"joints must be 'body' or 'all', got {joints!r}")
    is_torch = rot._is_torch(root_orient)
    unbatched = len(root_orient.shape) == 1
    if unbatched:
        root_orient, pose_body, trans = root_orient[None], pose_body[None], trans[None]
        pose_hand = None if pose_hand is None else pose_hand[None]
    batch = root_orient.shape[0]
    _check(root_orient, (batch, 3), "root_orient")
    _check(pose_body, (batch, 63), "pose_body")
    _check(trans, (batch, 3), "trans")
    if pose_hand is not None:
        _check(pose_hand, (batch, 90), "pose_hand")
    ops = _Ops(root_orient)

    count = skeleton.NUM_BODY_JOINTS if joints == "body" else body.num_joints
    parents = body.parents[:count].tolist()
    local_aa = ops.cat([root_orient[:, None, :], pose_body.reshape(batch, 21, 3)], 1)
    if joints == "all":
        hands = ops.zeros_like(root_orient, (batch, 30, 3)) if pose_hand is None else pose_hand.reshape(batch, 30, 3)
        full = ops.cat([local_aa, ops.zeros_like(root_orient, (batch, 3, 3)), hands], 1)  # 55 SMPL-X joints
        local_aa = full[:, ops.index(body.smplx_indices, root_orient)] if count != 55 else full
    local = rot.axis_angle_to_matrix(local_aa)

    rest = _rest_joints(body, betas, root_orient, count)        # (J, 3) or (B, J, 3)
    offsets = rest[..., 1:, :] - rest[..., np.asarray(parents[1:]), :]
    # joint-major copy: each joint's (B, 3, 3) block contiguous for the matmuls below
    local_by_joint = local.transpose(0, 1).contiguous() if is_torch else np.ascontiguousarray(local.swapaxes(0, 1))
    glob = [local_by_joint[0]]
    pos = [trans + rest[..., 0, :]]
    shared_offsets = len(offsets.shape) == 2
    for j in range(1, count):
        p = parents[j]
        g_parent = glob[p]
        glob.append(g_parent @ local_by_joint[j])
        off = offsets[..., j - 1, :]
        moved = g_parent @ off if shared_offsets else (g_parent @ off[:, :, None])[..., 0]
        pos.append(pos[p] + moved)
    positions, rotations = ops.stack(pos, 1), ops.stack(glob, 1)
    names = body.joint_names[:count]
    if unbatched:
        positions, rotations, local = positions[0], rotations[0], local[0]
    return positions, rotations, local, names


def _rest_joints(body: BodyModel, betas, like, count: int):
    if betas is not None and rot._is_torch(betas):
        import torch
        base, dirs = _torch_constants(body, like)
        betas = betas[..., :10].to(like.dtype)
        return base[:count] + torch.einsum("jck,...k->...jc", dirs[:count], betas)
    rest = body.rest_joints(betas)[..., :count, :]
    return _cast_like(rest, like)


def _torch_constants(body: BodyModel, like):
    import torch
    key = ("torch_rest", like.dtype, like.device)
    if key not in body.cache:
        body.cache[key] = (torch.as_tensor(body.joint_rest_base, dtype=like.dtype, device=like.device),
                             torch.as_tensor(body.joint_rest_dirs, dtype=like.dtype, device=like.device))
    return body.cache[key]


# ---------------------------------------------------------------------- skinning


def skin_vertices(body: BodyModel, root_orient, pose_body, trans, betas=None, pose_hand=None,
                  vertex_ids=None):
    """Posed mesh vertices (B, V, 3) (or (B, len(vertex_ids), 3) for a subset) in the world.

    One body shape per call (betas (10,)): the mannequin's mesh depends on betas non-linearly.
    For an SMPL-X file with posedirs, SMPL-X's pose corrective shapes are applied.
    """
    betas_np = check_betas(rot_to_numpy(betas))
    if betas_np.ndim != 1:
        raise ValueError("skin_vertices takes one body shape: betas (10,)")
    positions, rotations, local, _ = _forward(body, root_orient, pose_body, trans, betas_np, pose_hand, "all")
    ops = _Ops(positions)
    unbatched = len(positions.shape) == 2
    if unbatched:
        positions, rotations, local = positions[None], rotations[None], local[None]
    ids = np.arange(body.num_vertices) if vertex_ids is None else np.asarray(vertex_ids, dtype=np.int64)
    rest_vertices = _cast_like(body.rest_vertices(betas_np)[ids], positions)
    rest_joints = _cast_like(body.rest_joints(betas_np), positions)
    if body.posedirs is not None:
        # SMPL-X pose correctives: linear in (L_j - I) of the 54 non-root joints, SMPL-X order
        eye = _cast_like(np.eye(3), positions)
        feature = (local[:, 1:] - eye).reshape(local.shape[0], -1)
        rest_vertices = rest_vertices + ops.einsum("vcp,bp->bvc", _cast_like(body.posedirs[ids], positions), feature)
    # blend the transforms with the dense weights of the joints these vertices use: one GEMM,
    # which on CPU beats gathering each vertex's few influences (memory-bound) by several times
    used = np.unique(body.skin_joints[ids])
    weights = _cast_like(body.dense_skin_weights()[np.ix_(ids, used)], positions)  # (V, U)
    batch = positions.shape[0]
    rotations_used, positions_used = rotations[:, ops.index(used, positions)], positions[:, ops.index(used, positions)]
    translation = positions_used - (rotations_used @ rest_joints[used][:, :, None])[..., 0]  # (B, U, 3)
    transforms = ops.cat([rotations_used.reshape(batch, len(used), 9), translation], 2)     # (B, U, 12)
    blended = ops.einsum("vj,bjc->bvc", weights, transforms)                               # (B, V, 12)
    blended_rot = blended[..., :9].reshape(batch, -1, 3, 3)
    # elementwise multiply-and-sum: far faster than millions of tiny 3x3 matmuls
    moved = (blended_rot * rest_vertices[..., None, :]).sum(-1)
    out = moved + blended[..., 9:]
    return out[0] if unbatched else out


# ---------------------------------------------------------------------- small helpers


def rot_to_numpy(x):
    if x is None:
        return None
    if rot._is_torch(x):
        return x.detach().cpu().numpy()
    return np.asarray(x)


def _cast_like(array: np.ndarray, like):
    if rot._is_torch(like):
        import torch
        return torch.as_tensor(array, dtype=like.dtype, device=like.device)
    return np.asarray(array, dtype=like.dtype if np.issubdtype(np.asarray(like).dtype, np.floating) else np.float64)


def _check(x, shape, name):
    if tuple(x.shape) != shape:
        raise ValueError(f"{name} must have shape {shape}, got {tuple(x.shape)}")


class _Ops:
    def __init__(self, like):
        self.torch = rot._is_torch(like)
        if self.torch:
            import torch
            self.t = torch

    def cat(self, xs, axis):
        return self.t.cat(xs, dim=axis) if self.torch else np.concatenate(xs, axis=axis)

    def stack(self, xs, axis):
        return self.t.stack(xs, dim=axis) if self.torch else np.stack(xs, axis=axis)

    def zeros_like(self, like, shape):
        return self.t.zeros(shape, dtype=like.dtype, device=like.device) if self.torch else np.zeros(shape, like.dtype)

    def index(self, indices, like):
        return self.t.as_tensor(indices, device=like.device) if self.torch else indices

    def einsum(self, spec, *xs):
        return self.t.einsum(spec, *xs) if self.torch else np.einsum(spec, *xs, optimize=True)


__all__ = ["Kinematics", "UPRIGHT_FACING_Y", "forward_kinematics", "skin_vertices", "upright_root_orient",
           "facing_heading", "trans_to_pelvis", "pelvis_to_trans", "mirror_parameters"]
