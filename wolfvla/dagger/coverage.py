"""Where a dataset's states lie against their plans, per DAgger round and rollout kind: does
a round add states that the nominal and DART rollouts did not already cover?

DAgger helps when the learner visits states the demonstrations never showed. This asks it
of the recorded frames alone, without a simulator: for every frame, from its plan's OC
reference (``meta/wolfvla_references``),

- ``phase_m``: the phase distance (``label_quality.phase_distance``: base, yaw and leg
  joints, in metres) to the plan at the frame's own knot, the time index the labels use;
- ``nearest_m``: the smallest phase distance to any knot of the plan (how far the state
  is from the plan's whole path, whatever the clock says);
- ``velocity_rms``: RMS joint-velocity error against the plan at that knot [rad/s];
- ``feedback_rms``: RMS of the label's joint target minus the planned joint position
  [rad], the part of the label that the feedback law adds to the plan.

``summarise`` gives each group's frames and the median and 90th percentile of each, the
frames after the plan's end (the expert holding its last knot, recorded by DAgger rounds
with ``label_after_end``) apart from the plan's own.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

MEASURES = ("phase_m", "nearest_m", "velocity_rms", "feedback_rms")


def episode_coverage(traj, state: np.ndarray, action: np.ndarray, frame_index: np.ndarray) -> dict[str, np.ndarray]:
    """The four measures of one episode's frames (``state`` N x 63, ``action`` N x 25 delta
    joint targets relative to the measured joints) and ``after_end``: the frame lies past
    the plan's last step."""
    from wolfvla.dagger.label_quality import phase_distance

    knots = np.minimum(np.asarray(frame_index, dtype=int), traj.knots - 1)  # the last knot is held after the end
    every = np.arange(traj.knots)
    phase = np.empty(len(state))
    nearest = np.empty(len(state))
    for i, (q, k) in enumerate(zip(state[:, :32].astype(float), knots)):
        distance = phase_distance(traj, q, every)
        phase[i], nearest[i] = distance[k], distance.min()
    velocity = np.sqrt(np.mean((state[:, 38:63] - traj.v[knots, 6:]) ** 2, axis=1))
    target = action + state[:, 7:32]
    feedback = np.sqrt(np.mean((target - traj.q[knots, 7:]) ** 2, axis=1))
    return {"phase_m": phase, "nearest_m": nearest, "velocity_rms": velocity, "feedback_rms": feedback,
            "after_end": np.asarray(frame_index) >= traj.knots}


def dataset_coverage(dataset: Path | str, progress=None):
    """A pandas DataFrame, one row per frame: episode, family, dagger round (0 before any),
    rollout kind, the four measures and ``after_end``. ValueError for a dataset without
    frames or with an episode whose OC reference is missing. ``progress(n)`` is told of
    every n episodes done."""
    import pandas as pd

    from wolfvla.dataset.references import load_reference
    from wolfvla.dataset.schema import ACTION_KEY, STATE_KEY
    from wolfvla.dataset.writer import read_episodes_table

    root = Path(dataset)
    table = read_episodes_table(root)
    rounds = table["dagger_round"] if "dagger_round" in table else pd.Series(0, index=table.index)
    columns = ["episode_index", "frame_index", STATE_KEY, ACTION_KEY]
    files = sorted((root / "data").glob("chunk-*/*.parquet"))
    if table.empty or not files:
        raise ValueError(f"{root} has no episodes or no frames (data/chunk-*/*.parquet)")
    frames = pd.concat([pd.read_parquet(f, columns=columns) for f in files],
                       ignore_index=True).sort_values(["episode_index", "frame_index"])
    by_episode = dict(tuple(frames.groupby("episode_index")))
    references: dict[str, object] = {}
    parts = []
    for (_, row), dagger_round in zip(table.iterrows(), rounds):
        plan = str(row["plan_id"])
        if plan not in references:
            references[plan] = load_reference(root, row.to_dict())
        part = by_episode[int(row["episode_index"])]
        measures = episode_coverage(references[plan], np.stack(part[STATE_KEY].to_numpy()).astype(float),
                                    np.stack(part[ACTION_KEY].to_numpy()).astype(float), part["frame_index"].to_numpy())
        parts.append(pd.DataFrame({"episode_index": int(row["episode_index"]), "family": str(row["family"]),
                                   "round": int(dagger_round), "rollout": str(row["rollout"]), **measures}))
        if progress:
            progress(1)
    return pd.concat(parts, ignore_index=True)


def summarise(frames) -> list[dict]:
    """Per (round, rollout kind, after the plan's end or not): frames, episodes, and each
    measure's median and 90th percentile."""
    rows = []
    for (dagger_round, rollout, after), part in frames.groupby(["round", "rollout", "after_end"], sort=True):
        row = {"round": int(dagger_round), "rollout": rollout, "after_end": bool(after),
               "episodes": int(part["episode_index"].nunique()), "frames": int(len(part))}
        for measure in MEASURES:
            row[f"{measure}_p50"] = round(float(part[measure].median()), 4)
            row[f"{measure}_p90"] = round(float(part[measure].quantile(0.9)), 4)
        rows.append(row)
    return rows


def coverage_table(rows: list[dict], dataset: str) -> str:
    """The markdown table of ``summarise``'s rows."""
    header = ["round", "rollout", "frames of", "episodes", "frames"] + [f"{m} p50 / p90" for m in MEASURES]
    lines = [f"Where the states of `{dataset}` lie against their plans (`wolfvla.dagger.coverage`): phase "
             "distance at the frame's knot and to the nearest knot of the plan [m], joint-velocity error "
             "[rad/s] and the label's feedback (target minus planned joints) [rad], RMS over the joints; "
             "median / 90th percentile over each group's frames; 'after end': the frames past the plan's last "
             "step (the expert holding its last knot).", "",
             "| " + " | ".join(header) + " |", "|---|---|---|---:|---:|" + "---|" * len(MEASURES)]
    for r in rows:
        cells = [str(r["round"]), r["rollout"], "after end" if r["after_end"] else "the plan", str(r["episodes"]),
                 str(r["frames"])]
        cells += [f"{r[f'{m}_p50']:.3f} / {r[f'{m}_p90']:.3f}" for m in MEASURES]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"
