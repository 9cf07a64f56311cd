"""One primitive step, shared by training and inference: seed frames (world) + z + labels ->
the next n_future frames (world), with the seam to the seed blended away."""
from __future__ import annotations

from dataclasses import dataclass

import torch

from core.motion.canonical import heading_frame
from core.motion.features import (PARAM_DIM, POSE_SLICE, ROOT_SLICE, PELVIS_SLICE, BodyFrames,
                                  Normaliser, frames_to_features, params_to_frames)
from core.motion.model import ModelConfig, PrimitiveCVAE

# The decoded seed frames differ slightly from the real seed; that difference is spread over the
# first frames of the new primitive and fades to zero, so the motion never jumps at a seam.
BLEND_FRAMES = 5


@dataclass
class StepResult:
    future_world: BodyFrames      # (B, n_future) the new frames, world coordinates
    decoded_canonical: BodyFrames  # (B, n_seed + n_future) seed re-decoded + blended future, canonical
                                   # (in eval mode only the n_future new frames)
    rotation: torch.Tensor        # (B, 3, 3) canonical -> world
    origin: torch.Tensor          # (B, 3)


def blend_seam(params: torch.Tensor, seed_last: torch.Tensor, n_seed: int,
               blend_frames: int = BLEND_FRAMES) -> torch.Tensor:
    """params (B, n_seed + n_future, PARAM_DIM) decoded, seed_last (B, PARAM_DIM) the real last
    seed frame (both canonical, not normalised) -> params with the seam offset faded out."""
    offset = seed_last - params[:, n_seed - 1]
    n_future = params.shape[1] - n_seed
    k = torch.arange(1, n_future + 1, dtype=params.dtype, device=params.device)
    weight = (1.0 - k / (blend_frames + 1)).clamp_min(0.0)
    blended = params.clone()
    blended[:, n_seed:] = params[:, n_seed:] + weight[None, :, None] * offset[:, None, :]
    blended[:, :n_seed] = params[:, :n_seed]
    return blended


class MotionPrimitiveNet(torch.nn.Module):
    """The CVAE plus its normaliser: everything that is saved in a weights file."""

    def __init__(self, config: ModelConfig):
        super().__init__()
        self.config = config
        self.cvae = PrimitiveCVAE(config)
        self.normaliser = Normaliser()

    def canonical_seed(self, seed_world: BodyFrames):
        rotation, origin = heading_frame(seed_world.joints[:, -1])
        return seed_world.to_canonical(rotation, origin), rotation, origin

    def encode_canonical(self, window_canonical: BodyFrames, labels: torch.Tensor, styles: torch.Tensor):
        features = self.normaliser.normalise(frames_to_features(window_canonical))
        return self.cvae.encode(features, labels, styles)

    def step(self, seed_world: BodyFrames, betas: torch.Tensor, z: torch.Tensor,
             labels: torch.Tensor, styles: torch.Tensor, blend: bool = True) -> StepResult:
        c = self.config
        seed_c, rotation, origin = self.canonical_seed(seed_world)
        seed_features = frames_to_features(seed_c)
        seed_norm = self.normaliser.normalise(seed_features)
        decoded = self.cvae.decode(seed_norm, z, labels, styles, seed_norm[:, -1, :PARAM_DIM])
        params = self.normaliser.denormalise_params(decoded)
        if blend:
            params = blend_seam(params, seed_features[:, -1, :PARAM_DIM], c.n_seed)
        if self.training:
            frames_c = params_to_frames(params, betas)
            future_c = frames_c.slice(slice(c.n_seed, None))
        else:  # the re-decoded seed frames only matter for the training loss
            future_c = frames_c = params_to_frames(params[:, c.n_seed:], betas)
        return StepResult(future_c.to_world(rotation, origin), frames_c, rotation, origin)


__all__ = ["MotionPrimitiveNet", "StepResult", "blend_seam", "BLEND_FRAMES",
           "PELVIS_SLICE", "ROOT_SLICE", "POSE_SLICE"]
