"""How one DAgger round rolls out (``DaggerConfig``): who acts, from where the episodes
start, where a fall cuts them."""

from __future__ import annotations

from dataclasses import dataclass, field

from wolfvla.task.start import StartPerturbation

BETA_MODES = ("step", "episode")
LABEL_KNOTS = ("time", "nearest")


@dataclass(frozen=True)
class FallCut:
    """Where a fallen episode is cut: before the fall *started*, not where it was detected
    (``wolfvla.sim.falls``: base 0.55 m above the ground, torso tilted 45 degrees), since
    the expert's labels on the way down are those of a controller that can no longer
    recover. The fall starts at the first frame of the run of frames, ending at the
    detection, in which the torso tilts more than ``upright_tilt_deg`` or the base has
    sunk more than ``sink_m`` below the plan's base height at that knot (relative to the
    ground under each, so a squat's planned descent is no fall)."""

    upright_tilt_deg: float = 15.0
    sink_m: float = 0.08

    def __post_init__(self):
        if self.upright_tilt_deg <= 0 or self.sink_m <= 0:
            raise ValueError("upright_tilt_deg and sink_m must be positive")


@dataclass(frozen=True)
class DaggerConfig:
    """One round of DAgger rollouts on the plans of a dataset.

    round: the round's number (1 for the first), recorded with every episode.
    rollouts_per_plan: learner rollouts per training plan of the dataset.
    beta: probability that the expert acts instead of the learner.
    beta_mode: ``step`` (default: a fresh draw every 30 ms control step, so every episode
        is partly the learner's and the expert's interventions carry it further into the
        motion than it would get alone) or ``episode`` (one draw per episode: the expert
        drives the whole episode, or the learner does, as Ross et al.'s mixture is often
        read; an expert episode then adds only states near the plan).
    target_noise: std [rad] of DART noise on the executed targets, whoever acts (0: none).
    start: the seeded perturbation of each episode's start pose (the exam's by default,
        ``wolfvla.task.start``); NO_PERTURBATION starts on the plan's first knot, as
        generation's rollouts do.
    extra_steps: control steps after the plan's end (the expert then holds its last
        knot): the episode runs on, so a learner that lags can still arrive or fall.
    time_limit_factor: the episode runs ``int(time_limit_factor * knots) + extra_steps``
        steps, as the exam's episodes do (``BenchmarkConfig.time_limit_factor``, 1.5 there):
        1.0 (default) stops ``extra_steps`` after the plan's end, 1.5 gives a learner that
        lags as long to arrive as the exam will. The steps past the plan's end are recorded
        only with ``label_after_end``.
    label_after_end: record those steps' frames too (off by default). With time-index
        labels they all say "hold the last knot", however far the learner still is from
        it: on `small` their feedback reached five times the plan's in walk-forward, and
        the clone retrained with them lost side-walk (`benchmarks/results/dagger/`, an
        8000-step clone).
    fall: where a fallen episode is cut (``FallCut``).
    max_phase_distance_m: an episode is also cut at its first frame farther than this from
        the plan at its label's knot (``label_quality.phase_distance``): there the labels
        come from a feedback law far from the states it was linearised about. 0.1 m is
        1.5 times the DART rollouts' 90th percentile (0.064 m on `small`); on `small` the
        frames it removed (under 1%) were what made round 2 collapse
        (`benchmarks/results/dagger/`; measured with clones trained a fixed 8000 steps,
        which underfit: `benchmarks/results/dagger/clone-epochs/`). ``inf`` keeps every frame.
    min_frames: shorter episodes (a cut early fall) are dropped, counted, not written
        (``wolfvla validate`` refuses episodes under 10 frames).
    label_knot: the knot the expert labels a visited state from: ``time`` (default: the
        step's own, as generation's labels) or ``nearest`` (the knot nearest in phase,
        ``wolfvla.dagger.label_quality.PhaseClock``: the expert then keeps tracking from
        there, acting too when beta draws it); the plan then ends, for the frames kept,
        at the first step labelled with its last knot (``rollout.plan_end_frame``), so a
        learner that lags keeps its labels until it has done the motion (give it the time
        with ``time_limit_factor``).
    label_window: with ``nearest``, how far (knots) the clock may move at one step.
    paraphrase_rate: share of the episodes' instructions paraphrased (as generate does).
    seed: the seed every start, draw and phrasing of the round derives from.
    chunk_size: plans one worker rolls out in a row (as generate's chunks).
    """

    round: int = 1
    rollouts_per_plan: int = 1
    beta: float = 0.3
    beta_mode: str = "step"
    target_noise: float = 0.0
    start: StartPerturbation = field(default_factory=StartPerturbation)
    extra_steps: int = 33
    time_limit_factor: float = 1.0
    label_after_end: bool = False
    fall: FallCut = field(default_factory=FallCut)
    max_phase_distance_m: float = 0.1
    min_frames: int = 10
    label_knot: str = "time"
    label_window: int = 5
    paraphrase_rate: float = 0.5
    seed: int = 0
    chunk_size: int = 4

    def __post_init__(self):
        if self.round < 1 or self.rollouts_per_plan < 1 or self.chunk_size < 1:
            raise ValueError("round, rollouts_per_plan and chunk_size must be at least 1")
        if not 0.0 <= self.beta <= 1.0:
            raise ValueError(f"beta is a probability; got {self.beta}")
        if self.beta_mode not in BETA_MODES:
            raise ValueError(f"unknown beta mode {self.beta_mode!r}; choose one of {', '.join(BETA_MODES)}")
        if self.label_knot not in LABEL_KNOTS:
            raise ValueError(f"unknown label knot {self.label_knot!r}; choose one of {', '.join(LABEL_KNOTS)}")
        if not self.max_phase_distance_m > 0:
            raise ValueError(f"max_phase_distance_m must be positive (inf keeps every frame); got "
                             f"{self.max_phase_distance_m}")
        if self.label_window < 0:
            raise ValueError("label_window must be >= 0")
        if not self.time_limit_factor >= 1.0:
            raise ValueError(f"time_limit_factor must be >= 1 (the plan's own length); got {self.time_limit_factor}")
        if self.target_noise < 0 or self.extra_steps < 0 or self.min_frames < 1:
            raise ValueError("target_noise and extra_steps must be >= 0, min_frames >= 1")
