"""The fast action head (``expert="mlp"``): flow matching over the whole chunk with an MLP
whose conditioning is a small vector, and the vision-language summaries that feed it.

Why an MLP and not the DiT: the feedback law a walking humanoid needs is learned from
millions of samples (the probe's head saw 6.4M), and on 2 CPU cores the DiT sees ~150
samples/s where this head sees thousands (``benchmarks/vla_speed.py``).

Why a *small* conditioning vector: each training episode has its own phrasing and
scene, so wide vision-language features name the episode and the head memorises
episodes instead of learning the correction from the state (it fell in every episode
of the probe; ``benchmarks/results/vla_probe.md``). The head reads

- the state (normalised, or the clone's hand-made features: ``state_encoding``),
- the tags' numbers as plain values and presence flags (Fourier features optional),
- and, by ``vl_path``, a vision-language summary: ``wide`` (concatenated as it is),
  ``narrow`` (a few attention-pooled dimensions with dropout, concatenated) or
  ``gated`` (the narrow summary added to every layer through a tanh gate that starts
  at zero, is penalised, and stays shut while the state path learns first) or
  ``variational`` (the narrow summary as a Gaussian sample whose nats the loss pays for:
  a variational information bottleneck, Alemi et al. 2017) or ``task`` (vision and
  language only as an estimate of the goal's offset, regressed on the full state's and
  cross-fitted over the training plans: ``TaskEstimator``).

By default the conditioning enters by concatenation at the input only (``film="none"``:
the plain MLP over [noisy chunk, time, conditioning], the prototype that walked: 20/20 on
the probe). ``film`` can add one FiLM modulation shared by every layer (FLOWER's global
AdaLN; Diffusion Policy's FiLM), from the flow time or from [time, conditioning],
zero-initialised; the latter let the state reshape every layer and the head fitted the
training episodes instead of the feedback law (5/20, 9 falls;
``benchmarks/results/vla_probe.md``).
"""

from __future__ import annotations

import torch
from torch import Tensor, nn

from wolfvla.policy.vla.configuration_wolfvla import TASK_FRAMES
from wolfvla.policy.vla.networks import sinusoidal

TIME_DIM = 64
WIDE_VISION_DIM = 128


def masked_mean(tokens: Tensor, mask: Tensor) -> Tensor:
    """[B, L, D] tokens averaged over their real positions -> [B, D]."""
    weights = mask.float()[..., None]
    return (tokens * weights).sum(1) / weights.sum(1).clamp(min=1.0)


class AttentionPool(nn.Module):
    """A learned query's softmax over the valid tokens, then a projection to ``width``.
    (MiniLM's last hidden states are layer-normalised already: no norm of its own.)"""

    def __init__(self, dim: int, width: int):
        super().__init__()
        self.score = nn.Linear(dim, 1)
        self.project = nn.Linear(dim, width)

    def forward(self, tokens: Tensor, mask: Tensor) -> Tensor:
        scores = self.score(tokens)[..., 0].masked_fill(~mask, float("-inf"))
        weights = torch.softmax(scores, dim=-1).nan_to_num(0.0)  # a text with no token reads zero
        return self.project(torch.einsum("bl,bld->bd", weights, tokens))


def gaussian_parts(summary: Tensor, width: int) -> tuple[Tensor, Tensor]:
    """[B, P * 2w] laid out as (mean w, log-variance w) per part (the words, each frame)
    -> two [B, P * w] (the log-variance clamped to [-10, 4] so that a sample stays finite)."""
    halves = summary.unflatten(-1, (-1, 2, width))
    return halves[:, :, 0].flatten(1), halves[:, :, 1].clamp(-10.0, 4.0).flatten(1)


class VisionLanguageSummary(nn.Module):
    """[B, D] from pooled vision [B, F, C] (None without the camera) and language token
    states [B, L, 384] with their mask."""

    def __init__(self, mode: str, vision_channels: int | None, frames: int, language_dim: int, width: int,
                 dropout: float):
        super().__init__()
        self.mode, self.width = mode, width
        self.frames = frames if vision_channels else 0
        if mode == "wide":
            self.vision = nn.Linear(vision_channels, WIDE_VISION_DIM) if vision_channels else None
            self.language = None
            self.dim = language_dim + WIDE_VISION_DIM * self.frames
        else:
            # variational: each part gives a mean and a log-variance per dimension
            out = 2 * width if mode == "variational" else width
            self.vision = nn.Sequential(nn.LayerNorm(vision_channels), nn.Linear(vision_channels, out)) \
                if vision_channels else None
            self.language = AttentionPool(language_dim, out)
            self.dim = width * (1 + self.frames)
        self.dropout = nn.Dropout(dropout) if mode == "narrow" else nn.Identity()  # the gated path builds it narrow

    def forward(self, vision: Tensor | None, language: Tensor,
                language_mask: Tensor) -> tuple[Tensor, Tensor | None]:
        """(summary [B, D], the nats it carries per sample [B] for ``variational``, else None)."""
        words = masked_mean(language, language_mask) if self.language is None else \
            self.language(language, language_mask)
        parts = [words]
        if self.vision is not None:
            parts.append(self.vision(vision).flatten(1))
        summary = torch.cat(parts, dim=-1)
        if self.mode != "variational":
            return self.dropout(summary), None
        mean, log_var = gaussian_parts(summary, self.width)
        nats = 0.5 * (mean ** 2 + log_var.exp() - 1.0 - log_var).sum(-1)
        if self.training:
            return mean + torch.randn_like(mean) * (0.5 * log_var).exp(), nats
        return mean, nats


TASK_DIM = 4  # the goal's offset in the base frame (x, y) and the heading error's sine and cosine
TASK_PROJECTION = 32
POSE_DIM = 7  # the full state's world pose: x, y, z and the quaternion (x, y, z, w)
POLAR_DIM = 3  # frame="polar": the goal's range, bearing and heading in the world frame


class TaskEstimator(nn.Module):
    """``vl_path="task"``: vision and language reach the head only as an estimate of how far
    the task still is (``TASK_DIM`` values, standardised), learnt by regression on what the
    full state says in training (``processor_clone.goal_in_base_frame``). The head cannot
    read an episode's name from four numbers that must predict the goal, and with the world
    pose gone (``--state proprio``) the estimate is the only word on progress. With
    ``families`` it also classifies the task's family (``task_family``): its probabilities
    follow the goal in what the head reads (``dim`` values).

    Inputs: each refresh frame's pooled cells (LayerNorm, projected), the instruction's
    masked-mean token states (projected) and the tags' numbers (standardised as the head's).
    Trained apart from the head (``task_path.fit_task_path``): the head's loss never shapes it.

    ``frame="world"`` or ``"polar"``: the network says where the goal is in the world frame
    the episode starts in (a constant of the episode), and the state's own pose (x, y and the
    yaw of its quaternion, the first 7 of the full state) moves it into the base frame, as
    ``processor_clone.goal_in_base_frame`` does: the rotation is geometry, not learnt.
    ``world`` gives the goal as [x, y, sin, cos of the heading]; ``polar`` as its range,
    bearing and heading (radians), whose Cartesian form is then computed: a tag's numbers
    are a range and an angle, so each is then a linear function of one number (the words
    telling which, and its side), where ``x = r cos(theta)`` is a curve that an MLP fitted on
    twenty walk-around plans carries badly to an unseen one (cross-fitted on `small`:
    walk-around's goal missed by 1.03 m in ``world``). The training statistics that undo the
    state's normalisation and standardise the output travel as buffers (``set_statistics``).
    """

    def __init__(self, vision_channels: int | None, frames: int, language_dim: int, numeric_dim: int,
                 width: int, state_dim: int = 0, frame: str = "base", vision_width: int = TASK_PROJECTION,
                 vision_dropout: float = 0.0, words_width: int = TASK_PROJECTION, families: int = 0):
        super().__init__()
        if frame not in TASK_FRAMES:
            raise ValueError(f"frame must be one of {TASK_FRAMES}, got {frame!r}")
        self.arguments = (vision_channels, frames, language_dim, numeric_dim, width, state_dim, frame, vision_width,
                          vision_dropout, words_width, families)  # a fresh twin's
        self.reads_state, self.frame, self.families = bool(state_dim), frame, families
        for name, size in (("pose_mean", POSE_DIM), ("pose_std", POSE_DIM), ("target_mean", TASK_DIM),
                           ("target_std", TASK_DIM)):
            self.register_buffer(name, torch.zeros(size) if name.endswith("mean") else torch.ones(size))
        # each frame's 1280 pooled channels and the 384 word values projected to a few
        # first: the regression then costs a fifth of a full-width first layer. The vision's
        # projection can be narrower, its channels dropped out in fitting (vision_width,
        # vision_dropout): a wide view of the scene lets the fit recognise a training plan
        self.vision = nn.Sequential(nn.LayerNorm(vision_channels), nn.Dropout(vision_dropout),
                                    nn.Linear(vision_channels, vision_width)) if vision_channels else None
        # the words, too, projected to a few (words_width): they must say which task the tags'
        # numbers belong to, and 32 values of them let the fit tell a training plan's sentence
        # from another's and learn its goal by heart instead of reading the numbers
        self.words = nn.Linear(language_dim, words_width)
        inputs = words_width + (vision_width * frames if vision_channels else 0) + numeric_dim + state_dim
        self.net = nn.Sequential(nn.Linear(inputs, width), nn.ReLU(), nn.Linear(width, width), nn.ReLU(),
                                 nn.Linear(width, (POLAR_DIM if frame == "polar" else TASK_DIM) + families))

    @property
    def needs_state(self) -> bool:
        """Whether ``from_pooled`` needs the state (to read it, or to move the goal by its pose)."""
        return self.reads_state or self.frame != "base"

    def set_statistics(self, pose_mean: Tensor, pose_std: Tensor, target_mean: Tensor, target_std: Tensor) -> None:
        """Training's: the normaliser's mean and scale of the state's first 7 (x, y, z and the
        quaternion) and the targets' mean and spread (the world and polar frames read them)."""
        with torch.no_grad():
            for buffer, value in ((self.pose_mean, pose_mean), (self.pose_std, pose_std),
                                  (self.target_mean, target_mean), (self.target_std, target_std)):
                buffer.copy_(torch.as_tensor(value, dtype=buffer.dtype))

    @property
    def dim(self) -> int:
        """What the head reads: the goal's ``TASK_DIM`` and the family's probabilities."""
        return TASK_DIM + self.families

    def from_pooled(self, vision: Tensor | None, words: Tensor, numeric: Tensor | None,
                    state: Tensor | None = None) -> Tensor:
        """The estimate (standardised) from the words already averaged ([B, 384]: fitting reads
        them per text); ``state`` (normalised) when ``needs_state``. With ``families`` the
        family's probabilities follow the goal ([B, 4 + families])."""
        goal, logits = self.parts(vision, words, numeric, state)
        return goal if logits is None else torch.cat([goal, logits.softmax(-1)], dim=-1)

    def parts(self, vision: Tensor | None, words: Tensor, numeric: Tensor | None,
              state: Tensor | None = None) -> tuple[Tensor, Tensor | None]:
        """The goal's estimate (standardised, [B, 4]) and the family's logits ([B, families],
        None without them): what fitting scores, by squared error and cross-entropy."""
        if self.needs_state and state is None:
            raise ValueError(f"this task estimator reads the state (task_state=True or frame={self.frame!r}): pass it")
        parts = [self.words(words)]
        if self.vision is not None:
            parts.append(self.vision(vision).flatten(1))
        if numeric is not None:
            parts.append(numeric)
        if self.reads_state:
            parts.append(state.float())
        out = self.net(torch.cat(parts, dim=-1))
        out, logits = (out[:, :-self.families], out[:, -self.families:]) if self.families else (out, None)
        if self.frame == "base":
            return out, logits
        if self.frame == "polar":
            out = cartesian_goal(out)
        return (self.into_base_frame(out, state.float()) - self.target_mean) / self.target_std, logits

    def into_base_frame(self, goal: Tensor, state: Tensor) -> Tensor:
        """[B, 4] world-frame goals (x, y, sin, cos of the heading) as the base frame of each
        (normalised) state sees them: offset (x, y) and the heading error's sine and cosine."""
        pose = state[:, :POSE_DIM] * self.pose_std + self.pose_mean
        qx, qy, qz, qw = pose[:, 3], pose[:, 4], pose[:, 5], pose[:, 6]
        yaw = torch.atan2(2 * (qw * qz + qx * qy), 1 - 2 * (qy * qy + qz * qz))
        c, s = torch.cos(yaw), torch.sin(yaw)
        dx, dy = goal[:, 0] - pose[:, 0], goal[:, 1] - pose[:, 1]
        sin_goal, cos_goal = goal[:, 2], goal[:, 3]
        return torch.stack([c * dx + s * dy, -s * dx + c * dy, sin_goal * c - cos_goal * s,
                            cos_goal * c + sin_goal * s], dim=-1)


def cartesian_goal(polar: Tensor) -> Tensor:
    """[B, 3] goals as (range before a softplus, bearing, heading) -> [B, 4] (x, y, sin, cos of
    the heading). The softplus keeps the range positive: with a signed range the fit took
    (-r, bearing - pi) for the walk-arounds behind the robot and (r, bearing) for those ahead,
    exact on the training plans and a jump at 90 degrees between them (cross-fitted on
    `small` with the camera off, walk-around's goal still missed by 1.04 m)."""
    raw_range, bearing, heading = polar.unbind(-1)
    r = nn.functional.softplus(raw_range)
    return torch.stack([r * torch.cos(bearing), r * torch.sin(bearing), torch.sin(heading), torch.cos(heading)], -1)


class FlowMLP(nn.Module):
    """Velocity (or, for the regression head, the actions) [B, H, A] of a noisy chunk."""

    def __init__(self, action_dim: int, horizon: int, condition_dim: int, summary_dim: int, width: int,
                 layers: int, gated: bool, film: str = "none"):
        super().__init__()
        self.horizon, self.action_dim, self.gated, self.film_mode = horizon, action_dim, gated, film
        concat = 0 if gated else summary_dim
        inputs = TIME_DIM + condition_dim + concat
        sizes = [horizon * action_dim + inputs] + [width] * layers
        self.linears = nn.ModuleList(nn.Linear(a, b) for a, b in zip(sizes[:-1], sizes[1:]))
        # global: one scale and shift for every layer, from the time alone or time and conditioning
        self.film = None if film == "none" else nn.Linear(TIME_DIM if film == "time" else inputs, 2 * width)
        if self.film is not None:
            nn.init.zeros_(self.film.weight)
            nn.init.zeros_(self.film.bias)
        if gated and summary_dim:
            self.summary_in = nn.ModuleList(nn.Linear(summary_dim, width) for _ in range(layers))
            self.gates = nn.Parameter(torch.zeros(layers))
        else:
            self.summary_in, self.gates = None, None
        self.out = nn.Linear(width, horizon * action_dim)

    def gate_values(self) -> Tensor | None:
        return None if self.gates is None else torch.tanh(self.gates)

    def forward(self, noisy: Tensor, tau: Tensor, condition: Tensor, summary: Tensor | None,
                summary_open: bool = True) -> Tensor:
        b = noisy.shape[0]
        pieces = [sinusoidal(tau, TIME_DIM), condition]
        if summary is not None and not self.gated:
            pieces.append(summary)
        inputs = torch.cat(pieces, dim=-1)
        h = torch.cat([noisy.reshape(b, -1), inputs], dim=-1)
        gates = self.gate_values() if (self.summary_in is not None and summary is not None and summary_open) \
            else None
        scale = shift = None
        if self.film is not None:
            scale, shift = self.film(pieces[0] if self.film_mode == "time" else inputs).chunk(2, dim=-1)
            scale = 1 + scale
        for i, linear in enumerate(self.linears):
            h = linear(h)
            if scale is not None:
                h = h * scale + shift
            if gates is not None:
                h = h + gates[i] * self.summary_in[i](summary)
            h = torch.relu(h)
        return self.out(h).view(b, self.horizon, self.action_dim)
