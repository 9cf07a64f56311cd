"""place_motion: a rigid move on the floor that keeps every pose and the motion's shape."""
import numpy as np
import pytest

from core.body.forward_kinematics import forward_kinematics, upright_root_orient
from core.body.motion_io import Motion
from core.body.placement import place_motion


def _walk_like_motion(frames=20):
    rng = np.random.default_rng(3)
    heading = np.linspace(0.2, 0.8, frames)  # turning while it moves
    trans = np.stack([np.linspace(1.0, 2.0, frames), np.linspace(-1.0, 0.5, frames), np.full(frames, 0.9)], -1)
    return Motion(trans=trans, root_orient=upright_root_orient(heading),
                  pose_body=rng.normal(0, 0.2, (frames, 63)), betas=rng.normal(0, 1, 10))


@pytest.mark.parametrize("heading_deg", [0.0, 90.0, -135.0])
def test_first_frame_stands_at_start_facing_heading(body, heading_deg):
    motion = _walk_like_motion()
    placed = place_motion(body, motion, (-2.0, 3.0), np.radians(heading_deg))
    before = forward_kinematics(body, motion.root_orient, motion.pose_body, motion.trans, motion.betas).positions
    after = forward_kinematics(body, placed.root_orient, placed.pose_body, placed.trans, placed.betas).positions
    assert np.allclose(after[0, 0, :2], (-2.0, 3.0), atol=1e-9)
    # the body's forward axis (left hip -> right hip, turned a quarter to the front) points at heading
    hips = after[0, 2] - after[0, 1]
    forward = np.array([-hips[1], hips[0]])  # rotate (left->right) by +90 degrees
    forward /= np.linalg.norm(forward)
    assert np.allclose(forward, (np.cos(np.radians(heading_deg)), np.sin(np.radians(heading_deg))), atol=0.05)
    # a rigid motion: heights and distances between all joints of all frames are kept
    assert np.allclose(after[..., 2], before[..., 2], atol=1e-9)
    flat_b, flat_a = before.reshape(-1, 3), after.reshape(-1, 3)
    assert np.allclose(np.linalg.norm(flat_b[:, None] - flat_b[None], axis=-1),
                       np.linalg.norm(flat_a[:, None] - flat_a[None], axis=-1), atol=1e-8)
    assert np.array_equal(placed.pose_body, motion.pose_body)
