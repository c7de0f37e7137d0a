"""The trainable networks: token projections, the vision-language adapter and the DiT
action expert (GR00T N1.5's layout at CPU size).

Vision-language side: frozen encoder features -> linear projections with learned
position (2-D for the 7 x 7 map), frame and modality embeddings -> LayerNorm and a few
self-attention layers (the adapter). Action side: [state token, H action tokens], each
block AdaLN-modulated by the flow time; even blocks cross-attend to the VL tokens, odd
blocks self-attend (``interleave_self_attention``), then a modulated output layer.
"""

from __future__ import annotations

import math

import torch
from torch import Tensor, nn


def sinusoidal(t: Tensor, dim: int, scale: float = 1000.0) -> Tensor:
    """[B] scalars -> [B, dim] sin/cos features (the diffusion timestep embedding)."""
    half = dim // 2
    freqs = torch.exp(-math.log(10_000.0) * torch.arange(half, device=t.device, dtype=torch.float32) / half)
    angles = scale * t.float()[:, None] * freqs[None]
    return torch.cat([angles.sin(), angles.cos()], dim=-1)


class FeedForward(nn.Sequential):
    def __init__(self, dim: int, mult: int, dropout: float):
        super().__init__(nn.Linear(dim, mult * dim), nn.GELU(approximate="tanh"), nn.Dropout(dropout),
                         nn.Linear(mult * dim, dim))


class VisionLanguageTokens(nn.Module):
    """Projects frozen features to ``dim``-wide tokens and mixes them (the VL adapter).

    vision: [B, F, C, h, w] feature maps of F frames; language: [B, L, 384] token states
    with a padding mask; numeric (optional): [B, N, Fourier] tag-value features.
    """

    def __init__(self, dim: int, vision_channels: int, vision_cells: int, frames: int, language_dim: int,
                 numeric_dim: int | None, heads: int, layers: int, ff_mult: int, dropout: float):
        super().__init__()
        self.vision = nn.Linear(vision_channels, dim)
        self.vision_position = nn.Parameter(torch.randn(vision_cells, dim) * 0.02)
        self.frame_embedding = nn.Parameter(torch.randn(frames, dim) * 0.02)
        self.language = nn.Linear(language_dim, dim)
        self.modality = nn.Parameter(torch.randn(3, dim) * 0.02)
        self.numeric = nn.Linear(numeric_dim, dim) if numeric_dim else None
        self.norm = nn.LayerNorm(dim)
        layer = nn.TransformerEncoderLayer(dim, heads, ff_mult * dim, dropout, activation="gelu",
                                           batch_first=True, norm_first=True)
        self.adapter = nn.TransformerEncoder(layer, layers, enable_nested_tensor=False) if layers else None

    def forward(self, vision: Tensor | None, language: Tensor, language_mask: Tensor,
                numeric: Tensor | None = None) -> tuple[Tensor, Tensor]:
        """(tokens [B, T, dim], valid mask [B, T])."""
        parts, masks = [], []
        if vision is not None:
            b, f, c, h, w = vision.shape
            v = self.vision(vision.flatten(3).transpose(2, 3))  # [B, F, h*w, dim]
            v = v + self.vision_position[None, None] + self.frame_embedding[None, :, None] + self.modality[0]
            parts.append(v.reshape(b, f * h * w, -1))
            masks.append(torch.ones(b, f * h * w, dtype=torch.bool, device=v.device))
        parts.append(self.language(language) + self.modality[1])
        masks.append(language_mask)
        if self.numeric is not None and numeric is not None:
            parts.append(self.numeric(numeric) + self.modality[2])
            masks.append(torch.ones(numeric.shape[:2], dtype=torch.bool, device=numeric.device))
        tokens, mask = torch.cat(parts, dim=1), torch.cat(masks, dim=1)
        tokens = self.norm(tokens)
        if self.adapter is not None:
            tokens = self.adapter(tokens, src_key_padding_mask=~mask)
        return tokens, mask


class AdaLayerNorm(nn.Module):
    """LayerNorm whose scale and shift come from the flow-time embedding (DiT's AdaLN)."""

    def __init__(self, dim: int):
        super().__init__()
        self.norm = nn.LayerNorm(dim, elementwise_affine=False)
        self.modulation = nn.Sequential(nn.SiLU(), nn.Linear(dim, 2 * dim))
        nn.init.zeros_(self.modulation[1].weight)
        nn.init.zeros_(self.modulation[1].bias)

    def forward(self, x: Tensor, time: Tensor) -> Tensor:
        scale, shift = self.modulation(time)[:, None].chunk(2, dim=-1)
        return self.norm(x) * (1 + scale) + shift


class DiTBlock(nn.Module):
    def __init__(self, dim: int, heads: int, ff_mult: int, dropout: float, cross: bool):
        super().__init__()
        self.cross = cross
        self.norm1 = AdaLayerNorm(dim)
        self.attention = nn.MultiheadAttention(dim, heads, dropout=dropout, batch_first=True)
        self.norm2 = nn.LayerNorm(dim)
        self.feedforward = FeedForward(dim, ff_mult, dropout)

    def forward(self, x: Tensor, time: Tensor, context: Tensor, context_mask: Tensor) -> Tensor:
        h = self.norm1(x, time)
        if self.cross:
            h = self.attention(h, context, context, key_padding_mask=~context_mask, need_weights=False)[0]
        else:
            h = self.attention(h, h, h, need_weights=False)[0]
        x = x + h
        return x + self.feedforward(self.norm2(x))


class ActionExpert(nn.Module):
    """D_act: a DiT over [state token, H action tokens] conditioned on the flow time."""

    def __init__(self, dim: int, action_dim: int, state_dim: int, horizon: int, heads: int, layers: int,
                 ff_mult: int, dropout: float, state_in_adaln: bool = False):
        super().__init__()
        self.dim = dim
        # the state beside the flow time in every block's AdaLN (DiT's class-label route)
        self.state_condition = nn.Linear(dim, dim) if state_in_adaln else None
        self.state = nn.Sequential(nn.Linear(state_dim, dim), nn.SiLU(), nn.Linear(dim, dim))
        # GR00T's action encoder: W1(a) joined with the time features, W2, swish, W3
        self.action_in = nn.Linear(action_dim, dim)
        self.action_time = nn.Linear(2 * dim, dim)
        self.action_out_proj = nn.Linear(dim, dim)
        self.action_position = nn.Parameter(torch.randn(horizon, dim) * 0.02)
        self.time = nn.Sequential(nn.Linear(dim, dim), nn.SiLU(), nn.Linear(dim, dim))
        self.blocks = nn.ModuleList(DiTBlock(dim, heads, ff_mult, dropout, cross=(i % 2 == 0))
                                    for i in range(layers))
        self.norm_out = AdaLayerNorm(dim)
        self.decode = nn.Linear(dim, action_dim)

    def state_token(self, state: Tensor) -> Tensor:
        return self.state(state)[:, None]

    def forward(self, noisy_actions: Tensor, tau: Tensor, state_token: Tensor, context: Tensor,
                context_mask: Tensor) -> Tensor:
        """Velocity (or, for the regression head, the actions) [B, H, A]."""
        features = sinusoidal(tau, self.dim)
        time = self.time(features)
        if self.state_condition is not None:
            time = time + self.state_condition(state_token[:, 0])
        a = self.action_in(noisy_actions)
        a = torch.cat([a, features[:, None].expand(-1, a.shape[1], -1)], dim=-1)
        a = self.action_out_proj(nn.functional.silu(self.action_time(a))) + self.action_position[None]
        x = torch.cat([state_token, a], dim=1)
        for block in self.blocks:
            x = block(x, time, context, context_mask)
        return self.decode(self.norm_out(x, time)[:, 1:])
