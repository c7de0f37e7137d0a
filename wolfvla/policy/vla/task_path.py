"""Fitting ``vl_path="task"``'s estimator: vision and language regressed on how far the
task still is, and the cross-fitted estimates the head trains on.

Why cross-fitting: an estimator fitted on the training episodes is nearly exact on them
(it can recognise each scene) and wrong on an unseen one. A head trained on its
in-sample estimates would trust them and fail closed loop. So the plans are split into
``task_folds`` groups (one per plan when there are fewer plans); each group's frames get
the estimate of an estimator fitted on the other groups, as wrong as an unseen task's will
be, and the head learns from those how far to trust the estimate beside the state and the
tags' numbers. Closed loop reads the estimator fitted on every plan (the policy's own
``task`` module).

The targets are what the full state says (``goal_offsets``: the goal's offset in the base
frame, the heading error), standardised (with ``task_frame`` world or polar the network's
goal goes through the state's pose first: ``TaskEstimator``); ``task_fit.json`` in the run
folder reports the cross-fitted error in the targets' own units beside their spread.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import torch

from wolfvla.files import write_text_atomically

BATCH, LR, WEIGHT_DECAY = 256, 1e-3, 1e-4
ESTIMATES, REPORT = "task_estimates.npy", "task_fit.json"
TARGETS = ("goal_x_m", "goal_y_m", "sin_heading_error", "cos_heading_error")


def plan_folds(plans: np.ndarray, folds: int, seed: int) -> np.ndarray:
    """[frames] fold of each frame: the distinct plans shuffled by ``seed``, dealt round
    robin into ``folds`` groups (as many as there are plans when they are fewer), so a plan's
    frames are never split. ValueError with one plan: nothing would be held out of its fit."""
    unique = np.array(sorted(set(plans.tolist()), key=str))
    if len(unique) < 2:
        raise ValueError(f"vl_path=task cross-fits its estimates over groups of plans; the run has {len(unique)} "
                         "plan: it needs two or more (or another vl_path)")
    folds = min(folds, len(unique))
    order = np.random.default_rng(seed).permutation(len(unique))
    fold_of = {unique[k]: i % folds for i, k in enumerate(order)}
    return np.array([fold_of[p] for p in plans])


class EstimatorInputs:
    """What an estimator reads at each training frame, gathered once: the cache rows of the
    frame's refresh views, its instruction's averaged token states and standardised tag
    numbers (read per text row, not per sample: fitting six estimators stays minutes)."""

    def __init__(self, policy, samples):
        from wolfvla.policy.vla.fast_head import masked_mean

        frames = np.arange(len(samples))
        self.text = samples.choices[samples.local_episode, 0]  # each frame's own instruction
        self.vision_rows = torch.from_numpy(samples.vision_rows(frames)) if samples.pooled is not None else None
        self.pooled = samples.pooled[:, 0] if samples.pooled is not None and samples.pooled.dim() == 3 \
            else samples.pooled  # the clean view (augmented views are the head's training only)
        words = []
        for start in range(0, len(samples.language_states), 1024):
            words.append(masked_mean(samples.language_states[start:start + 1024].float(),
                                     samples.language_mask[start:start + 1024].bool()))
        self.words = torch.cat(words)
        self.numeric = None
        if policy.config.numeric_tags:
            self.numeric = (samples.numeric.flatten(1).float() - policy.numeric_mean) / policy.numeric_std
        self.state = samples.state.float() if policy.task.needs_state else None  # normalised, as the head's

    def __call__(self, estimator, index: torch.Tensor, parts: bool = False):
        """What the head reads at these frames (``from_pooled``), or with ``parts`` the goal
        and the family's logits that fitting scores."""
        text = self.text[index]
        vision = self.pooled[self.vision_rows[index]] if self.vision_rows is not None else None
        read = estimator.parts if parts else estimator.from_pooled
        return read(vision, self.words[text], self.numeric[text] if self.numeric is not None else None,
                    self.state[index] if self.state is not None else None)


def _fit(inputs: EstimatorInputs, estimator, frames: np.ndarray, targets: torch.Tensor, steps: int,
         generator: torch.Generator, families: torch.Tensor | None = None) -> None:
    """Squared error of the goal, plus the cross-entropy of the family (``families``: each
    frame's index) where the estimator says it."""
    optimizer = torch.optim.AdamW(estimator.parameters(), lr=LR, weight_decay=WEIGHT_DECAY)
    pool = torch.from_numpy(frames)
    estimator.train()
    for _ in range(steps):
        index = pool[torch.randint(len(pool), (BATCH,), generator=generator)]
        goal, logits = inputs(estimator, index, parts=True)
        loss = ((goal - targets[index]) ** 2).mean()
        if logits is not None:
            loss = loss + torch.nn.functional.cross_entropy(logits, families[index])
        optimizer.zero_grad(set_to_none=True)
        loss.backward()
        optimizer.step()
    estimator.eval()


@torch.no_grad()
def _predict(inputs: EstimatorInputs, estimator, frames: np.ndarray, block: int = 2048) -> torch.Tensor:
    return torch.cat([inputs(estimator, torch.from_numpy(frames[k:k + block])) for k in range(0, len(frames), block)])


def fit_task_path(policy, samples, seed: int, out: Path, progress: bool = False) -> dict:
    """Fit the cross-fitted estimates (set on ``samples``, saved to ``out/task_estimates.npy``)
    and the policy's own estimator on every plan; returns the fit's report (also
    ``out/task_fit.json``). The head's numeric statistics must be set already. With
    ``task_training_estimate="labels"`` the head's estimates are the targets themselves and
    only the policy's own estimator is fitted (its report then gives the in-sample error)."""
    from tqdm import tqdm

    from wolfvla.policy.vla.fast_head import POSE_DIM, TaskEstimator

    config = policy.config
    labels = samples.task_labels
    mean, std = labels.mean(0), np.maximum(labels.std(0), 1e-3)  # cos of the heading error may not vary
    targets = torch.from_numpy((labels - mean) / std).float()
    families = torch.from_numpy(samples.task_family).long() if config.task_family else None
    fold = plan_folds(samples.plan, config.task_folds, seed)
    labels_only = config.task_training_estimate == "labels"  # the head reads the targets: no folds to fit
    folds = 0 if labels_only else int(fold.max()) + 1
    estimates = torch.zeros(len(targets), policy.task.dim)
    generator = torch.Generator().manual_seed(seed)
    template, inputs = policy.task, EstimatorInputs(policy, samples)
    statistics = (samples.state_mean[:POSE_DIM], samples.state_scale[:POSE_DIM], torch.from_numpy(mean),
                  torch.from_numpy(std))
    template.set_statistics(*statistics)
    with torch.random.fork_rng():  # the head's batches and flow noise draw as without the fit
        for k in tqdm(range(folds + 1), desc="fitting the task estimator", unit="fit", disable=not progress):
            if k < folds:
                estimator = TaskEstimator(*template.arguments)
                estimator.set_statistics(*statistics)
                held_out = np.flatnonzero(fold == k)
                _fit(inputs, estimator, np.flatnonzero(fold != k), targets, config.task_steps, generator, families)
                estimates[held_out] = _predict(inputs, estimator, held_out)
            else:
                _fit(inputs, template, np.arange(len(targets)), targets, config.task_steps, generator, families)
    if labels_only:
        estimates = targets.clone() if families is None else \
            torch.cat([targets, torch.nn.functional.one_hot(families, policy.task.families).float()], dim=-1)
        fitted = _predict(inputs, template, np.arange(len(targets)))  # in-sample: only how well it fits
        kind = "in_sample"
    else:
        fitted, kind = estimates, "cross_fitted"
    error = (fitted[:, :len(TARGETS)].numpy() - targets.numpy()) * std
    samples.task_estimate = estimates
    np.save(out / ESTIMATES, estimates.numpy())
    report = {"frames": len(targets), "plans": int(len(set(samples.plan.tolist()))), "folds": folds,
              "steps_per_fit": config.task_steps, "head_reads": config.task_training_estimate,
              f"{kind}_rmse": dict(zip(TARGETS, np.sqrt((error ** 2).mean(0)).round(4).tolist())),
              "target_std": dict(zip(TARGETS, labels.std(0).round(4).tolist()))}
    if families is not None:  # how often the family read from the words is the episode's
        report[f"{kind}_family_accuracy"] = round(float((fitted[:, len(TARGETS):].argmax(-1) == families)
                                                        .float().mean()), 4)
    write_text_atomically(out / REPORT, json.dumps(report, indent=1))
    return report


def load_task_estimates(samples, out: Path) -> None:
    """A resumed run's cross-fitted estimates, as its first start fitted them."""
    samples.task_estimate = torch.from_numpy(np.load(out / ESTIMATES))
