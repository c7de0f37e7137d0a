"""Configuration of WOLF-VLA, registered with LeRobot as policy type ``wolfvla``.

The paper fine-tunes GR00T N1.5-3B (frozen vision-language backbone, trained action
expert). Offline on a CPU the package builds the same shape from encoders that ship in
PyPI wheels (EfficientNet-Lite0, all-MiniLM-L6-v2) and one of two action experts:

- ``expert="mlp"`` (the CPU default): an MLP over the action (one deterministic pass by
  default, flow matching over the whole chunk as ``head="flow"``), conditioned on a small
  vector (the state, the tags' numbers, and what vision and language say about the task)
  concatenated to its input. It trains at thousands of samples per second on one core
  (``benchmarks/vla_speed.py``), which is what the feedback law needs
  (``benchmarks/results/vla_probe.md``);
- ``expert="dit"``: GR00T's layout (a VL adapter, a DiT cross-attending to the VL
  tokens), the one a GPU would train; on 2 cores it sees ~150 samples/s.

The flow head's settings follow the paper and GR00T N1.5 where they are stated (K = 4 Euler
steps, Beta(1.5, 1) flow time). Three defaults depart from them, each measured closed loop on
`small` (``benchmarks/results/small/vla_small.md``): one action per query, not 16
(``chunk_size``); a regression head, not flow matching (``head``); and vision and language
reaching the head only as an estimate of where the goal is (``vl_path="task"``,
``task_frame="polar"``), not as features of the scene and the words. And the head reads
what the clone reads: the body's state without the world pose (``state_encoding="body"``),
of the tags only their presence flags and the HEIGHT value (``head_dist_numbers``), and the
exact goal in training (``task_training_estimate="labels"``): 84.1% over the seven tasks,
89.4% over the paper's four, three seeds (the clone 82.1 / 86.4).
The optimiser recipe is the paper's for the DiT and a from-scratch one for the MLP
(``optimizer_lr=None`` picks it).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from lerobot.configs import NormalizationMode, PreTrainedConfig
from lerobot.configs.types import FeatureType
from lerobot.optim import AdamWConfig
from lerobot.optim.schedulers import CosineDecayWithWarmupSchedulerConfig

EXPERTS = ("mlp", "dit")
HEADS = ("flow", "regression")
STATE_ENCODINGS = ("raw", "clone", "body", "body_family")
ENCODED_STATES = ("clone", "body", "body_family")  # computed from the raw full state (the rest is read as observed)
VL_PATHS = ("none", "wide", "narrow", "gated", "variational", "task")
TASK_FRAMES = ("base", "world", "polar")  # the task estimator's (fast_head.TaskEstimator)
TASK_TRAINING_ESTIMATES = ("cross_fitted", "labels")  # what the head reads as the estimate in training
FILMS = ("time+condition", "time", "none")
STATE_CONDITIONING = ("token", "token+adaln")
TIME_SCHEDULES = ("beta", "uniform")


@PreTrainedConfig.register_subclass("wolfvla")
@dataclass
class WolfVLAConfig(PreTrainedConfig):
    """chunk_size: actions predicted per query (H); 1 by default, where GR00T and the paper
    flow 16. Re-queried every step, the policy executes only the first action, and a loss over
    16 spends fifteen sixteenths of the head on future actions this state cannot predict (they
    follow the perturbations and contacts to come): on `small`, the clone's inputs through the
    flow head got 78.0% over the seven tasks with H = 1 and 23.4% with H = 16 (regression of
    the 16: 39.4%), the clone 75.3% (``benchmarks/results/small/vla_small.md``, the control
    rung taken apart). ``chunk_size=16`` gives GR00T's horizon (``wolfvla ablate --variants
    chunk16``). n_action_steps: how many are executed before re-querying (1: closed loop every
    30 ms step; a chunk run open loop falls, the actions being deltas from the measured
    joints: ``wolfvla ablate --variants chunk8``).
    vl_refresh_every: control steps between vision-language refreshes (m; GR00T's two rates).
    vision_history: earlier refresh frames fed beside the current one, spaced
    ``vision_history_gap`` refreshes apart (spatio-temporal tokens).
    head: ``regression`` (one deterministic pass; the default) or ``flow`` (flow matching, K
    Euler steps). With one action per query and the task estimate, regression got 79.5% over
    the seven tasks (two seeds, 420 episodes, ``regression_task_polar_narrow``); the flowing
    head with the variational summary (the default until 2026-12-24) 57.2% and regressing
    71.0%, and with the task estimate in the base frame (reading the state) flow 61.8% against
    regression's 74.6% (seed 0 each, ``benchmarks/results/small/vla_small.md``).
    time_schedule: ``beta`` (GR00T: tau = 0.999 (1 - u), u ~ Beta(1.5, 1)) or ``uniform``
    (the paper's literal tau ~ U(0, 1)).
    numeric_tags: also feed the tags' parsed numbers as tokens of their own (not in the paper).
    state_conditioning: ``token`` (GR00T: the state is one token of the expert's
    self-attention) or ``token+adaln`` (also added to the flow-time embedding that
    modulates every block, as DiT conditions on its class label: each action token then
    reads the state in every block, not only through attention; not in the paper).
    temporal_ensemble_coeff: ACT-style exponential weights over overlapping chunks (None: off).
    expert: ``mlp`` (the fast head) or ``dit`` (GR00T's layout); the settings below
    marked (mlp) apply to the first only.
    numeric_tags: feed the tags' parsed numbers: their plain values (scaled to [-1, 1])
    and presence flags, with ``numeric_tag_frequencies`` Fourier features beside them
    (0 by default). A value between training distances needs the plain value to
    interpolate, and the Fourier features let the head tell the training distances apart
    instead: on the probe the defaults reached 40/40 without them and 26/40 with 8
    frequencies, the failures upright between the training distances
    (``benchmarks/results/vla_probe.md``). The DiT reads them as four tokens, the MLP as
    part of its conditioning vector.
    head_dist_numbers (mlp, ``vl_path="task"``): whether the head reads the DIST tag's
    numbers (distance, lateral offset, angle) beside their presence flags and the HEIGHT
    value; off, how far the task is reaches the head only as the task estimate, which the
    estimator still works out from them, as the clone reads only its goal's offset. None
    (the default): off on the task path, on elsewhere (without the estimate the numbers are
    the head's only word on the goal). Why: the DIST numbers say how far the walk was at the
    start, a constant of the episode that names the training plan; walk-around's L distances
    (3.23-3.70 m) lie past every training one (1.22-3.38 m), and there the head that read
    them stopped 0.15-0.30 m off where the clone, which never reads them, succeeds 10/10.
    film (mlp): what modulates every layer (one shared FiLM) beside the concatenated inputs:
    ``none`` (the default: the plain MLP over [noisy chunk, time, conditioning], the
    prototype's), ``time`` (the flow time alone) or ``time+condition`` (the state and the
    numbers too; on the probe it fell more: ``benchmarks/results/vla_probe.md``).
    state_encoding (mlp): ``raw`` (the normalised state as observed), ``clone`` (the
    clone's hand-made features: base-frame height, roll, pitch, joints, velocities and the
    goal offset parsed from the tags; the probe's control rung; full state only) or ``body``
    (the same without the goal: the state without the world x, y and yaw, so that where the
    goal is reaches the head only through the task estimate and the tags' numbers, as the
    clone's parsed goal reaches the clone; full state only, the estimator still moving its
    goal by the world pose) or ``body_family`` (the clone's features without the goal's
    offset: ``body`` and the goal height and the family one-hot that the clone's parser
    reads from the instruction's words; a diagnostic, the clone's inputs with the estimate
    in place of the parsed goal). ``body`` is the default, with ``head_dist_numbers`` off
    and ``task_training_estimate="labels"``: together they took walk-around from 11/30 to
    25/30 (seed 0) and the seven tasks from 79.5% (``raw``, two seeds) to 84.1% (three
    seeds, ``benchmarks/results/small/vla_small.md``); each alone left walk-around where it
    was. A ``proprio`` run reads ``raw`` (``make_config``): ``body`` needs the full state.
    vl_path (mlp): how vision and language reach the head. ``none``; ``wide`` (masked-mean
    MiniLM, 384, and mean-pooled EfficientNet cells through 1280 -> 128, concatenated to the
    conditioning: what names the episode); ``narrow`` (the language tokens attention-pooled
    and each frame's pooled cells projected, each to ``vl_width`` values with dropout
    ``vl_dropout``, concatenated); ``gated`` (the narrow summary entering every layer only
    through a tanh gate that starts at zero, is penalised by ``vl_gate_penalty`` and stays
    shut for the first ``vl_warmup_fraction`` of training, so that the state-and-numbers
    path learns the feedback law first and VL can only add to it); ``variational`` (the
    narrow summary as a Gaussian whose every nat is priced: the head reads a sample
    ``mu + sigma * eps`` in training and ``mu`` closed loop, and the loss pays
    ``vl_information_cost`` per nat of KL to the unit Gaussian, so the summary carries
    only what lowers the loss by more than that, e.g. the family, and not the few nats
    that would name one of 20 training episodes; the head is trained under the noise
    that stands for "no information", so an unseen scene's summary cannot throw it).
    ``vl_free_nats`` (variational): the batch's mean nats are priced only above this many
    (``max(free, KL)``, the "free nats" of Hafner et al.'s Dreamer; Kingma et al. 2016's
    free bits): on `small` the priced summary collapsed to 5e-5 nats within 2000 steps in
    both seeds (``benchmarks/results/small/ladder/wolfvla_chunk16/seed*/train_log.csv``), so the head
    never learnt the family from the words; ln 7 = 1.95 nats names one of the seven
    families, ln 140 = 4.9 one of the 140 training plans. 0 (the default) prices every nat.
    ``task`` (vision, language and the tags' numbers only as an estimate of how far the
    task still is: the goal's offset in the base frame and the heading error, four values
    regressed on what the full state says in training, ``task_width`` wide, ``task_steps``
    steps of batch 256; the head trains on estimates cross-fitted over ``task_folds`` groups
    of plans (one per plan, when fewer), each made by an estimator that never saw its plan, so in training the
    estimate is as wrong as it will be on an unseen task and the head learns how far to
    trust it; closed loop it reads the estimator fitted on every plan).
    The tanh gate alone did not do that on the probe: its penalty bounds the gate, not the
    projection behind it, which grows instead (25/40 over two seeds, 4 falls, the gates
    at |0.2| after training; ``benchmarks/results/vla_probe.md``).
    The default is ``task`` with ``task_frame="polar"`` and the image through 4 values behind
    a 0.5 dropout: with the raw state and the head reading the DIST numbers, 79.5% over the
    seven tasks and 81.6% over the paper's four on `small` (two seeds; the defaults until
    2026-12-25, ``regression_task_polar_narrow``), where ``variational`` (the default until
    2026-12-24; it held 18/20 on the probe) got 57.2% over the seven (seed 0).
    instruction_resampling (mlp training): each sample reads a random phrasing of its own
    plan's task (templates and training paraphrases filled with the plan's numbers), so
    the words stop naming the episode. Off by default: it was the one switch between the
    probe's 18/20 (``vl_variational``, one seed) and 18/40 (the same path with it on), a
    difference that seed variance may explain (two seeds of one setting gave 19/20 and 7/20).
    clock (mlp): the seconds since the episode's start join the conditioning vector (divided
    by ``CLOCK_SCALE_S``; the policy counts its control steps since ``reset``, training reads
    each frame's index), as the clone's ``clock``: a memoryless policy sees the same standing
    state where a squat starts and where it ends, and the clock tells them apart (on `small`
    the clock clone squats 84/90 after DAgger round 1 where the clone without it gets 38/90,
    three seeds; ``benchmarks/results/dagger/clone-early``).
    lowest_height (mlp, full state): how far the base has dropped below its height at the
    episode's start, at most so far (in the state's standardised units), joins the
    conditioning vector; closed loop the policy keeps it from its own observations since
    ``reset``, training reads it from each frame's episode up to that frame. A memoryless
    policy sees the same standing robot where a squat starts and where it has ended; this
    memory tells them apart and, unlike the clock, does not care how late the squat began
    (the default's failed squats mostly never went down: 0.007 m below the start after the
    whole time limit, ``benchmarks/results/small/ladder/wolfvla_body``).
    vision_augmentation (mlp training): perturbed views (crop, shift, colour jitter) cached
    per refresh frame; each sample reads its clean frame or one of them (0: clean only).
    task_state (``vl_path="task"``): the estimator reads the state too (normalised as the
    head reads it), so that it can work out how far the goal still is from where the robot
    stands, not only from what the camera shows; closed loop it is then evaluated every step
    on the current state (vision and words as of the last refresh). Without it the estimate
    of the goal's offset missed by 0.30 m (cross-fitted, on `small`), a step's length, and
    the flowing default got 55.8% over the seven tasks; with it 0.16 m and 61.8%, and with
    ``head="regression"`` too 74.6%, level with the clone (seed 0;
    ``benchmarks/results/small/vla_small.md``).
    task_frame (``vl_path="task"``): ``base`` (the estimator's network gives the base-frame
    offsets itself), ``world`` (it gives the goal in the world frame the episode starts in, a
    constant of the episode, as x, y and heading, and the state's pose moves it into the base
    frame: the rotation is geometry, not learnt) or ``polar`` (the same with the goal as
    range, bearing and heading, each a linear function of a tag's number). Not the state's
    input: ``task_state`` says whether the network reads it too. ``world`` and ``polar`` need
    the full state; closed loop their estimate follows the state every step, vision and words
    as of the last refresh. ``polar`` is the default: the estimator's cross-fitted miss of the
    goal fell from 0.30 / 0.22 m (x / y, ``base``) to 0.09 / 0.06 m with the narrow view of the
    image (``benchmarks/results/task_fit.md``); a ``proprio`` run (no world pose) estimates in
    ``base`` unless told otherwise (``make_config``). Read only with ``vl_path="task"``.
    task_vision_width, task_vision_dropout (``vl_path="task"``): each refresh frame's pooled
    channels reach the estimator projected to this many values, dropped out at this rate while
    it is fitted (4 and 0.5 by default). The polar estimator fitted with the image at 32 missed
    the goal by 0.26 m (x, cross-fitted on `small`), without it by 0.08 m, and with the
    image at 4 values behind a dropout of 0.5 by 0.09 m (``benchmarks/results/task_fit.md``):
    a wide view of the scene names the training plan.
    task_words_width (``vl_path="task"``): the instruction's averaged token states reach the
    estimator projected to this many values. The words must say which task the tags' numbers
    belong to; at 32 they also tell one training plan's sentence from another's, and the
    camera-off polar fit missed walk-around's goal by 0.12 / 0.13 m (x / y, cross-fitted on
    `small`), at 4 by 0.06 / 0.07 m (``benchmarks/results/task_fit_words.md``).
    task_training_estimate (``vl_path="task"``): what the head reads as the estimate in
    training. ``cross_fitted`` (above): as wrong as an unseen task's will be, so the head
    learns how far to trust it. ``labels``: the targets themselves (what the full state says),
    so the head follows the estimate wherever it points, as the clone follows its parsed goal;
    closed loop it reads the estimator fitted on every plan either way (no folds are fitted).
    ``labels`` is the default (with ``state_encoding="body"``, see there).
    Why: trained on per-plan errors of 0.05-0.14 m, the cross-fitted head's walk-around stops
    0.19-0.28 m short with its own estimate 0.02-0.09 m from the goal
    (``benchmarks/results/task_estimate_walk_around.md``), where the same head with the clone's
    exact goal succeeds 28/30.
    task_family (``vl_path="task"``): the estimator also says which of the seven families the
    instruction asks for (its logits fitted by cross-entropy on the dataset's family, beside
    the goal's squared error), and the head reads the family's probabilities after the goal:
    the task, from the words, in seven numbers that cannot name an episode. Without it the
    head tells the families apart only by the tags' presence flags and the estimate, and a
    goal 0.2 m to the side reads the same in a side-walk and at a walk-around's end.
    origin_shift_m (mlp training, raw full state, plain numbers): each sample's episode may
    seem to have started up to this many metres further back along its task's axis, its
    world position and its tag's number grown alike, so that only their difference (how
    far the goal still is) predicts the action (``origin_shift``; 0: off). On `small` it did
    not help (1.0 m: 56.4% over the seven tasks against 57.2%; walk-forward still stops a
    step short).
    """

    n_obs_steps: int = 1
    chunk_size: int = 1
    n_action_steps: int = 1
    temporal_ensemble_coeff: float | None = None

    normalization_mapping: dict[str, NormalizationMode] = field(default_factory=lambda: {
        "VISUAL": NormalizationMode.IDENTITY,
        "STATE": NormalizationMode.MEAN_STD,
        "ACTION": NormalizationMode.MEAN_STD,
    })

    expert: str = "mlp"

    # the fast head (expert=mlp): a conditioning vector, a flow MLP over the whole chunk
    mlp_width: int = 512
    mlp_layers: int = 3
    film: str = "none"
    state_encoding: str = "body"
    vl_path: str = "task"
    vl_width: int = 8
    vl_dropout: float = 0.3
    vl_gate_penalty: float = 1e-3
    vl_warmup_fraction: float = 0.5
    vl_information_cost: float = 0.03
    vl_free_nats: float = 0.0
    task_width: int = 256
    task_folds: int = 5
    task_steps: int = 1500
    task_state: bool = False
    task_frame: str = "polar"
    task_vision_width: int = 4
    task_vision_dropout: float = 0.5
    task_words_width: int = 32
    task_training_estimate: str = "labels"
    task_family: bool = False
    instruction_resampling: bool = False
    instruction_phrasings: int = 24
    clock: bool = False
    lowest_height: bool = False
    vision_augmentation: int = 0
    origin_shift_m: float = 0.0

    # encoders (frozen) and the vision-language module
    image_size: int = 224
    vl_refresh_every: int = 3
    vision_history: int = 1
    vision_history_gap: int = 3
    max_instruction_tokens: int = 64
    numeric_tags: bool = True
    numeric_tag_frequencies: int = 0
    head_dist_numbers: bool | None = None
    hidden_dim: int = 128
    num_heads: int = 4
    adapter_layers: int = 1
    # action expert (expert=dit): cross-attention to the VL tokens in even blocks, self-attention in odd
    expert_layers: int = 6
    feedforward_mult: int = 2
    dropout: float = 0.0
    state_conditioning: str = "token"

    # flow matching
    head: str = "regression"
    num_inference_steps: int = 4
    time_schedule: str = "beta"
    time_beta_alpha: float = 1.5
    time_beta_beta: float = 1.0
    time_max: float = 0.999
    noise_start: bool = True

    # the paper's recipe: AdamW (0.95, 0.999), 1e-8, wd 1e-5; 500 warm-up, cosine 1e-4 -> 1e-5; clip 10.
    # optimizer_lr None: 1e-4 for the DiT (the paper's), 1e-3 for the MLP trained from scratch
    optimizer_lr: float | None = None
    optimizer_betas: tuple[float, float] = (0.95, 0.999)
    optimizer_eps: float = 1e-8
    optimizer_weight_decay: float = 1e-5
    optimizer_grad_clip_norm: float = 10.0
    scheduler_warmup_steps: int = 500
    scheduler_decay_steps: int = 30_000
    scheduler_decay_lr: float = 1e-5

    def __post_init__(self):
        super().__post_init__()
        for name, value, allowed in (("expert", self.expert, EXPERTS), ("state_encoding", self.state_encoding,
                                      STATE_ENCODINGS), ("vl_path", self.vl_path, VL_PATHS),
                                     ("film", self.film, FILMS)):
            if value not in allowed:
                raise ValueError(f"{name} must be one of {allowed}, got {value!r}")
        if self.optimizer_lr is None:
            self.optimizer_lr = 1e-3 if self.expert == "mlp" else 1e-4
        if self.vl_width < 1 or not 0.0 <= self.vl_dropout < 1.0 or not 0.0 <= self.vl_warmup_fraction < 1.0:
            raise ValueError("need vl_width >= 1, 0 <= vl_dropout < 1 and 0 <= vl_warmup_fraction < 1")
        if self.task_width < 1 or self.task_folds < 2 or self.task_steps < 1:
            raise ValueError("need task_width >= 1, task_folds >= 2 and task_steps >= 1")
        if self.vl_information_cost < 0 or self.vl_free_nats < 0:
            raise ValueError(f"vl_information_cost and vl_free_nats must be >= 0, got {self.vl_information_cost} "
                             f"and {self.vl_free_nats}")
        if self.mlp_width < 1 or self.mlp_layers < 1 or self.instruction_phrasings < 1 or self.vision_augmentation < 0:
            raise ValueError("need mlp_width, mlp_layers and instruction_phrasings >= 1, vision_augmentation >= 0")
        if self.head not in HEADS:
            raise ValueError(f"head must be one of {HEADS}, got {self.head!r}")
        if self.state_conditioning not in STATE_CONDITIONING:
            raise ValueError(f"state_conditioning must be one of {STATE_CONDITIONING}, got {self.state_conditioning!r}")
        if self.time_schedule not in TIME_SCHEDULES:
            raise ValueError(f"time_schedule must be one of {TIME_SCHEDULES}, got {self.time_schedule!r}")
        if not 1 <= self.n_action_steps <= self.chunk_size:
            raise ValueError(f"need 1 <= n_action_steps <= chunk_size, got {self.n_action_steps}, {self.chunk_size}")
        if self.temporal_ensemble_coeff is not None and self.n_action_steps != 1:
            raise ValueError("temporal ensembling re-queries every step: it needs n_action_steps = 1")
        if self.num_inference_steps < 1 or self.vl_refresh_every < 1 or self.vision_history < 0:
            raise ValueError("need num_inference_steps >= 1, vl_refresh_every >= 1, vision_history >= 0")
        if self.hidden_dim % self.num_heads:
            raise ValueError(f"hidden_dim {self.hidden_dim} is not divisible by num_heads {self.num_heads}")
        if self.task_state and (self.expert != "mlp" or self.vl_path != "task"):
            raise ValueError("task_state is a setting of the task estimator (expert='mlp', vl_path='task')")
        if self.task_words_width < 1:
            raise ValueError(f"need task_words_width >= 1, got {self.task_words_width}")
        if self.task_vision_width < 1 or not 0.0 <= self.task_vision_dropout < 1.0:
            raise ValueError(f"need task_vision_width >= 1 and 0 <= task_vision_dropout < 1, got "
                             f"{self.task_vision_width} and {self.task_vision_dropout}")
        if self.task_training_estimate not in TASK_TRAINING_ESTIMATES:
            raise ValueError(f"task_training_estimate must be one of {TASK_TRAINING_ESTIMATES}, got "
                             f"{self.task_training_estimate!r}")
        if self.task_frame not in TASK_FRAMES:
            raise ValueError(f"task_frame must be one of {TASK_FRAMES}, got {self.task_frame!r}")
        if self.task_family and (self.expert != "mlp" or self.vl_path != "task"):
            raise ValueError("task_family is an output of the task estimator: it needs expert='mlp' and vl_path='task'")
        if self.origin_shift_m < 0:
            raise ValueError(f"origin_shift_m must be >= 0, got {self.origin_shift_m}")
        if self.origin_shift_m and (self.expert != "mlp" or self.state_encoding != "raw" or not self.numeric_tags
                                    or self.numeric_tag_frequencies):
            raise ValueError("origin_shift_m moves the raw world pose and the tags' plain numbers together: it needs "
                             "expert='mlp', state_encoding='raw', numeric_tags=True and numeric_tag_frequencies=0")
        reads_task = self.expert == "mlp" and self.vl_path == "task" and self.numeric_tags
        if self.head_dist_numbers is None:  # off where the task estimate can stand for them, read elsewhere
            self.head_dist_numbers = not reads_task
        if not self.head_dist_numbers and not reads_task:
            raise ValueError("head_dist_numbers=False keeps the DIST numbers for the task estimator alone: it needs "
                             "expert='mlp', vl_path='task' and numeric_tags=True")
        if self.clock and self.expert != "mlp":
            raise ValueError("clock is a setting of the fast head (expert='mlp')")
        if self.lowest_height and self.expert != "mlp":
            raise ValueError("lowest_height is a setting of the fast head (expert='mlp')")
        if self.expert == "dit" and (self.expert_layers < 2 or self.expert_layers % 2):
            raise ValueError("expert_layers must be even (cross- and self-attention blocks alternate)")

    @property
    def frame_offsets(self) -> list[int]:
        """Offsets in control steps of the frames one refresh reads, earliest first."""
        step = self.vision_history_gap * self.vl_refresh_every
        return [-k * step for k in range(self.vision_history, 0, -1)] + [0]

    def get_optimizer_preset(self) -> AdamWConfig:
        return AdamWConfig(lr=self.optimizer_lr, betas=self.optimizer_betas, eps=self.optimizer_eps,
                           weight_decay=self.optimizer_weight_decay, grad_clip_norm=self.optimizer_grad_clip_norm)

    def get_scheduler_preset(self) -> CosineDecayWithWarmupSchedulerConfig:
        return CosineDecayWithWarmupSchedulerConfig(
            num_warmup_steps=self.scheduler_warmup_steps, num_decay_steps=self.scheduler_decay_steps,
            peak_lr=self.optimizer_lr, decay_lr=self.scheduler_decay_lr)

    def validate_features(self) -> None:
        if self.robot_state_feature is None:
            raise ValueError("WOLF-VLA needs observation.state among the input features")
        if self.action_feature is None:
            raise ValueError("WOLF-VLA needs an action output feature")
        if self.expert == "mlp" and self.state_encoding in ENCODED_STATES and self.robot_state_feature.shape[0] != 63:
            raise ValueError(f"state_encoding={self.state_encoding} reads the full state (63: q, v with the "
                             "free-flyer pose)")
        if len(self.image_features) > 1:
            raise ValueError(f"WOLF-VLA reads one camera (the ego view), got {list(self.image_features)}")

    @property
    def image_key(self) -> str | None:
        return next(iter(self.image_features), None)

    @property
    def uses_images(self) -> bool:
        return any(ft.type is FeatureType.VISUAL for ft in (self.input_features or {}).values())

    @property
    def observation_delta_indices(self) -> list[int]:
        return self.frame_offsets

    @property
    def action_delta_indices(self) -> list[int]:
        return list(range(self.chunk_size))

    @property
    def reward_delta_indices(self) -> None:
        return None
