"""Moving a whole motion rigidly on the floor: turn it about the vertical axis and slide it so
that its first frame stands at a chosen spot facing a chosen direction (for example, to put a
mocap clip at a character's start in a room). Poses are unchanged; only the root moves.
"""
from __future__ import annotations

import numpy as np

from . import rotations as rot
from .forward_kinematics import facing_heading, pelvis_to_trans, trans_to_pelvis
from .model import BodyModel
from .motion_io import Motion


def place_motion(body: BodyModel, motion: Motion, start_xy, heading: float) -> Motion:
    """A copy of `motion` whose first frame has its pelvis above `start_xy` (x, y in metres)
    and faces `heading` (radians counter-clockwise from world +x, as in the directions file).

    SMPL-X puts the pelvis at trans + J_pelvis with J_pelvis not rotated, so the motion is
    turned about its first pelvis position, not about trans.
    """
    pelvis = trans_to_pelvis(body, np.asarray(motion.trans, np.float64), motion.betas[:10])
    # facing_heading measures from +y (SMPL-X/AMASS habit); the directions measure from +x.
    turn = float(heading) - np.pi / 2 - float(facing_heading(np.asarray(motion.root_orient[0], np.float64)))
    c, s = np.cos(turn), np.sin(turn)
    rz = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    pivot = np.array([pelvis[0, 0], pelvis[0, 1], 0.0])
    target = np.array([float(start_xy[0]), float(start_xy[1]), 0.0])
    placed_pelvis = (pelvis - pivot) @ rz.T + target
    root = rot.matrix_to_axis_angle(rz @ rot.axis_angle_to_matrix(np.asarray(motion.root_orient, np.float64)))
    return Motion(trans=pelvis_to_trans(body, placed_pelvis, motion.betas[:10]), root_orient=root,
                  pose_body=np.array(motion.pose_body, np.float64), betas=np.array(motion.betas), gender=motion.gender,
                  fps=motion.fps, pose_hand=motion.pose_hand, pose_jaw=motion.pose_jaw, pose_eye=motion.pose_eye,
                  extras=dict(motion.extras))
