"""WOLF-VLA as a LeRobot policy: frozen E_vis and E_lang, and a trained action expert,
either the fast flow-matching MLP (``expert="mlp"``, the CPU default, ``fast_head.py``)
or GR00T's layout, a VL adapter and a DiT (``expert="dit"``, ``networks.py``).

The frozen encoders are held outside the module tree: they are not saved in
``model.safetensors`` (they come from their wheels, fingerprinted) and the optimiser
never sees them. Training reads their outputs from the feature cache
(``vision_features``, ``language_states``, ``language_mask`` in the batch); a raw
LeRobot batch (images, ``task`` strings), as lerobot-train gives it, is encoded on the fly.

Closed loop at 33 Hz runs at two rates as GR00T does: the vision-language part is
refreshed every ``vl_refresh_every`` steps, the state and the action expert run every
step, and the first action of each chunk is applied (``n_action_steps = 1``).
"""

from __future__ import annotations

from collections import deque

import numpy as np
import torch
from torch import Tensor

from lerobot.policies.pretrained import PreTrainedPolicy
from lerobot.utils.constants import ACTION, OBS_STATE

from wolfvla.policy.vla import flow
from wolfvla.robot.rh5_constants import CONTROL_PERIOD_S
from wolfvla.policy.vla.configuration_wolfvla import ENCODED_STATES, WolfVLAConfig
from wolfvla.policy.vla.fast_head import FlowMLP, TaskEstimator, VisionLanguageSummary, masked_mean
from wolfvla.policy.vla.networks import ActionExpert, VisionLanguageTokens

VISION_CHANNELS, LANGUAGE_DIM = 1280, 384
# batch keys the feature cache provides in place of raw images and task strings
VISION_FEATURES, LANGUAGE_STATES, LANGUAGE_MASK, NUMERIC_TAGS, CLONE_FEATURES = (
    "vision_features", "language_states", "language_mask", "numeric_tags", "clone_features")
TASK_ESTIMATE = "task_estimate"  # vl_path=task: the cross-fitted estimate a training sample reads
CLOCK = "clock"  # clock=True: seconds since the episode's start / CLOCK_SCALE_S, per sample [B, 1]
CLOCK_SCALE_S = 10.0  # a 20 s episode's clock ends near 2, about the scale of the standardised state
LOWEST_HEIGHT = "lowest_height"  # lowest_height=True: the base's drop from its start to its lowest so far [B, 1]
BASE_HEIGHT = 2  # the full state's base z (q's third value)


def require_full_state(state_dim: int, why: str, remedy: str = "") -> None:
    """ValueError unless the state is the full one (q, v with the world pose): ``why`` names
    the setting that reads it."""
    from wolfvla.robot.state import state_dim as state_dimension

    if state_dim != state_dimension("full"):
        raise ValueError(f"{why}: it needs the full state ({state_dimension('full')} values), this one has "
                         f"{state_dim}" + (f": {remedy}" if remedy else ""))


def vision_cells(image_size: int) -> int:
    """Cells of EfficientNet's last feature map (stride 32): 49 at 224 px."""
    return (-(-image_size // 32)) ** 2


class FrozenEncoders:
    """E_vis and E_lang, loaded on first use (training from the cache never loads E_vis)."""

    def __init__(self, device: str):
        self.device = device
        self._vision = self._language = None

    @property
    def vision(self):
        if self._vision is None:
            from wolfvla.policy.vla.vision import load_efficientnet_lite0
            with torch.random.fork_rng():  # loading must not move the flow noise's RNG
                self._vision = load_efficientnet_lite0(frozen=True).to(self.device)
        return self._vision

    @property
    def language(self):
        if self._language is None:
            from wolfvla.policy.vla.language import load_language_encoder
            with torch.random.fork_rng():
                self._language = load_language_encoder().to(self.device)
        return self._language


def numeric_tag_tokens(texts: list[str], frequencies: int) -> Tensor:
    """[B, 4, 2 + 2 frequencies]: presence, plain value and Fourier features of each tag number."""
    from wolfvla.policy.vla.language import numeric_tag_features

    return numeric_tag_features(texts, frequencies)


def clone_features(raw_states: np.ndarray, texts: list[str]) -> np.ndarray:
    """The clone's hand-made inputs (base-frame state, goal parsed from the tags), one row
    per state and its instruction (``state_encoding="clone"``)."""
    from wolfvla.policy.clone.processor_clone import Goal, features

    return np.concatenate([features(s, Goal.from_instruction(t)) for s, t in zip(raw_states, texts)])


def encoded_state(raw_states: np.ndarray, texts: list[str] | None, encoding: str) -> np.ndarray:
    """What ``state_encoding`` feeds the fast head in place of the normalised state, computed
    from the raw full state: ``clone``, the clone's features; ``body``, the state without the
    world pose (``processor_clone.body_state``: the task reaches the head only through the
    estimate and the tags' numbers, as the clone's goal reaches the clone); ``body_family``,
    the clone's features without the goal's offset (the body's state, the goal height and
    the family one-hot parsed from the words). ``texts`` (the instructions) may be None for
    ``body``, which reads none."""
    if encoding == "clone":
        return clone_features(raw_states, texts)
    if encoding == "body":
        from wolfvla.policy.clone.processor_clone import body_state

        return body_state(raw_states)
    if encoding == "body_family":
        from wolfvla.policy.clone.processor_clone import GOAL_OFFSET

        return np.delete(clone_features(raw_states, texts), GOAL_OFFSET, axis=1)
    raise ValueError(f"state_encoding {encoding!r} is read as it is observed, not encoded")


def encoded_state_dim(encoding: str) -> int:
    return encoded_state(np.eye(1, 63, 6), ["Walk forward."], encoding).shape[1]


def goal_offsets(raw_states: np.ndarray, texts: list[str]) -> np.ndarray:
    """[N, 4] what the full state says of how far each state's task still is (the goal's
    offset in the base frame and the heading error; ``vl_path="task"``'s regression target)."""
    from wolfvla.policy.clone.processor_clone import Goal, goal_in_base_frame

    goals = {t: Goal.from_instruction(t) for t in dict.fromkeys(texts)}
    return np.concatenate([goal_in_base_frame(s, goals[t]) for s, t in zip(raw_states, texts)]).astype(np.float32)


class WolfVLAPolicy(PreTrainedPolicy):
    config_class = WolfVLAConfig
    name = "wolfvla"

    def __init__(self, config: WolfVLAConfig, **kwargs):
        super().__init__(config)
        config.validate_features()
        self.config = config
        state_dim = config.robot_state_feature.shape[0]
        action_dim = config.action_feature.shape[0]
        numeric_dim = 2 * config.numeric_tag_frequencies + 2 if config.numeric_tags else None
        self.summary = self.task = None  # the fast head's VL summary or task estimator, when it has one
        if config.expert == "dit":
            self.vl = VisionLanguageTokens(
                config.hidden_dim, VISION_CHANNELS, vision_cells(config.image_size), len(config.frame_offsets),
                LANGUAGE_DIM, numeric_dim, config.num_heads, config.adapter_layers, config.feedforward_mult,
                config.dropout)
            self.expert = ActionExpert(config.hidden_dim, action_dim, state_dim, config.chunk_size,
                                       config.num_heads, config.expert_layers, config.feedforward_mult,
                                       config.dropout, state_in_adaln=config.state_conditioning == "token+adaln")
        else:
            self._build_fast_head(state_dim, action_dim, numeric_dim)
        self.vl_open = True  # the gated VL summary; training shuts it while the state path learns first
        self.encoders = FrozenEncoders(config.device or "cpu")
        self._language_cache: dict[str, tuple[Tensor, Tensor]] = {}
        self._numeric_cache: dict[str, Tensor] = {}
        self.reset()

    def _build_fast_head(self, state_dim: int, action_dim: int, numeric_dim: int | None) -> None:
        config = self.config
        if config.state_encoding in ENCODED_STATES:
            # the clone's features (or the body's state) are computed from the raw state: the
            # normaliser's statistics and the features' own travel in model.safetensors (set by
            # training; named clone_* for either)
            condition = encoded_state_dim(config.state_encoding)
            for name, size in (("state_mean", state_dim), ("state_std", state_dim), ("clone_mean", condition),
                               ("clone_std", condition)):
                self.register_buffer(name, torch.zeros(size) if name.endswith("mean") else torch.ones(size))
        else:
            condition = state_dim
        condition += int(config.clock)
        if config.lowest_height:
            require_full_state(state_dim, "lowest_height reads the base's height from the state")
            condition += 1
        if numeric_dim:
            # standardised like the state (training sets them): scaled to [-1, 1] alone, a
            # distance varies by ~0.1 over the training plans and the head reads the
            # Fourier features instead, which do not interpolate (the probe: 2/20)
            self.register_buffer("numeric_mean", torch.zeros(4 * numeric_dim))
            self.register_buffer("numeric_std", torch.ones(4 * numeric_dim))
            condition += 4 * numeric_dim
            if not config.head_dist_numbers:  # the DIST fields' values zeroed, their presence flags and HEIGHT kept
                from wolfvla.policy.vla.language import NUMERIC_FIELDS

                mask = torch.ones(4, numeric_dim)
                mask[[NUMERIC_FIELDS.index(f) for f in NUMERIC_FIELDS if f != "height"], 1:] = 0.0
                self.register_buffer("head_numeric_mask", mask.flatten(), persistent=False)
        if config.vl_path == "task":
            if config.task_frame != "base":
                require_full_state(state_dim, f"task_frame={config.task_frame!r} moves the goal by the state's world "
                                              "pose", "set task_frame='base'")
            from wolfvla.policy.clone.processor_clone import FAMILIES

            self.task = TaskEstimator(VISION_CHANNELS if config.uses_images else None, len(config.frame_offsets),
                                      LANGUAGE_DIM, 4 * numeric_dim if numeric_dim else 0, config.task_width,
                                      state_dim if config.task_state else 0, config.task_frame,
                                      config.task_vision_width, config.task_vision_dropout, config.task_words_width,
                                      len(FAMILIES) if config.task_family else 0)
        elif config.vl_path != "none":
            self.summary = VisionLanguageSummary(config.vl_path if config.vl_path in ("wide", "variational")
                                                 else "narrow",
                                                 VISION_CHANNELS if config.uses_images else None,
                                                 len(config.frame_offsets), LANGUAGE_DIM, config.vl_width,
                                                 config.vl_dropout)
        summary_dim = self.summary.dim if self.summary else self.task.dim if self.task else 0
        self.head = FlowMLP(action_dim, config.chunk_size, condition, summary_dim,
                            config.mlp_width, config.mlp_layers, gated=config.vl_path == "gated", film=config.film)

    def set_numeric_statistics(self, mean: np.ndarray, std: np.ndarray) -> None:
        """Training's statistics of the flattened tag-number features (saved with the weights)."""
        with torch.no_grad():
            self.numeric_mean.copy_(torch.as_tensor(mean))
            self.numeric_std.copy_(torch.as_tensor(std))

    def set_clone_statistics(self, state_stats: dict, feature_mean: np.ndarray, feature_std: np.ndarray) -> None:
        """Training's normaliser statistics for an encoded state (``clone``, ``body``; saved with the weights)."""
        with torch.no_grad():
            self.state_mean.copy_(state_stats["mean"])
            self.state_std.copy_(state_stats["std"])
            self.clone_mean.copy_(torch.as_tensor(feature_mean))
            self.clone_std.copy_(torch.as_tensor(feature_std))

    # -- LeRobot's interface -----------------------------------------------------------
    def get_optim_params(self):
        return self.parameters()

    def reset(self):
        """Start of an episode: the VL tokens, frame history and action queue are cleared."""
        self._step = self._refreshed_at = 0
        self._start_height = self._lowest_height = None  # lowest_height: the base's z at the start, its minimum
        self._context = self._task_inputs = None  # task_state: the last refresh's vision and words
        self._frames: deque = deque(maxlen=self.config.vision_history * self.config.vision_history_gap + 1)
        self._queue: deque = deque()
        self._ensemble: deque = deque(maxlen=self.config.chunk_size)

    def forward(self, batch: dict) -> tuple[Tensor, dict]:
        """Flow-matching (or regression) loss of a batch, padded chunk steps masked out
        (plus the gate penalty of a gated VL summary, or the price of a variational one's nats)."""
        context = self.vision_language(batch)
        condition = self._condition(batch)
        actions = batch[ACTION]
        if self.config.head == "flow":
            tau = flow.sample_time(actions.shape[0], self.config.time_schedule, self.config.time_beta_alpha,
                                   self.config.time_beta_beta, self.config.time_max, device=actions.device)
            noisy, target = flow.interpolate(actions, torch.randn_like(actions), tau)
        else:
            tau = torch.zeros(actions.shape[0], device=actions.device)
            noisy, target = torch.zeros_like(actions), actions
        error = ((self._velocity(noisy, tau, condition, context) - target) ** 2).mean(-1)
        valid = ~batch["action_is_pad"] if "action_is_pad" in batch else torch.ones_like(error, dtype=torch.bool)
        loss = (error * valid).sum() / valid.sum().clamp(min=1)
        info = {"loss": loss.item()}
        gates = self.head.gate_values() if self.config.expert == "mlp" else None
        if gates is not None and self.vl_open:
            loss = loss + self.config.vl_gate_penalty * (gates ** 2).sum()
            info["gate"] = gates.abs().max().item()
        if self.config.expert == "mlp" and context[1] is not None:
            nats = context[1].mean()
            loss = loss + self.config.vl_information_cost * nats.clamp(min=self.config.vl_free_nats)
            info["vl_nats"] = nats.item()
        return loss, info

    @torch.no_grad()
    def predict_action_chunk(self, batch: dict, **kwargs) -> Tensor:
        """A normalised chunk [B, H, A] for the batch's observation (fresh VL context)."""
        return self._sample(self._condition(batch), self.vision_language(batch))

    @torch.no_grad()
    def select_action(self, batch: dict, **kwargs) -> Tensor:
        """The action for this control step [B, A] (normalised; the postprocessor scales it)."""
        if self.config.lowest_height:  # every step, queued or not: the memory may not miss a dip
            self._track_height(batch)
        if self.config.temporal_ensemble_coeff is None and self._queue:
            self._step += 1
            return self._queue.popleft()
        if self._context is None or self._step - self._refreshed_at >= self.config.vl_refresh_every:
            self._context = self.vision_language(batch, history=self._frames)
            self._refreshed_at = self._step
        elif self._task_inputs is not None:  # task_state, world or polar frame: it follows the state
            self._context = (self._estimate(*self._task_inputs, batch), None)
        condition = self._condition(batch)  # its clock (clock=True): the steps since reset, before this one
        self._step += 1
        chunk = self._sample(condition, self._context)
        if self.config.temporal_ensemble_coeff is not None:
            return self._ensembled(chunk)
        self._queue = deque(chunk[:, i] for i in range(self.config.n_action_steps))
        return self._queue.popleft()

    # -- pieces ------------------------------------------------------------------------------
    def _state(self, batch: dict) -> Tensor:
        state = batch[OBS_STATE]
        return state[:, -1] if state.dim() == 3 else state

    def _condition(self, batch: dict) -> Tensor:
        """What the expert reads every step: the DiT's state token, or the MLP's
        conditioning vector (state or clone features, and the tags' numbers)."""
        state = self._state(batch)
        if self.config.expert == "dit":
            return self.expert.state_token(state)
        if self.config.clock:  # a batch without it (closed loop): this episode's steps so far
            clock = batch.get(CLOCK)
            clock = self._clock(self._step, len(state)) if clock is None else clock
        if self.config.state_encoding in ENCODED_STATES:
            features = batch.get(CLONE_FEATURES)
            if features is None:
                raw = (state * self.state_std + self.state_mean).cpu().numpy()
                texts = None if self.config.state_encoding == "body" else list(batch["task"])  # body: no words
                features = torch.from_numpy(encoded_state(raw, texts, self.config.state_encoding)).to(state.device)
            state = (features - self.clone_mean) / self.clone_std
        if self.config.clock:
            state = torch.cat([state, clock.to(device=state.device, dtype=state.dtype).reshape(-1, 1)], dim=-1)
        if self.config.lowest_height:
            state = torch.cat([state, self._height_drop(batch).to(device=state.device, dtype=state.dtype)], dim=-1)
        if not self.config.numeric_tags:
            return state
        numeric = (self._numeric(batch).flatten(1).to(state.dtype) - self.numeric_mean) / self.numeric_std
        if not self.config.head_dist_numbers:
            numeric = numeric * self.head_numeric_mask.to(numeric.dtype)
        return torch.cat([state, numeric], dim=-1)

    def _track_height(self, batch: dict) -> None:
        """Closed loop: remember the base's (normalised) height at the episode's first step and
        the lowest it has been since."""
        height = self._state(batch)[:, BASE_HEIGHT].detach().clone()
        if self._start_height is None:
            self._start_height = self._lowest_height = height
        else:
            self._lowest_height = torch.minimum(self._lowest_height, height)

    def _height_drop(self, batch: dict) -> Tensor:
        """[B, 1] how far the base has dropped below its start at most, in the state's
        standardised units: a training batch carries it, closed loop the policy's memory."""
        drop = batch.get(LOWEST_HEIGHT)
        if drop is not None:
            return drop.reshape(-1, 1)
        if self._start_height is None:
            self._track_height(batch)
        return (self._start_height - self._lowest_height).reshape(-1, 1)

    def _clock(self, steps: int, batch_size: int) -> Tensor:
        """The clock feature after ``steps`` control steps, for every row of a batch."""
        return torch.full((batch_size, 1), steps * CONTROL_PERIOD_S / CLOCK_SCALE_S)

    def _numeric(self, batch: dict) -> Tensor:
        numeric = batch.get(NUMERIC_TAGS)
        if numeric is not None:
            return numeric
        texts = list(batch["task"])
        for text in dict.fromkeys(texts):
            if text not in self._numeric_cache:
                self._numeric_cache[text] = numeric_tag_tokens([text], self.config.numeric_tag_frequencies)[0]
        return torch.stack([self._numeric_cache[t] for t in texts]).to(self._state(batch).device)

    def _velocity(self, noisy: Tensor, tau: Tensor, condition: Tensor, context: tuple) -> Tensor:
        if self.config.expert == "dit":
            return self.expert(noisy, tau, condition, *context)
        return self.head(noisy, tau, condition, context[0], self.vl_open)

    def _sample(self, condition: Tensor, context: tuple) -> Tensor:
        b = condition.shape[0]
        shape = (b, self.config.chunk_size, self.config.action_feature.shape[0])
        if self.config.head == "regression":
            zeros = torch.zeros(shape, device=condition.device)
            return self._velocity(zeros, torch.zeros(b, device=zeros.device), condition, context)
        start = torch.randn(shape, device=condition.device) if self.config.noise_start else \
            torch.zeros(shape, device=condition.device)
        return flow.euler_sample(lambda a, tau: self._velocity(a, tau, condition, context), start,
                                 self.config.num_inference_steps)

    def _ensembled(self, chunk: Tensor) -> Tensor:
        """ACT's temporal ensemble: every stored chunk's action for now, older ones weighted by
        exp(-coeff * i), i counted from the oldest."""
        self._ensemble.append(chunk)
        n = len(self._ensemble)
        actions = torch.stack([c[:, n - 1 - i] for i, c in enumerate(self._ensemble)])  # oldest first
        weights = torch.exp(-self.config.temporal_ensemble_coeff * torch.arange(n, dtype=chunk.dtype))
        return (actions * weights.view(-1, 1, 1)).sum(0) / weights.sum()

    def vision_language(self, batch: dict, history: deque | None = None) -> tuple:
        """The per-refresh context: the DiT's (VL tokens, mask), or the MLP's (summary, nats
        it carries per sample: None but for ``variational``) (both None without a VL path). From cached features when the batch has them, else from
        the encoders; ``history`` (closed loop) keeps this episode's refresh features."""
        if self.config.expert == "mlp" and self.summary is None and self.task is None:
            return (None, None)
        if self.task is not None and TASK_ESTIMATE in batch:  # training: the cross-fitted estimate
            return (batch[TASK_ESTIMATE], None)
        vision = batch.get(VISION_FEATURES)
        if vision is None and self.config.uses_images:
            vision = self._encode_frames(batch[self.config.image_key], history)
        if LANGUAGE_STATES in batch:
            language, language_mask = batch[LANGUAGE_STATES], batch[LANGUAGE_MASK]
        else:
            language, language_mask = self._encode_language(list(batch["task"]))
        if self.config.expert == "mlp":
            if vision is not None and vision.dim() == 5:  # [B, F, C, h, w] maps -> pooled cells
                vision = vision.float().mean(dim=(-2, -1))
            if self.task is not None:
                return (self.estimate_task(vision, language, language_mask, batch), None)
            return self.summary(vision.float() if vision is not None else None, language.float(),
                                language_mask.bool())
        numeric = self._numeric(batch) if self.config.numeric_tags else None
        return self.vl(vision.float() if vision is not None else None, language.float(), language_mask.bool(),
                       numeric)

    def estimate_task(self, vision: Tensor | None, language: Tensor, language_mask: Tensor, batch: dict) -> Tensor:
        """``vl_path="task"``: the estimator's [B, 4] (standardised; then, with ``task_family``,
        the family's probabilities) from pooled vision [B, F, C],
        the instruction's token states, the tags' numbers standardised as the head reads them
        (and, with ``task_state``, the state; the pooled vision and words are then kept for
        the steps until the next refresh)."""
        vision = vision.float() if vision is not None else None
        words = masked_mean(language.float(), language_mask.bool())
        if self.task.needs_state and not self.training:
            self._task_inputs = (vision, words)
        return self._estimate(vision, words, batch)

    def _estimate(self, vision: Tensor | None, words: Tensor, batch: dict) -> Tensor:
        numeric = None
        if self.config.numeric_tags:
            numeric = (self._numeric(batch).flatten(1).float() - self.numeric_mean) / self.numeric_std
        state = self._state(batch) if self.task.needs_state else None
        return self.task.from_pooled(vision, words, numeric, state)

    def _encode_frames(self, images: Tensor, history: deque | None) -> Tensor:
        """[B, F, C, h, w]: a stacked frame history (training) or this frame plus the buffered ones."""
        if images.dim() == 5:  # lerobot-train: the history comes stacked from the dataset
            b, f = images.shape[:2]
            return self.encoders.vision.forward_features(images.flatten(0, 1)).unflatten(0, (b, f))
        current = self.encoders.vision.forward_features(images)
        if history is None:
            return current[:, None].expand(-1, len(self.config.frame_offsets), -1, -1, -1)
        history.append(current)
        frames = [history[max(len(history) - 1 + off // self.config.vl_refresh_every, 0)]
                  for off in self.config.frame_offsets]
        return torch.stack(frames, dim=1)

    def _encode_language(self, texts: list[str]) -> tuple[Tensor, Tensor]:
        """Token states of each instruction, cached per distinct text (instructions repeat)."""
        missing = [t for t in dict.fromkeys(texts) if t not in self._language_cache]
        if missing:
            states, mask = self.encoders.language(missing)
            for i, text in enumerate(missing):
                n = int(mask[i].sum())
                self._language_cache[text] = (states[i, :n].detach(), mask[i, :n])
        rows = [self._language_cache[t] for t in texts]
        length = max(r[0].shape[0] for r in rows)
        states = torch.zeros(len(rows), length, LANGUAGE_DIM, device=rows[0][0].device)
        mask = torch.zeros(len(rows), length, dtype=torch.bool, device=states.device)
        for i, (s, _) in enumerate(rows):
            states[i, :s.shape[0]] = s
            mask[i, :s.shape[0]] = True
        return states, mask
