"""Motion quality measures on motions whose answers are known in closed form."""
import math

import numpy as np
import pytest

from core.errors import InputError
from core.metrics.motion_quality import (bone_direction_error, contact_score, contact_score_per_frame,
                                         detect_foot_contacts, foot_sliding, lowest_foot_height,
                                         motion_quality)

NAMES = ["pelvis", "left_ankle", "right_ankle", "left_foot", "right_foot"]


def standing(frames=30):
    rest = np.array([[0, 0, 0.9], [0.1, 0, 0.08], [-0.1, 0, 0.08], [0.1, 0.12, 0.03], [-0.1, 0.12, 0.03]])
    return np.repeat(rest[None], frames, axis=0)


def test_contact_score_is_one_standing_still_and_drops_by_the_formula():
    joints = standing()
    assert contact_score(joints, 30, NAMES) == pytest.approx(1.0)
    # Every foot joint 0.3 m up and moving at 1 m/s sideways.
    flying = joints.copy()
    flying[:, 1:, 2] += 0.3
    flying[:, :, 0] += np.arange(30)[:, None] / 30.0
    expected = math.exp(-(1.0 - 0.075)) * math.exp(-(0.33 - 0.05))
    np.testing.assert_allclose(contact_score_per_frame(flying, 30, NAMES), expected, rtol=1e-9)
    # Under the floor counts like above it (|min z|).
    sunk = joints.copy()
    sunk[:, 1:, 2] -= 0.2
    assert contact_score(sunk, 30, NAMES) == pytest.approx(math.exp(-(0.17 - 0.05)))


def test_foot_sliding_in_cm_per_contact_frame():
    joints = standing(31)
    joints[:, 3, 0] += np.arange(31) * 0.01  # left foot slides 1 cm per frame
    contacts = np.ones((31, 4), dtype=bool)
    # Four foot joints, one sliding 1 cm per frame: 0.25 cm per joint-contact frame.
    assert foot_sliding(joints, 30, NAMES, contacts) == pytest.approx(0.25)
    only_left_foot = np.zeros_like(contacts)
    only_left_foot[:, 2] = True
    assert foot_sliding(joints, 30, NAMES, only_left_foot) == pytest.approx(1.0)
    assert foot_sliding(joints, 30, NAMES, np.zeros_like(contacts)) == 0.0


def test_detect_contacts_on_a_stepping_foot():
    frames = 60
    joints = standing(frames)
    t = np.arange(frames) / 30.0
    # Left foot: planted for the first second, then lifted 20 cm and moving at 1 m/s.
    swing = t >= 1.0
    joints[swing, 3, 2] += 0.2
    joints[swing, 3, 1] += (t[swing] - 1.0) * 1.0
    contacts = detect_foot_contacts(joints, 30, NAMES)
    assert contacts[:25, 2].all() and not contacts[35:, 2].any()
    assert contacts[:, 3].all()  # right foot never moves


def test_lowest_foot_height_and_bone_error():
    joints = standing(5)
    joints[2, 4, 2] = -0.04
    np.testing.assert_allclose(lowest_foot_height(joints, NAMES), [0.03, 0.03, -0.04, 0.03, 0.03])
    bent = joints.copy()
    # Turn the left ankle->foot bone by 30 degrees about the x axis around the ankle.
    bone = bent[:, 3] - bent[:, 1]
    a = math.radians(30)
    rot = np.array([[1, 0, 0], [0, math.cos(a), -math.sin(a)], [0, math.sin(a), math.cos(a)]])
    bent[:, 3] = bent[:, 1] + bone @ rot.T
    err = bone_direction_error(bent, joints, NAMES, [("left_ankle", "left_foot"), ("right_ankle", "right_foot")])
    np.testing.assert_allclose(err[:, 0], 30.0, atol=1e-6)
    np.testing.assert_allclose(err[:, 1], 0.0, atol=1e-6)


def test_summary_and_bad_input():
    q = motion_quality(standing(), 30, NAMES)
    assert q["contact_score"] == pytest.approx(1.0) and q["foot_sliding_cm"] == 0.0
    assert q["lowest_foot_m"] == pytest.approx(0.03)
    with pytest.raises(InputError, match="left_toe"):
        contact_score(standing(), 30, NAMES, foot_joints=("left_toe",))
    with pytest.raises(InputError, match="joint names"):
        contact_score(standing(), 30, NAMES[:3])
