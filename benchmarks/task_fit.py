"""The task estimator's cross-fitted error per family, for settings of ``vl_path="task"``:
how far off the goal an estimator is on plans its fit never saw (``task_path``), before any
head is trained on it. A diagnostic that takes minutes where a closed-loop rung takes half an
hour; closed loop decides.

    .venv/bin/python benchmarks/task_fit.py --dataset data/small/dataset
        [--cache data/small/study/cache] [--variants base_state polar polar_blind ...] [--seed 0]
        [--page task_fit]

Each variant is WolfVLAConfig settings over ``head=regression, vl_path=task`` and the
estimator as it was first built (``TASK_BASE``: the base frame, a 32-wide view of the image,
no dropout, the words at 32 values), and the camera on or off; the table gives the root-mean-square error of the goal's offset (x, y, metres) and
of the heading error's sine and cosine, per family and overall. Writes
``benchmarks/results/task_fit.md`` (or ``--page``'s).
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

from results_file import Results

# the estimator the variants change (the defaults until 2026-12-24, when polar_narrow's became them)
TASK_BASE = {"task_frame": "base", "task_vision_width": 32, "task_vision_dropout": 0.0, "task_words_width": 32}
VARIANTS = {  # name: (WolfVLAConfig settings over TASK_BASE, camera on)
    "base": ({}, True),
    "base_state": ({"task_state": True}, True),
    "world": ({"task_frame": "world"}, True),
    "polar": ({"task_frame": "polar"}, True),
    "polar_narrow": ({"task_frame": "polar", "task_vision_width": 4, "task_vision_dropout": 0.5}, True),
    "polar_blind": ({"task_frame": "polar"}, False),
    "polar_blind_steps6000": ({"task_frame": "polar", "task_steps": 6000}, False),
    "polar_blind_words4": ({"task_frame": "polar", "task_words_width": 4}, False),
    "polar_narrow_words4": ({"task_frame": "polar", "task_vision_width": 4, "task_vision_dropout": 0.5,
                             "task_words_width": 4}, True),
    "polar_narrow_words2": ({"task_frame": "polar", "task_vision_width": 4, "task_vision_dropout": 0.5,
                             "task_words_width": 2}, True),
}


def fitted(dataset: Path, cache_dir: Path, settings: dict, image: bool, seed: int):
    """(report, per-frame errors [N, 4] in the targets' units, each frame's family)."""
    import numpy as np
    import torch

    from wolfvla.dataset.writer import read_episodes_table
    from wolfvla.policy.clone.processor_clone import family_from_instruction
    from wolfvla.policy.vla.cache import build_feature_cache
    from wolfvla.policy.vla.modeling_wolfvla import WolfVLAPolicy
    from wolfvla.policy.vla.processor_wolfvla import training_statistics
    from wolfvla.policy.vla.samples import CachedSamples, select_episodes
    from wolfvla.policy.vla.task_path import fit_task_path
    from wolfvla.policy.vla.train import make_config, set_input_statistics

    config = make_config(dataset, image=image, state="full", head="regression", vl_path="task",
                         **{**TASK_BASE, **settings})
    config.device = "cpu"
    episodes = select_episodes(read_episodes_table(dataset), False, None, seed)
    cache = build_feature_cache(dataset, config.vl_refresh_every, cache_dir, progress=True,
                                texts=sorted(set(episodes["instruction"])))
    torch.manual_seed(seed)
    samples = CachedSamples(dataset, cache, config, episodes=episodes, state_mode="full")
    stats = training_statistics(samples.raw_state, samples.raw_action)
    samples.normalise(stats)
    policy = WolfVLAPolicy(config)
    set_input_statistics(policy, samples, stats)  # the tags' numbers standardised as train_vla's
    with tempfile.TemporaryDirectory() as out:
        report = fit_task_path(policy, samples, seed, Path(out))
    labels = samples.task_labels
    errors = samples.task_estimate.numpy() * np.maximum(labels.std(0), 1e-3) + labels.mean(0) - labels
    texts = dict(zip(episodes["episode_index"], episodes["instruction"]))
    return report, errors, np.array([family_from_instruction(texts[e]) for e in samples.episode])


def main() -> None:
    import numpy as np

    from wolfvla.policy.vla.task_path import TARGETS

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dataset", type=Path, required=True)
    parser.add_argument("--cache", type=Path, default=Path("data/small/study/cache"))
    parser.add_argument("--variants", nargs="+", default=list(VARIANTS), choices=list(VARIANTS))
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--page", default="task_fit",
                        help="the results page written, benchmarks/results/PAGE.md (a run of a few variants "
                             "can go to a page of its own instead of replacing the whole table)")
    args = parser.parse_args()

    out = Results(args.page, "The task estimator's cross-fitted error per family", timed=False)
    out.line(f"{args.dataset}, seed {args.seed}; RMSE on plans the fit never saw: goal x, y (m), sin and cos "
             "of the heading error")
    out.line()
    out.line("| variant | family | " + " | ".join(TARGETS) + " |")
    out.line("|---|---|" + "---:|" * len(TARGETS))
    for name in args.variants:
        settings, image = VARIANTS[name]
        started = time.perf_counter()
        report, errors, families = fitted(args.dataset, args.cache, settings, image, args.seed)
        label = f"{name} ({', '.join(f'{k}={v}' for k, v in settings.items()) or 'base frame'}" \
                f"{'' if image else ', camera off'}; {time.perf_counter() - started:.0f} s)"
        for family in sorted(set(families)):
            rmse = np.sqrt((errors[families == family] ** 2).mean(0))
            out.line(f"| {label} | {family} | " + " | ".join(f"{v:.3f}" for v in rmse) + " |")
        out.line(f"| {label} | **all** | " + " | ".join(f"**{report['cross_fitted_rmse'][t]:.3f}**"
                                                      for t in TARGETS) + " |")
    out.write()


if __name__ == "__main__":
    main()
