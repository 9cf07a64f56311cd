"""The conditional VAE behind motion primitives.

Everything here works on normalised feature vectors in the canonical frame of the last seed
frame (see `core.motion.features`); turning bodies into features and back lives elsewhere, so
this file is only the network. Plain MLPs: a primitive is 12 short frames, and an MLP decodes
one in well under a millisecond on a laptop CPU, which matters because policies call the
decoder once per primitive per character.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass

import torch
from torch import nn


@dataclass(frozen=True)
class ModelConfig:
    frame_dim: int            # features of one frame (pelvis, root 6D, pose 6D, joints)
    param_dim: int            # the decoded part of a frame (pelvis, root 6D, pose 6D)
    n_seed: int = 2           # seed frames the primitive continues from
    n_future: int = 10        # new frames per primitive
    n_labels: int = 12        # motion types; index n_labels means "any"
    n_styles: int = 1         # styles; index n_styles means "any"
    z_dim: int = 32
    label_dim: int = 16
    enc_hidden: int = 256
    dec_hidden: int = 512
    dec_layers: int = 3

    def to_dict(self) -> dict:
        return asdict(self)

    @property
    def n_frames(self) -> int:
        return self.n_seed + self.n_future


class _ResidualMLP(nn.Module):
    """MLP with skip connections between equal-width hidden layers (trains faster and deeper)."""

    def __init__(self, in_dim: int, hidden: int, out_dim: int, layers: int):
        super().__init__()
        self.inp = nn.Linear(in_dim, hidden)
        self.blocks = nn.ModuleList(nn.Linear(hidden, hidden) for _ in range(layers - 1))
        self.out = nn.Linear(hidden, out_dim)
        self.act = nn.SiLU()

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        h = self.act(self.inp(x))
        for block in self.blocks:
            h = h + self.act(block(h))
        return self.out(h)


class PrimitiveCVAE(nn.Module):
    """q(z | seed, primitive, labels) and p(primitive | seed, z, labels).

    The decoder returns all n_seed + n_future frames: re-decoding the seed frames gives the
    rollout an estimate of its own error at the seam, which it blends away (core.motion.rollout).
    Its output is a residual on the last seed frame's parameters, so a zero network means
    "hold the pose", a sensible start for training.
    """

    def __init__(self, config: ModelConfig):
        super().__init__()
        c = config
        self.config = c
        self.label_embedding = nn.Embedding(c.n_labels + 1, c.label_dim)
        self.style_embedding = nn.Embedding(c.n_styles + 1, c.label_dim)
        cond_dim = c.n_seed * c.frame_dim + 2 * c.label_dim
        self.encoder = _ResidualMLP(c.n_frames * c.frame_dim + 2 * c.label_dim, c.enc_hidden, 2 * c.z_dim, 2)
        self.decoder = _ResidualMLP(cond_dim + c.z_dim, c.dec_hidden, c.n_frames * c.param_dim, c.dec_layers)
        nn.init.zeros_(self.decoder.out.weight)
        nn.init.zeros_(self.decoder.out.bias)

    def _conditions(self, labels: torch.Tensor, styles: torch.Tensor) -> torch.Tensor:
        return torch.cat([self.label_embedding(labels), self.style_embedding(styles)], dim=-1)

    def encode(self, frames: torch.Tensor, labels: torch.Tensor, styles: torch.Tensor):
        """frames (B, n_seed + n_future, frame_dim) normalised -> (mu, logvar), each (B, z_dim)."""
        x = torch.cat([frames.flatten(1), self._conditions(labels, styles)], dim=-1)
        mu, logvar = self.encoder(x).chunk(2, dim=-1)
        return mu, logvar.clamp(-10.0, 6.0)

    def decode(self, seed: torch.Tensor, z: torch.Tensor, labels: torch.Tensor,
               styles: torch.Tensor, last_seed_params: torch.Tensor) -> torch.Tensor:
        """seed (B, n_seed, frame_dim) normalised, z (B, z_dim), last_seed_params (B, param_dim)
        normalised -> decoded parameters (B, n_seed + n_future, param_dim), normalised."""
        c = self.config
        x = torch.cat([seed.flatten(1), self._conditions(labels, styles), z], dim=-1)
        residual = self.decoder(x).view(-1, c.n_frames, c.param_dim)
        return last_seed_params[:, None, :] + residual

    @staticmethod
    def kl_divergence(mu: torch.Tensor, logvar: torch.Tensor) -> torch.Tensor:
        """KL(q || N(0, I)) per sample and latent dimension, (B, z_dim)."""
        return 0.5 * (mu.pow(2) + logvar.exp() - 1.0 - logvar)
