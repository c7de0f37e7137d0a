"""``benchmarks/vla_small.py --train-only``: the cache is built and every run trains in its
study folder, and nothing is examined (no expert, no clone, no evaluation), so a long study
can train in one session and be examined in the next; and ``benchmarks/vla_probe.py
--from-records``, the probe's table made from its published records alone."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import pytest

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
                                              "task_vision_width=32", "task_vision_dropout=0.0", "state_encoding=raw",
                                              "head_dist_numbers=true", "task_training_estimate=cross_fitted",
                                              "vl_free_nats=2.0"]
    default = next(command for command, _ in commands if "eval" in command[command.index("--out") + 1])
    assert "--set" not in default  # the default rung: the package's defaults, nothing pinned
    assert "--resume" in free
    assert not (out / "vla_small.md").exists()


def test_the_probe_table_is_rewritten_from_published_records_alone(tmp_path, monkeypatch):
    """``vla_probe.py --from-records DIR``: every run published under ``DIR/vla_probe`` (flat
    records, no checkpoints) makes a row, the training figures read from its flat
    ``train_log.csv``, and the reading after the notes marker survives."""
    import json

    probe = load("vla_probe")
    records = tmp_path / "results"
    run = records / "vla_probe" / "wolfvla" / "seed0"
    run.mkdir(parents=True)
    episode = {"success": True, "fell": False, "steps": 110, "reference_steps": 100, "wall_s": 3.0}
    (run / "episodes.jsonl").write_text("\n".join(json.dumps({**episode, "success": k < 3}) for k in range(4)))
    (run / "aggregate.csv").write_text("")
    (run / "train_log.csv").write_text("step,loss,grad_norm,lr,samples_per_s,elapsed_s,vl_nats\n"
                                       "50,0.5,1,1e-3,3000,60,\n100,0.25,1,1e-3,5000,120,\n")
    (records / "vla_probe.md").write_text(f"old table\n\n{probe.NOTES}\n## A reading\n")
    monkeypatch.setattr(sys, "argv", ["vla_probe.py", "--from-records", str(records)])
    probe.main()
    table = (records / "vla_probe.md").read_text()
    row = next(line for line in table.splitlines() if line.startswith("| wolfvla | full | 0 |"))
    assert "(3/4)" in row and "| 1.10 | 2.0 | 5000 | 0.250 |" in row
    assert "old table" not in table and table.endswith(f"{probe.NOTES}\n## A reading\n")
    monkeypatch.setattr(sys, "argv", ["vla_probe.py", "--from-records", str(tmp_path / "nothing")])
    with pytest.raises(SystemExit):
        probe.main()


def test_clone_seeds_train_with_their_seed_and_pool_in_the_table(tmp_path, monkeypatch):
    """``--clone-seeds``: each seed is trained by ``wolfvla train --seed S`` and examined from
    its own checkpoint into ``eval/clone-seed<S>``; the table gives each seed's row and the
    seeds pooled with ``eval/clone``."""
    import json

    study = load("vla_small")
    commands = []
    monkeypatch.setattr(study, "run_logged", lambda command, log: commands.append(command))
    out, dataset = tmp_path / "study", tmp_path / "dataset"
    study.clone_seed(out, dataset, 1)
    train, examine = commands
    assert train[train.index("wolfvla.cli") + 1] == "train" and train[train.index("--seed") + 1] == "1"
    checkpoint = str(out / "eval" / "clone-seed1" / "train" / "clone.pt")
    assert train[train.index("--out") + 1] == str(Path(checkpoint).parent)
    assert examine[examine.index("wolfvla.cli") + 1] == "evaluate"
    assert examine[examine.index("--checkpoint") + 1] == checkpoint
    assert examine[examine.index("--out") + 1] == str(out / "eval" / "clone-seed1")
    for folder, wins in (("clone", 1), ("clone-seed1", 2)):  # walk-forward: 1 of 2, then 2 of 2
        (out / "eval" / folder).mkdir(parents=True, exist_ok=True)
        (out / "eval" / folder / "aggregate.csv").write_text("")
        (out / "eval" / folder / "episodes.jsonl").write_text("\n".join(
            json.dumps({"family": "walk_forward", "key": f"wf/{k}", "success": k < wins, "fell": False})
            for k in range(2)))
    table = study.write_table(out, "test").read_text()
    rows = {line.split(" | ")[0].strip("| *"): line for line in table.splitlines() if line.startswith("| ")}
    assert "(1/2)" in rows["clone"] and "(2/2)" in rows["clone seed1"]
    assert "(3/4)" in rows["clone, 2 seeds pooled"]
    # fell, then held (the hard successes) close each row
    assert rows["clone"].endswith("| 0 | 1 |") and rows["clone, 2 seeds pooled"].endswith("| 0 | 3 |")


def test_baselines_train_once_and_are_examined_both_ways(tmp_path, monkeypatch):
    """``benchmarks/baselines_small.py``: a baseline trains with the budget, a killed one
    resumes from its checkpoint, one killed before any checkpoint starts again, and each
    is examined as LeRobot runs it and re-queried, its way and training written beside it."""
    import json

    baselines = load("baselines_small")
    study = sys.modules["vla_small"]
    dataset = tmp_path / "dataset"
    (dataset / "meta").mkdir(parents=True)
    (dataset / "meta" / "info.json").write_text("{}")
    out = tmp_path / "study"
    commands = []

    def run(command, log):
        commands.append(command)
        target = Path(command[command.index("--out") + 1])
        target.mkdir(parents=True, exist_ok=True)
        if "train" in command:
            (target / "baseline_train.json").write_text(json.dumps({"settings": {"steps": 7}, "wall_s": 60.0}))
        else:
            (target / "aggregate.csv").write_text("")

    monkeypatch.setattr(baselines, "run_logged", run)
    monkeypatch.setattr(study, "run_logged", run)
    killed_late = baselines.checkpoint(out / "eval" / "act" / "train")
    killed_late.mkdir(parents=True)
    (killed_late / "train_config.json").write_text("{}")
    killed_early = out / "eval" / "diffusion" / "train"
    killed_early.mkdir(parents=True)
    (killed_early / "stale").write_text("")
    monkeypatch.setattr(sys, "argv", ["baselines_small.py", "--dataset", str(dataset), "--out", str(out),
                                      "--budget-minutes", "20"])
    baselines.main()
    trains = [c for c in commands if c[c.index("wolfvla.cli") + 1] == "train"]
    assert [c[c.index("--policy") + 1] for c in trains] == ["act", "diffusion"]
    assert "--resume" in trains[0] and "--budget-minutes" not in trains[0]
    assert trains[1][trains[1].index("--budget-minutes") + 1] == "20.0" and "--resume" not in trains[1]
    assert not (killed_early / "stale").exists()
    evaluations = {c[c.index("--out") + 1]: c for c in commands if c[c.index("wolfvla.cli") + 1] == "evaluate"}
    assert sorted(evaluations) == sorted(str(out / "eval" / name)
                                         for name in ("act", "act-requeried", "diffusion", "diffusion-requeried"))
    requeried = evaluations[str(out / "eval" / "act-requeried")]
    assert requeried[requeried.index("--policy-set") + 1:][:2] == ["n_action_steps=1", "temporal_ensemble_coeff=0.01"]
    assert "--policy-set" not in evaluations[str(out / "eval" / "act")]
    record = json.loads((out / "eval" / "act-requeried" / "baseline.json").read_text())
    assert record["way"] == "requeried" and record["training"]["settings"]["steps"] == 7
    # a second run finds everything done and runs nothing
    commands.clear()
    baselines.main()
    assert commands == []
