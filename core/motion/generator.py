"""Inference API: SMPL-X seed frames in world coordinates in, SMPL-X motion in world coordinates out.

    model = MotionPrimitiveModel.load()                      # models/motion_primitive.pt
    seed = SeedFrames.from_arrays(trans, root_orient, pose_body, betas)   # last 2 frames
    prim = model.generate(seed, label="walk", style="old", generator=torch.Generator().manual_seed(0))
    long = model.rollout(seed, labels=["walk"] * 30, style="any")         # 10 s at 30 fps

Labels and styles are names (or indices) of the corpus; "any" lets the model choose.
"""
from __future__ import annotations

import pickle
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Sequence

import numpy as np
import torch

from core.errors import InputError, ModelFileError
from core.motion import kinematics
from core.motion.features import BodyFrames, N_BODY
from core.motion.model import ModelConfig
from core.motion.primitive import MotionPrimitiveNet
from core.paths import MODELS_DIR

DEFAULT_WEIGHTS = MODELS_DIR / "motion_primitive.pt"
ANY = "any"
FPS = 30


def _tensor(x, name: str, last: tuple[int, ...]) -> torch.Tensor:
    t = torch.as_tensor(np.asarray(x) if not isinstance(x, torch.Tensor) else x).float()
    if t.ndim < len(last) or tuple(t.shape[t.ndim - len(last):]) != last:
        raise InputError(f"seed {name}: expected shape (..., {', '.join(map(str, last))}), got {tuple(t.shape)}")
    return t


@dataclass
class SeedFrames:
    """The last frames of a body, SMPL-X parameters in world coordinates (Z up, metres).

    trans (B, S, 3), root_orient (B, S, 3) and pose_body (B, S, 63) axis-angle, betas (B, 10).
    """
    trans: torch.Tensor
    root_orient: torch.Tensor
    pose_body: torch.Tensor
    betas: torch.Tensor

    @classmethod
    def from_arrays(cls, trans, root_orient, pose_body, betas) -> "SeedFrames":
        """numpy or torch; without the batch dimension ((S, 3), ..., (10,)) a batch of one is made."""
        trans = _tensor(trans, "trans", (3,))
        root_orient = _tensor(root_orient, "root_orient", (3,))
        pose_body = _tensor(pose_body, "pose_body", (N_BODY * 3,))
        betas = _tensor(betas, "betas", (betas.shape[-1] if hasattr(betas, "shape") else len(betas),))
        if trans.ndim == 2:
            trans, root_orient, pose_body = trans[None], root_orient[None], pose_body[None]
        if betas.ndim == 1:
            betas = betas[None].expand(trans.shape[0], -1)
        if not (trans.shape[:2] == root_orient.shape[:2] == pose_body.shape[:2]):
            raise InputError(f"seed: trans {tuple(trans.shape)}, root_orient {tuple(root_orient.shape)} and "
                             f"pose_body {tuple(pose_body.shape)} disagree on batch size or frame count")
        if betas.shape[0] != trans.shape[0]:
            raise InputError(f"seed betas: batch of {betas.shape[0]} for {trans.shape[0]} bodies")
        for name, value in (("trans", trans), ("root_orient", root_orient), ("pose_body", pose_body), ("betas", betas)):
            if not torch.isfinite(value).all():
                raise InputError(f"seed {name}: contains NaN or infinite values")
        return cls(trans, root_orient, pose_body, betas.contiguous())

    @classmethod
    def from_clip(cls, clip, frame: int, n_seed: int = 2) -> "SeedFrames":
        """Frames frame-n_seed+1 .. frame of a corpus Clip."""
        if frame < n_seed - 1 or frame >= len(clip.trans):
            raise InputError(f"clip {clip.name}: seed frame {frame} outside 0..{len(clip.trans) - 1} "
                             f"(needs {n_seed} frames)")
        s = slice(frame - n_seed + 1, frame + 1)
        return cls.from_arrays(clip.trans[s], clip.root_orient[s], clip.pose_body[s], clip.betas)

    @property
    def batch_size(self) -> int:
        return self.trans.shape[0]


@dataclass
class GeneratedMotion:
    """Generated frames (B, T) as SMPL-X parameters and joints, world coordinates, 30 fps."""
    trans: torch.Tensor        # (B, T, 3)
    root_orient: torch.Tensor  # (B, T, 3)
    pose_body: torch.Tensor    # (B, T, 63)
    joints: torch.Tensor       # (B, T, 22, 3)
    betas: torch.Tensor        # (B, 10)
    z: torch.Tensor            # (n_primitives, B, z_dim) the latent codes used
    labels: torch.Tensor       # (n_primitives, B) label index per primitive
    fps: int = FPS
    frames: BodyFrames | None = field(default=None, repr=False)

    def numpy(self) -> dict:
        return {k: getattr(self, k).detach().cpu().numpy() for k in
                ("trans", "root_orient", "pose_body", "joints", "betas", "z", "labels")}

    def last_seed(self, n_seed: int = 2) -> SeedFrames:
        """The last frames as seed for another call (continue a motion)."""
        return SeedFrames(self.trans[:, -n_seed:], self.root_orient[:, -n_seed:],
                          self.pose_body[:, -n_seed:], self.betas)


class MotionPrimitiveModel:
    """A trained motion-primitive CVAE with its label and style vocabularies."""

    def __init__(self, net: MotionPrimitiveNet, labels: Sequence[str], styles: Sequence[str], meta: dict | None = None,
                 seed_bank: dict | None = None):
        self.net = net.eval()
        self.labels = tuple(labels)
        self.styles = tuple(styles)
        self.meta = dict(meta or {})
        # real seed frames per label from the training clips, so a caller without mocap can
        # start a body in a natural pose: label -> {trans (K,S,3), root_orient, pose_body, betas (K,10)}
        self.seed_bank = seed_bank or {}

    # ------------------------------------------------------------------ files
    @classmethod
    def load(cls, path: str | Path | None = None) -> "MotionPrimitiveModel":
        path = Path(path) if path is not None else DEFAULT_WEIGHTS
        if not path.is_file():
            raise ModelFileError(f"motion-primitive weights {path}: file not found "
                                 f"(train with: python -m core.motion.train --out {path})")
        try:
            data = torch.load(path, map_location="cpu", weights_only=False)
            config = ModelConfig(**data["config"])
            net = MotionPrimitiveNet(config)
            net.load_state_dict({k: v.float() for k, v in data["state_dict"].items()})
        except (KeyError, TypeError, RuntimeError, EOFError, ValueError, pickle.UnpicklingError) as error:
            raise ModelFileError(f"motion-primitive weights {path}: not a valid weights file ({error})") from error
        return cls(net, data["labels"], data["styles"], data.get("meta"), data.get("seed_bank"))

    def save(self, path: str | Path, meta: dict | None = None) -> None:
        """Half-precision weights: the file is half the size, decoding error stays far below 1 mm."""
        meta = {**self.meta, **(meta or {})}
        state = {k: (v.half() if v.is_floating_point() and not k.startswith("normaliser") else v)
                 for k, v in self.net.state_dict().items()}
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        torch.save({"config": self.net.config.to_dict(), "state_dict": state, "labels": list(self.labels),
                    "styles": list(self.styles), "meta": meta, "seed_bank": self.seed_bank}, path)

    # ------------------------------------------------------------------ properties
    @property
    def config(self) -> ModelConfig:
        return self.net.config

    @property
    def z_dim(self) -> int:
        return self.config.z_dim

    @property
    def n_seed(self) -> int:
        return self.config.n_seed

    @property
    def n_future(self) -> int:
        return self.config.n_future

    # ------------------------------------------------------------------ labels
    def label_index(self, label, batch: int) -> torch.Tensor:
        return self._index(label, self.labels, "label", batch)

    def style_index(self, style, batch: int) -> torch.Tensor:
        return self._index(style, self.styles, "style", batch)

    @staticmethod
    def _index(value, names: tuple[str, ...], what: str, batch: int) -> torch.Tensor:
        def one(v) -> int:
            if isinstance(v, str):
                if v == ANY:
                    return len(names)
                if v not in names:
                    raise InputError(f"{what} {v!r}: unknown; choose one of {', '.join(names)} or 'any'")
                return names.index(v)
            v = int(v)
            if not 0 <= v <= len(names):
                raise InputError(f"{what} index {v}: outside 0..{len(names)} ({len(names)} means 'any')")
            return v
        if isinstance(value, (str, int, np.integer)):
            return torch.full((batch,), one(value), dtype=torch.long)
        values = [one(v) for v in (value.tolist() if hasattr(value, "tolist") else value)]
        if len(values) != batch:
            raise InputError(f"{what}: {len(values)} values for a batch of {batch}")
        return torch.tensor(values, dtype=torch.long)

    # ------------------------------------------------------------------ bodies
    def seed_frames(self, seed: SeedFrames) -> tuple[BodyFrames, torch.Tensor]:
        """SMPL-X seed -> (world BodyFrames with joints by FK, rest joints (B, 22, 3))."""
        if seed.trans.shape[1] < self.n_seed:
            raise InputError(f"seed: {seed.trans.shape[1]} frames given, the model needs {self.n_seed}")
        s = slice(seed.trans.shape[1] - self.n_seed, None)
        rest = kinematics.rest_joints(seed.betas)
        root = kinematics.matrix_from_axis_angle(seed.root_orient[:, s])
        b, t = root.shape[:2]
        pose = kinematics.matrix_from_axis_angle(seed.pose_body[:, s].reshape(b, t, N_BODY, 3))
        pelvis = seed.trans[:, s] + rest[:, None, 0]
        joints = kinematics.joints_from_matrices(root, pose, pelvis, seed.betas)
        return BodyFrames(pelvis, root, pose, joints), rest

    @staticmethod
    def _to_motion(frames: BodyFrames, rest: torch.Tensor, betas, z, labels) -> GeneratedMotion:
        b, t = frames.pelvis.shape[:2]
        return GeneratedMotion(
            trans=frames.pelvis - rest[:, None, 0],
            root_orient=kinematics.matrix_to_axis_angle(frames.root),
            pose_body=kinematics.matrix_to_axis_angle(frames.pose).reshape(b, t, N_BODY * 3),
            joints=frames.joints, betas=betas, z=z, labels=labels, frames=frames)

    def example_seed(self, label: str = "walk", batch: int = 1, index: int = 0, position=(0.0, 0.0),
                     heading: float = 0.0) -> SeedFrames:
        """Real seed frames of `label` from the training data, placed with the last frame's pelvis
        above `position` (x, y) and facing `heading` radians counter-clockwise from +y."""
        if label not in self.seed_bank:
            raise InputError(f"example seed {label!r}: none stored in the weights; have {', '.join(self.seed_bank)}")
        bank = self.seed_bank[label]
        k = [(index + i) % len(bank["trans"]) for i in range(batch)]
        seed = SeedFrames(*(torch.as_tensor(bank[n])[k].float() for n in ("trans", "root_orient", "pose_body", "betas")))
        frames, rest = self.seed_frames(seed)
        canonical, _, _ = self.net.canonical_seed(frames)
        c, s = float(np.cos(heading)), float(np.sin(heading))
        rotation = torch.tensor([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]).expand(batch, 3, 3)
        origin = torch.tensor([float(position[0]), float(position[1]), 0.0]).expand(batch, 3)
        placed = self._to_motion(canonical.to_world(rotation, origin), rest, seed.betas, None, None)
        return SeedFrames(placed.trans, placed.root_orient, placed.pose_body, seed.betas)

    # ------------------------------------------------------------------ generation
    def sample_z(self, batch: int, generator: torch.Generator | None = None) -> torch.Tensor:
        return torch.randn(batch, self.z_dim, generator=generator)

    @torch.no_grad()
    def generate(self, seed: SeedFrames, label="walk", style=ANY, z: torch.Tensor | None = None,
                 generator: torch.Generator | None = None, foot_lock: bool = False) -> GeneratedMotion:
        """One primitive (n_future frames) after the seed; z (B, z_dim) or sampled from N(0, I).
        A caller that strings primitives together locks the feet of the whole motion once
        (core.motion.foot_lock), so by default a single primitive is returned as decoded."""
        return self.rollout(seed, [label], 1, style=style,
                            z=None if z is None else torch.as_tensor(z, dtype=torch.float32)[None],
                            generator=generator, foot_lock=foot_lock)

    @torch.inference_mode()
    def rollout(self, seed: SeedFrames, labels, n_primitives: int | None = None, style=ANY,
                z: torch.Tensor | Callable | None = None, generator: torch.Generator | None = None,
                progress: bool = False, foot_lock: bool = True) -> GeneratedMotion:
        """Primitive after primitive, each seeded by the last frames of the one before.

        labels: one label for all primitives, or a sequence of n_primitives labels (each a name,
        an index, or a per-body sequence). z: None (sampled with `generator`), a tensor
        (n_primitives, B, z_dim), or a callable (step, current world frames) -> (B, z_dim), which
        is how a policy drives the model (it sees the decoder's own frames). foot_lock: pin
        planted feet in the finished motion (core.motion.foot_lock), continuous with the seed;
        False returns the decoder's frames as they are. Returns the generated frames only.
        """
        if isinstance(labels, (str, int, np.integer)):
            if n_primitives is None:
                raise InputError("rollout: give n_primitives when labels is a single label")
            labels = [labels] * n_primitives
        labels = list(labels)
        n_primitives = len(labels) if n_primitives is None else n_primitives
        if n_primitives < 1 or len(labels) != n_primitives:
            raise InputError(f"rollout: {len(labels)} labels for {n_primitives} primitives")
        frames, rest = self.seed_frames(seed)
        b = frames.pelvis.shape[0]
        styles = self.style_index(style, b)
        if isinstance(z, torch.Tensor) and tuple(z.shape) != (n_primitives, b, self.z_dim):
            raise InputError(f"rollout z: expected shape {(n_primitives, b, self.z_dim)}, got {tuple(z.shape)}")
        from tqdm import tqdm
        outputs, zs, label_rows = [], [], []
        current = frames
        for k in tqdm(range(n_primitives), desc="rollout", disable=not progress):
            label_idx = self.label_index(labels[k], b)
            if z is None:
                zk = self.sample_z(b, generator)
            elif callable(z):
                zk = torch.as_tensor(z(k, current), dtype=torch.float32)
            else:
                zk = z[k]
            result = self.net.step(current, seed.betas, zk, label_idx, styles)
            outputs.append(result.future_world)
            zs.append(zk)
            label_rows.append(label_idx)
            current = BodyFrames.cat([current, result.future_world]).slice(slice(-self.n_seed, None))
        motion = self._to_motion(BodyFrames.cat(outputs), rest, seed.betas, torch.stack(zs), torch.stack(label_rows))
        return self._locked(motion, frames, rest) if foot_lock else motion

    def lock_feet(self, motion: GeneratedMotion, seed: SeedFrames) -> GeneratedMotion:
        """`motion` (generated after `seed`) with planted feet pinned, continuous with the seed."""
        return self._locked(motion, *self.seed_frames(seed))

    def _locked(self, motion: GeneratedMotion, seed_world: BodyFrames, rest: torch.Tensor) -> GeneratedMotion:
        from core.motion.foot_lock import lock_feet
        seed = self._to_motion(seed_world, rest, motion.betas, None, None)
        whole = [torch.cat([getattr(seed, k), getattr(motion, k)], dim=1).double().numpy()
                 for k in ("trans", "root_orient", "pose_body")]
        locked = lock_feet(*whole, motion.betas.double().numpy(), fps=FPS, body=kinematics.body_model(),
                           context=self.n_seed)
        trans, root_orient, pose_body, joints = (torch.as_tensor(getattr(locked, k), dtype=torch.float32)
                                                 for k in ("trans", "root_orient", "pose_body", "joints"))
        b, t = trans.shape[:2]
        frames = BodyFrames(trans + rest[:, None, 0], kinematics.matrix_from_axis_angle(root_orient),
                            kinematics.matrix_from_axis_angle(pose_body.reshape(b, t, N_BODY, 3)), joints)
        return GeneratedMotion(trans=trans, root_orient=root_orient, pose_body=pose_body, joints=joints,
                               betas=motion.betas, z=motion.z, labels=motion.labels, frames=frames)

    @torch.no_grad()
    def reconstruct(self, seed: SeedFrames, future: SeedFrames, label, style=ANY) -> GeneratedMotion:
        """Encode a real primitive (seed + n_future real frames) and decode it from its posterior mean."""
        seed_world, rest = self.seed_frames(seed)
        b = seed_world.pelvis.shape[0]
        full = SeedFrames(torch.cat([seed.trans[:, -self.n_seed:], future.trans], 1),
                          torch.cat([seed.root_orient[:, -self.n_seed:], future.root_orient], 1),
                          torch.cat([seed.pose_body[:, -self.n_seed:], future.pose_body], 1), seed.betas)
        rest = kinematics.rest_joints(seed.betas)
        root = kinematics.matrix_from_axis_angle(full.root_orient)
        t = root.shape[1]
        pose = kinematics.matrix_from_axis_angle(full.pose_body.reshape(b, t, N_BODY, 3))
        pelvis = full.trans + rest[:, None, 0]
        window = BodyFrames(pelvis, root, pose, kinematics.joints_from_matrices(root, pose, pelvis, seed.betas))
        _, rotation, origin = self.net.canonical_seed(window.slice(slice(0, self.n_seed)))
        labels = self.label_index(label, b)
        styles = self.style_index(style, b)
        mu, _ = self.net.encode_canonical(window.to_canonical(rotation, origin), labels, styles)
        result = self.net.step(seed_world, seed.betas, mu, labels, styles)
        return self._to_motion(result.future_world, rest, seed.betas, mu[None], labels[None])
