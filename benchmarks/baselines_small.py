"""Table II's LeRobot baselines on the `small` protocol: ACT and Diffusion Policy trained by
``lerobot-train`` on the same dataset and observation (state and ego image) with the same
wall-clock as WOLF-VLA, each examined both ways on the 210 unseen episodes, closed loop
in MuJoCo: as LeRobot runs it (a chunk executed, then the next queried) and re-queried
every step.

    .venv/bin/python benchmarks/baselines_small.py --dataset data/small/dataset --out data/small/study \\
        [--policies act diffusion] [--budget-minutes 20] [--seed 0] [--workers 1] [--ways chunks requeried]

``--out`` is the study's results folder (``vla_small.py --out``): each baseline trains into
``eval/<policy>/train`` (LeRobot's layout and ``baseline_train.json``: the calibration, the
steps, the wall-clock) and is examined into ``eval/<policy>`` (LeRobot's chunks) and
``eval/<policy>-requeried`` (the same checkpoint, one action executed per query:
``REQUERIED``), where ``wolfvla paper`` finds them as Table II's rows and ``vla_small.py
--records`` publishes them with the study's other records. Everything resumes: a killed
training from its last checkpoint, each examination from its ``episodes.jsonl``.

Why 20 minutes: WOLF-VLA's training on `small` is its feature cache (8 min), the task
estimator's fits and the head's 25,000 steps (9 min, ``eval/wolfvla/seed0/train_log.csv``),
so its budget is about 20 min of this machine, where the baselines train their own image
encoders end to end; ``--budget-minutes`` gives them more.
"""

from __future__ import annotations

import argparse
import json
import shutil
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from vla_probe import run_logged, wolfvla  # noqa: E402
from vla_small import PROTOCOL, evaluated  # noqa: E402

from wolfvla.files import write_text_atomically  # noqa: E402

BASELINES = ("act", "diffusion")
# one action executed per query; ACT averages its overlapping chunks (LeRobot's temporal
# ensemble, ACT's own re-queried mode); Diffusion Policy re-plans from its two observations
REQUERIED = {"act": ("n_action_steps=1", "temporal_ensemble_coeff=0.01"), "diffusion": ("n_action_steps=1",)}
WAYS = ("chunks", "requeried")
RUN_FILE = "baseline_train.json"  # lerobot_baselines.RUN_FILE: written when a training has finished
BASELINE_RECORD = "baseline.json"  # beside each examination (vla_probe.RECORDS publishes it)


def checkpoint(train: Path) -> Path:
    return train / "checkpoints" / "last" / "pretrained_model"


def trained_baseline(policy: str, dataset: Path, train: Path, budget: float, seed: int, log: Path) -> Path:
    """The baseline's last checkpoint, trained (or resumed) by ``wolfvla train``. A folder
    a kill left without any checkpoint (during the calibration or before the first save)
    is started again: there is nothing in it to continue."""
    if (train / RUN_FILE).exists():
        return checkpoint(train)
    resume = (checkpoint(train) / "train_config.json").exists()
    if train.exists() and not resume:
        shutil.rmtree(train)
    run_logged(wolfvla("train", "--policy", policy, *PROTOCOL, "--dataset", str(dataset), "--seed", str(seed),
                       *(["--resume"] if resume else ["--budget-minutes", str(budget)]), "--out", str(train)), log)
    return checkpoint(train)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--dataset", type=Path, required=True)
    parser.add_argument("--out", type=Path, required=True, help="the study's results folder (vla_small.py --out)")
    parser.add_argument("--policies", nargs="+", default=list(BASELINES), choices=BASELINES)
    parser.add_argument("--budget-minutes", type=float, default=20.0, help="training wall-clock of each baseline")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--workers", type=int, default=1, help="examination workers (1 core each)")
    parser.add_argument("--ways", nargs="+", default=list(WAYS), choices=WAYS,
                        help="chunks: as LeRobot runs the checkpoint; requeried: one action per query")
    args = parser.parse_args()
    if args.budget_minutes <= 0 or args.workers < 1:
        parser.error("--budget-minutes must be positive and --workers at least 1")
    if not (args.dataset / "meta" / "info.json").exists():
        parser.error(f"--dataset {args.dataset} is not a LeRobot dataset (no meta/info.json)")
    started = time.time()
    for policy in args.policies:
        folder = args.out / "eval" / policy
        last = trained_baseline(policy, args.dataset, folder / "train", args.budget_minutes, args.seed,
                                args.out / "logs" / f"{policy}.log")
        record = json.loads((folder / "train" / RUN_FILE).read_text())
        print(f"{policy}: trained {record['settings']['steps']} steps in {record['wall_s'] / 60:.1f} min",
              file=sys.stderr)
        for way in args.ways:
            target = folder if way == "chunks" else args.out / "eval" / f"{policy}-requeried"
            settings = ["--policy-set", *REQUERIED[policy]] if way == "requeried" else []
            evaluated(["--policy", str(last), *settings], args.dataset, target, args.workers,
                      args.out / "logs" / f"{policy}-{way}.log")
            # what the records alone must say: which checkpoint ran, how, and how it was trained
            write_text_atomically(target / BASELINE_RECORD, json.dumps(
                {"policy": policy, "way": way, "checkpoint": str(last), "policy_set": list(REQUERIED[policy])
                 if way == "requeried" else [], "training": record}, indent=1))
            summary = json.loads((target / "summary.json").read_text()) if (target / "summary.json").exists() else {}
            print(f"{policy} ({way}): {target} {summary.get('success', '')}", file=sys.stderr)
    print(f"wall-clock: {(time.time() - started) / 60:.1f} min", file=sys.stderr)


if __name__ == "__main__":
    main()
