"""``benchmarks/vla_small.py --train-only``: the cache is built and every run trains in its
study folder, and nothing is examined (no expert, no clone, no evaluation), so a long study
can train in one session and be examined in the next."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def load(name: str):
    sys.path.insert(0, str(ROOT / "benchmarks"))
    spec = importlib.util.spec_from_file_location(name, ROOT / "benchmarks" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module  # dataclasses look their module up
    spec.loader.exec_module(module)
    return module


def test_train_only_trains_every_run_and_examines_nothing(tmp_path, monkeypatch):
    study = load("vla_small")
    dataset = tmp_path / "dataset"
    (dataset / "meta").mkdir(parents=True)
    (dataset / "meta" / "info.json").write_text("{}")
    commands, caches = [], []
    monkeypatch.setattr(study, "run_logged", lambda command, log: commands.append((command, log)))
    import wolfvla.policy.vla.cache as cache

    monkeypatch.setattr(cache, "build_feature_cache", lambda *a, **k: caches.append(a))
    out = tmp_path / "study"
    monkeypatch.setattr(sys, "argv", ["vla_small.py", "--dataset", str(dataset), "--out", str(out), "--seeds", "0",
                                      "--rungs", "wolfvla", "default_free_nats", "--train-only", "--jobs", "1"])
    study.main()
    assert caches and caches[0][2] == out / "cache"
    verbs = [command[command.index("wolfvla.cli") + 1] for command, _ in commands]
    assert verbs == ["train", "train"]  # no evaluate: not the expert, not the clone, not the runs
    folders = sorted(command[command.index("--out") + 1] for command, _ in commands)
    assert folders == [str(out / "eval" / "wolfvla" / "seed0" / "train"),
                       str(out / "ladder" / "default_free_nats" / "seed0" / "train")]
    free = next(command for command, _ in commands if "ladder" in command[command.index("--out") + 1])
    # the rung's setting reaches training, on the flowing defaults it was measured on (its parent's)
    assert free[free.index("--set") + 1:] == ["head=flow", "vl_path=variational", "task_frame=base",
                                              "task_vision_width=32", "task_vision_dropout=0.0", "vl_free_nats=2.0"]
    assert "--resume" in free
    assert not (out / "vla_small.md").exists()
