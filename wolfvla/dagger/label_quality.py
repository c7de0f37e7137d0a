"""Do the expert's labels mean something at the states a learner visits?

The expert (``wolfvla.sim.expert``) tracks its plan by time index: at step k it pulls the
robot towards knot k with knot k's gains and torques. A learner that lags or leads is
out of phase with the planned contacts, and the label at knot k may then be that of a
controller that cannot recover. The measurement: sample visited states of a dataset's
``dagger`` episodes, restore the simulator there (the state is the episode's frame) and
let the expert continue, alone, from the time-index knot and from the knot nearest in
phase (``nearest_phase_knot``); count per family how often it recovers
(``expert_recovers``). The report (Wilson intervals) is written by
``wolfvla.studies.label_quality``.

Realignment for the labels themselves is ``PhaseClock`` (``DaggerConfig.label_knot =
"nearest"``): the expert labels every visited state from the knot nearest in phase and
then keeps tracking from there (its clock jumps; see ``PhaseClock``).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from wolfvla.robot import rh5_constants as rh5
from wolfvla.trajectory import Trajectory

# -- the phase distance ---------------------------------------------------------------------------
LEVER_M = 0.4  # RH5's thigh (0.41 m) and shank (0.42 m): a radian at a hip or knee moves the foot ~0.4 m
LEG_INDEX = np.array([7 + rh5.ACTUATED_JOINTS.index(j) for j in rh5.LEG_JOINTS])  # in Pinocchio's q


def _yaw(q: np.ndarray) -> np.ndarray:
    """Heading of the base from Pinocchio quaternions (x, y, z, w) in q[..., 3:7]."""
    x, y, z, w = (q[..., i] for i in range(3, 7))
    return np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))


def phase_distance(traj: Trajectory, q: np.ndarray, knots: np.ndarray) -> np.ndarray:
    """Distance [m] from the configuration ``q`` to the plan's at each of ``knots``:

        sqrt(|base position error|^2 + (LEVER_M * yaw error)^2 + LEVER_M^2 * mean(leg joint error^2))

    Each term is what tells progress in some family: the base position along a walk
    (and its height in a squat or on stairs), the yaw in a turn (where the base hardly
    moves), the leg joints within a step (which foot is lifted, how far) or a squat.
    Angles become metres through the leg's length, so a radian of yaw or of RMS leg
    joint error weighs as much as the ~0.4 m it moves a foot. The arms and torso are
    left out: the learner's arms may be anywhere without changing the contact phase."""
    plan = traj.q[knots]
    base = np.linalg.norm(plan[:, :3] - q[:3], axis=1)
    yaw = np.arctan2(np.sin(_yaw(plan) - _yaw(q)), np.cos(_yaw(plan) - _yaw(q)))
    legs = np.mean((plan[:, LEG_INDEX] - q[LEG_INDEX]) ** 2, axis=1)
    return np.sqrt(base ** 2 + (LEVER_M * yaw) ** 2 + LEVER_M ** 2 * legs)


PHASE_TOLERANCE_M = 0.01  # knots this much farther than the nearest are not told apart from it


def nearest_phase_knot(traj: Trajectory, q: np.ndarray, k: int, window: int,
                       tolerance_m: float = PHASE_TOLERANCE_M) -> int:
    """The knot within ``window`` of ``k`` (among the plan's knots with gains,
    0..knots-1) whose planned configuration is nearest to ``q`` (``phase_distance``).
    Knots within ``tolerance_m`` of the nearest distance count as equally near, and of
    those the one nearest ``k`` is returned: where the plan hardly moves (a start's or a
    squat's bottom's double support) the index stays where it was instead of following
    millimetres of noise. 1 cm is one to two knots of a squat's descent and a third of
    the expert's own tracking error on the plan (3 cm). The window keeps the search inside
    the current step (a step is 25 knots plus 6 of double support): beyond it the same
    leg configuration comes back a stride later."""
    if window < 0 or tolerance_m < 0:
        raise ValueError(f"window and tolerance_m must be >= 0; got {window}, {tolerance_m}")
    k = min(max(int(k), 0), traj.knots - 1)
    knots = np.arange(max(k - window, 0), min(k + window, traj.knots - 1) + 1)
    distance = phase_distance(traj, np.asarray(q, dtype=float), knots)
    near = knots[distance <= distance.min() + tolerance_m]
    return int(near[np.argmin(np.abs(near - k))])


class PhaseClock:
    """``execute``'s clock for nearest-phase labels: at step k the expert tracks

        p_k = nearest_phase_knot(q_k, around p_{k-1} + 1, window)      (p_{-1} + 1 = the first step)

    The clock *jumps*: once realigned, the expert keeps tracking from the knot it chose
    and ticks on from there, rather than going back to the time index at the next step.
    A learner that lags by more than ``window`` knots is thus still followed (the clock
    moves up to ``window`` knots a step), and a learner that stands still gets the label
    of the knot it stands at (start the motion) rather than one from a plan it has left
    behind. Where the robot is as near the next tick as the nearest knot
    (``PHASE_TOLERANCE_M``), the clock ticks as time does. ``knots`` records p_k for
    every step (the label's knot)."""

    def __init__(self, traj: Trajectory, window: int, tolerance_m: float = PHASE_TOLERANCE_M):
        self.traj, self.window, self.tolerance_m = traj, window, tolerance_m
        self.knots: list[int] = []

    def __call__(self, k: int, q: np.ndarray, v: np.ndarray) -> int:
        around = self.knots[-1] + 1 if self.knots else k
        knot = nearest_phase_knot(self.traj, q, around, self.window, self.tolerance_m)
        self.knots.append(knot)
        return knot


# -- does the expert recover from a visited state? -------------------------------------------------
RECOVERY_FINAL_ERROR_M = 0.10  # feet midpoint within this of the plan's end (``execute.recovered``'s default)
RECOVERY_EXTRA_STEPS = 33  # 1 s held at the last knot after the plan's end (DaggerConfig's default)


def expert_recovers(traj: Trajectory, robot, q: np.ndarray, v: np.ndarray, knot: int,
                    extra_steps: int = RECOVERY_EXTRA_STEPS) -> dict:
    """Run the expert alone in physics from (q, v) at ``knot`` to the plan's end and
    ``extra_steps`` more (holding the last knot); ``recovered``: it did not fall and the
    feet midpoint ended within ``RECOVERY_FINAL_ERROR_M`` of the plan's end. The base error
    on the way is not asked (a visited state may start far from the plan at that knot)."""
    from wolfvla.sim.execute import ExecutionConfig, execute

    q = np.array(q, dtype=float)
    q[3:7] /= np.linalg.norm(q[3:7])  # a dataset's state is float32
    config = ExecutionConfig(extra_steps=extra_steps)
    report = execute(traj, robot, config, start=(q, np.asarray(v, dtype=float)), start_knot=int(knot)).report
    return {"recovered": bool(not report["fell"] and report["final_target_error_m"] <= RECOVERY_FINAL_ERROR_M),
            "fell": bool(report["fell"]), "final_target_error_m": report["final_target_error_m"],
            "steps": report["steps"]}


# -- the measurement ------------------------------------------------------------------------------
@dataclass(frozen=True)
class Sample:
    """One visited state of a dagger episode: its frame (its step's knot, the time
    index) and the state recorded there."""

    family: str
    plan_id: str
    episode_index: int
    frame_index: int
    state: np.ndarray  # (63,) q 32 + v 31


def dagger_frames(dataset: Path | str) -> tuple[dict, list[Sample]]:
    """(the plans' first episode rows by plan id, every frame of the dataset's ``dagger``
    episodes); ValueError when it has none."""
    import pandas as pd

    from wolfvla.dataset.schema import STATE_KEY
    from wolfvla.dataset.writer import read_episodes_table

    root = Path(dataset)
    table = read_episodes_table(root)
    dagger = table[table["rollout"] == "dagger"] if "rollout" in table else table.iloc[:0]
    if dagger.empty:
        raise ValueError(f"--dataset {root} has no dagger episodes (rollout kind dagger); run wolfvla dagger first")
    episodes = {int(r["episode_index"]): r for _, r in dagger.iterrows()}
    rows = {str(r["plan_id"]): r.to_dict() for _, r in table.sort_values("episode_index")
            .drop_duplicates("plan_id").iterrows() if str(r["plan_id"]) in set(dagger["plan_id"].astype(str))}
    columns = ["episode_index", "frame_index", STATE_KEY]
    frames = pd.concat([pd.read_parquet(f, columns=columns) for f in sorted((root / "data").glob("chunk-*/*.parquet"))],
                       ignore_index=True)
    frames = frames[frames["episode_index"].isin(list(episodes))].sort_values(["episode_index", "frame_index"])
    samples = [Sample(str(episodes[int(e)]["family"]), str(episodes[int(e)]["plan_id"]), int(e), int(f),
                      np.asarray(s, dtype=float))
               for e, f, s in zip(frames["episode_index"], frames["frame_index"], frames[STATE_KEY])]
    return rows, samples


def sample_states(samples: list[Sample], per_family: int, seed: int) -> list[Sample]:
    """``per_family`` visited states of each family (all of them where it has fewer),
    drawn without replacement from ``seed`` and the family's name alone."""
    from wolfvla.scene.seeds import derive_seed

    chosen = []
    for family in sorted({s.family for s in samples}):
        pool = [s for s in samples if s.family == family]
        rng = np.random.default_rng(derive_seed(seed, "label-quality", family))
        picks = sorted(rng.choice(len(pool), size=min(per_family, len(pool)), replace=False))
        chosen += [pool[i] for i in picks]
    return chosen


@dataclass(frozen=True)
class LabelJob:
    """One plan's sampled states, for a worker."""

    dataset: str
    row: dict
    samples: tuple[Sample, ...]
    window: int
    extra_steps: int


def run_label_job(job: LabelJob) -> list[dict]:
    """The expert from each of the plan's sampled states, at the time-index knot and at
    the nearest-phase knot (one run when they are the same knot)."""
    import wolfvla  # noqa: F401  (EGL and thread settings in a fresh process)
    from wolfvla.dagger.plans import Plan
    from wolfvla.dataset.references import load_reference
    from wolfvla.scene.mjcf import build_robot

    traj = load_reference(job.dataset, job.row)
    robot = build_robot(Plan(str(job.row["family"]), 0, str(job.row["plan_id"]), job.row).task().scene)
    records = []
    for s in job.samples:
        q, v = s.state[:32], s.state[32:]
        time_knot = min(s.frame_index, traj.knots - 1)  # the label's knot (the expert holds the last after the end)
        near = nearest_phase_knot(traj, q, time_knot, job.window)
        at_time = expert_recovers(traj, robot, q, v, time_knot, job.extra_steps)
        at_near = at_time if near == time_knot else expert_recovers(traj, robot, q, v, near, job.extra_steps)
        records.append({"family": s.family, "plan_id": s.plan_id, "episode_index": s.episode_index,
                        "frame_index": s.frame_index, "time_knot": time_knot, "nearest_knot": near,
                        "shift": near - time_knot, "time": at_time, "nearest": at_near})
    return records


def summarise(records: list[dict]) -> dict:
    """Per family (and ``all``): n, recovered at the time index, at the nearest phase,
    recovered only at the nearest phase, only at the time index, mean |knot shift|."""
    out = {}
    for family in sorted({r["family"] for r in records}) + ["all"]:
        rows = [r for r in records if family in ("all", r["family"])]
        out[family] = {
            "n": len(rows),
            "recovered_time": sum(r["time"]["recovered"] for r in rows),
            "recovered_nearest": sum(r["nearest"]["recovered"] for r in rows),
            "nearest_only": sum(r["nearest"]["recovered"] and not r["time"]["recovered"] for r in rows),
            "time_only": sum(r["time"]["recovered"] and not r["nearest"]["recovered"] for r in rows),
            "shifted": sum(r["shift"] != 0 for r in rows),
            "mean_abs_shift": round(float(np.mean([abs(r["shift"]) for r in rows])), 2) if rows else 0.0,
        }
    return out


def measure_label_quality(dataset: Path | str, samples_per_family: int = 50, seed: int = 0, window: int = 15,
                          workers: int = 1, extra_steps: int = RECOVERY_EXTRA_STEPS,
                          progress: Callable[[int], None] | None = None) -> dict:
    """Sample ``samples_per_family`` visited states per family of the dataset's dagger
    episodes, run the expert from the time-index knot and from the nearest-phase knot
    (within ``window``), and return ``{"settings", "families": summarise(...), "samples"}``.
    ``progress(n)`` is told of every n states done."""
    if samples_per_family < 1 or workers < 1:
        raise ValueError("--samples-per-family and --workers must be at least 1")
    if window < 0 or extra_steps < 0:
        raise ValueError("--window and extra_steps must be >= 0")
    rows, frames = dagger_frames(dataset)
    chosen = sample_states(frames, samples_per_family, seed)
    jobs = [LabelJob(str(dataset), rows[plan], tuple(s for s in chosen if s.plan_id == plan), window, extra_steps)
            for plan in sorted({s.plan_id for s in chosen})]
    results: dict[int, list[dict]] = {}
    if workers == 1:
        for i, job in enumerate(jobs):
            results[i] = run_label_job(job)
            if progress:
                progress(len(job.samples))
    else:
        from concurrent.futures import ProcessPoolExecutor, as_completed
        from multiprocessing import get_context

        with ProcessPoolExecutor(max_workers=workers, mp_context=get_context("spawn")) as pool:
            futures = {pool.submit(run_label_job, job): i for i, job in enumerate(jobs)}
            for future in as_completed(futures):
                results[futures[future]] = future.result()
                if progress:
                    progress(len(jobs[futures[future]].samples))
    order = {(s.episode_index, s.frame_index): i for i, s in enumerate(chosen)}
    records = sorted((r for i in sorted(results) for r in results[i]),
                     key=lambda r: order[(r["episode_index"], r["frame_index"])])
    settings = {"dataset": str(dataset), "samples_per_family": samples_per_family, "seed": seed, "window": window,
                "extra_steps": extra_steps, "final_error_m": RECOVERY_FINAL_ERROR_M, "lever_m": LEVER_M,
                "tolerance_m": PHASE_TOLERANCE_M}
    return {"settings": settings, "families": summarise(records), "samples": records}
