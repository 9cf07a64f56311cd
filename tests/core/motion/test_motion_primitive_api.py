"""Shapes, frames and determinism of the motion-primitive API on small synthetic bodies
(an untrained network: these tests check the plumbing, not the motion quality)."""
from types import SimpleNamespace

import numpy as np
import pytest
import torch

from core.body.forward_kinematics import forward_kinematics, upright_root_orient
from core.errors import InputError, ModelFileError
from core.motion import kinematics
from core.motion.canonical import heading_frame, points_to_canonical
from core.motion.features import FRAME_DIM, BodyFrames, frames_to_features
from core.motion.generator import GeneratedMotion, MotionPrimitiveModel, SeedFrames
from core.motion.model import ModelConfig
from core.motion.primitive import MotionPrimitiveNet, blend_seam
from core.motion.windows import build_window_set

LABELS = ("idle", "walk")
STYLES = ("none", "old")


def synthetic_clip(name="synthetic_walk", frames=40, heading=0.3, style="none"):
    """A body stepping forward: upright root, swinging hips and knees, pelvis moving 1 m/s."""
    t = np.arange(frames) / 30.0
    pose = np.zeros((frames, 63))
    pose[:, 0] = 0.4 * np.sin(2 * np.pi * t)          # left hip flexion
    pose[:, 3] = -0.4 * np.sin(2 * np.pi * t)         # right hip
    pose[:, 9] = 0.3 * (1 + np.sin(2 * np.pi * t))    # left knee
    root = np.repeat(upright_root_orient(heading)[None], frames, 0)
    direction = np.array([-np.sin(heading), np.cos(heading), 0.0])
    betas = np.zeros(10)
    body = kinematics.body_model()
    rest = body.rest_joints(betas)
    trans = t[:, None] * direction + np.array([0.5, -1.0, 0.0]) - rest[0] + np.array([0, 0, 0.93])
    joints = forward_kinematics(body, root, pose, trans, betas).positions
    labels = np.ones(frames, dtype=np.int64)
    return SimpleNamespace(name=name, source="synthetic", trans=trans, root_orient=root, pose_body=pose,
                           betas=betas, joints=joints, labels=labels, style=style)


@pytest.fixture(scope="module")
def model():
    torch.manual_seed(0)
    config = ModelConfig(frame_dim=201, param_dim=135, n_labels=len(LABELS), n_styles=len(STYLES), z_dim=8,
                         enc_hidden=32, dec_hidden=32, dec_layers=2)
    net = MotionPrimitiveNet(config)
    torch.nn.init.normal_(net.cvae.decoder.out.weight, std=0.01)  # let z matter
    clip = synthetic_clip()
    seed = SeedFrames.from_clip(clip, 1)
    bank = {"walk": {"trans": seed.trans, "root_orient": seed.root_orient, "pose_body": seed.pose_body,
                     "betas": seed.betas}}
    return MotionPrimitiveModel(net, LABELS, STYLES, {"note": "synthetic"}, bank)


def test_kinematics_adapter_matches_body_fk():
    clip = synthetic_clip(frames=5)
    root = kinematics.matrix_from_axis_angle(torch.tensor(clip.root_orient, dtype=torch.float32))[None]
    pose = kinematics.matrix_from_axis_angle(torch.tensor(clip.pose_body, dtype=torch.float32).reshape(5, 21, 3))[None]
    rest = kinematics.rest_joints(torch.zeros(1, 10))
    pelvis = torch.tensor(clip.trans, dtype=torch.float32)[None] + rest[:, None, 0]
    joints = kinematics.joints_from_matrices(root, pose, pelvis, torch.zeros(1, 10))
    assert joints.shape == (1, 5, 22, 3)
    np.testing.assert_allclose(joints[0].numpy(), clip.joints, atol=1e-4)


def test_canonical_frame_puts_pelvis_on_origin_facing_y():
    clip = synthetic_clip(heading=1.1)
    j = torch.tensor(clip.joints, dtype=torch.float32)[None]
    rotation, origin = heading_frame(j[:, -1])
    c = points_to_canonical(j, rotation, origin)[0, -1]
    assert abs(c[0, 0]) < 1e-5 and abs(c[0, 1]) < 1e-5
    assert c[0, 2] == pytest.approx(clip.joints[-1, 0, 2], abs=1e-5)  # height kept: origin on the floor
    assert c[2, 0] > c[1, 0]  # right hip at +x, left at -x, so forward is +y
    forward = torch.tensor(clip.joints[-1, 0] - clip.joints[-10, 0], dtype=torch.float32)
    assert (rotation[0].T @ forward)[1] > 0.2  # the body moves along canonical +y


def test_generate_shapes_and_world_frame(model):
    clip = synthetic_clip()
    seed = SeedFrames.from_clip(clip, 20)
    out = model.generate(seed, label="walk", style="old", generator=torch.Generator().manual_seed(1))
    assert isinstance(out, GeneratedMotion)
    assert out.trans.shape == (1, 10, 3) and out.root_orient.shape == (1, 10, 3)
    assert out.pose_body.shape == (1, 10, 63) and out.joints.shape == (1, 10, 22, 3)
    assert out.z.shape == (1, 1, 8) and out.labels.tolist() == [[1]]
    # joints are FK of the returned parameters, in the world frame near the seed
    fk = forward_kinematics(kinematics.body_model(), out.root_orient[0], out.pose_body[0], out.trans[0],
                            out.betas[0].expand(10, 10)).positions
    np.testing.assert_allclose(out.joints[0].numpy(), fk.numpy(), atol=2e-3)
    assert np.linalg.norm(out.joints[0, 0, 0].numpy() - clip.joints[20, 0]) < 0.3


def test_rollout_batch_labels_and_callable_z(model):
    seed = model.example_seed("walk", batch=3, position=(2.0, -1.0), heading=0.5)
    assert seed.trans.shape == (3, 2, 3)
    frames, _ = model.seed_frames(seed)
    assert frames.joints[:, -1, 0, :2].numpy() == pytest.approx(np.array([[2.0, -1.0]] * 3), abs=1e-4)
    calls = []

    def policy(step, current):
        calls.append(current.joints.shape)
        return torch.zeros(3, model.z_dim)

    out = model.rollout(seed, ["walk", "idle", [0, 1, "any"]], style="any", z=policy)
    assert out.joints.shape == (3, 30, 22, 3)
    assert out.labels[2].tolist() == [0, 1, len(LABELS)]
    assert calls == [(3, 2, 22, 3)] * 3


def test_rollout_is_deterministic_for_a_seed(model):
    seed = model.example_seed("walk", batch=2)
    a = model.rollout(seed, "walk", 4, generator=torch.Generator().manual_seed(7))
    b = model.rollout(seed, "walk", 4, generator=torch.Generator().manual_seed(7))
    c = model.rollout(seed, "walk", 4, generator=torch.Generator().manual_seed(8))
    assert torch.equal(a.joints, b.joints)
    assert not torch.allclose(a.joints, c.joints)


def test_seam_blend_removes_the_offset_at_the_seam():
    params = torch.zeros(2, 12, 135)
    seed_last = torch.ones(2, 135)
    blended = blend_seam(params, seed_last, n_seed=2)
    weights = blended[0, 2:, 0]
    assert weights[0] > 0.8 and torch.all(weights[1:] <= weights[:-1]) and weights[-1] == 0


def test_bad_inputs_raise_clear_errors(model, tmp_path):
    seed = model.example_seed("walk")
    with pytest.raises(InputError, match="label 'fly'"):
        model.generate(seed, label="fly")
    with pytest.raises(InputError, match="style"):
        model.generate(seed, style="robot")
    with pytest.raises(InputError, match="pose_body"):
        SeedFrames.from_arrays(np.zeros((2, 3)), np.zeros((2, 3)), np.zeros((2, 60)), np.zeros(10))
    with pytest.raises(InputError, match="NaN"):
        SeedFrames.from_arrays(np.full((2, 3), np.nan), np.zeros((2, 3)), np.zeros((2, 63)), np.zeros(10))
    with pytest.raises(ModelFileError, match="not found"):
        MotionPrimitiveModel.load(tmp_path / "missing.pt")
    (tmp_path / "bad.pt").write_bytes(b"not a torch file")
    with pytest.raises(ModelFileError, match="not a valid"):
        MotionPrimitiveModel.load(tmp_path / "bad.pt")


def test_save_and_load_round_trip(model, tmp_path):
    path = tmp_path / "m.pt"
    model.save(path, {"trained": "no"})
    loaded = MotionPrimitiveModel.load(path)
    assert loaded.labels == LABELS and loaded.styles == STYLES and loaded.meta["trained"] == "no"
    seed = model.example_seed("walk")
    z = torch.randn(1, model.z_dim, generator=torch.Generator().manual_seed(3))
    a, b = model.generate(seed, "walk", z=z), loaded.generate(seed, "walk", z=z)
    assert torch.allclose(a.joints, b.joints, atol=2e-3)  # half-precision weights


def test_window_set_time_warp_and_features():
    clips = [synthetic_clip(), synthetic_clip("other", frames=30, heading=-2.0, style="old")]
    data = build_window_set(clips, STYLES, LABELS, time_warp=True, progress=False)
    assert len(data.clip_names) == 6 and data.clip_names[1].endswith("@0.9x")
    starts = data.valid_starts(12)
    frames, labels, clip_ids = data.gather(starts[:4], 12)
    assert frames.joints.shape == (4, 12, 22, 3) and labels.shape == (4, 12)
    feats = frames_to_features(frames)
    assert feats.shape == (4, 12, FRAME_DIM)
    # warped copies: joints are FK of warped parameters, still on the same body
    warped = data.clip_start[1].item()
    np.testing.assert_allclose(data.joints[warped].numpy(), clips[0].joints[0], atol=1e-4)
    with pytest.raises(InputError, match="style"):
        build_window_set([synthetic_clip(style="zombie")], STYLES, LABELS, progress=False)
