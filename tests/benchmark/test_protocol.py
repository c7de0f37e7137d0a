"""The protocol on the tiny preset: the expert succeeds, holding still fails."""

from __future__ import annotations

import json
import subprocess
import sys

import pandas as pd
import pytest

from wolfvla.benchmark.policies import RandomPolicy, make_policy
from wolfvla.benchmark.protocol import episode_specs, evaluate, get_benchmark


@pytest.fixture(scope="module")
def expert_and_zero(main_job):
    """The main job ran the tiny protocol for the expert and the zero policy."""
    report, _, out = main_job
    return out / "eval", report["benchmark"]["expert"], report["benchmark"]["zero"]


def test_expert_succeeds_and_zero_fails(expert_and_zero):
    out, expert, zero = expert_and_zero
    assert expert["episodes"] == zero["episodes"] == 14
    episodes = [json.loads(line) for line in (out / "expert" / "episodes.jsonl").read_text().splitlines()]
    failures = [(e["family"], e["distractors"]) for e in episodes if not e["success"]]
    assert expert["success"] >= 98.0, failures
    assert zero["success"] <= 5.0


def test_results_files(expert_and_zero):
    out, _, _ = expert_and_zero
    lines = (out / "expert" / "episodes.jsonl").read_text().splitlines()
    for line in lines:
        record = json.loads(line)
        for key in ("family", "horizon", "distractors", "seed", "success", "soft_success", "fell"):
            assert key in record
    table = pd.read_csv(out / "expert" / "aggregate.csv")
    assert set(table.columns) >= {"family", "horizon", "distractors", "success", "soft_success",
                                  "delta_hip", "delta_knee", "delta_ankle"}
    for name in ("table1", "table2", "table3"):
        assert (out / "expert" / f"{name}.md").read_text().count("|") > 10
        assert "\\begin{tabular}" in (out / "expert" / f"{name}.tex").read_text()
    assert "**All**" in (out / "expert" / "table1.md").read_text()


def test_protocol_is_seeded():
    config = get_benchmark("paper")
    specs = episode_specs(config)
    assert len(specs) == 7 * 3 * 2 * 20
    assert len({s.seed for s in specs}) == len(specs)
    assert specs == episode_specs(config)


def test_random_policy_and_bad_policy_names():
    assert RandomPolicy(seed=1).act({}).shape == (25,)
    with pytest.raises(ValueError, match="unknown policy"):
        make_policy("oracle")
    with pytest.raises(ValueError, match="needs --dataset"):
        make_policy("clone")


def test_clone_policy_trains_and_runs(tiny_dataset, tmp_path, references):
    from wolfvla.policy.clone.configuration_clone import CloneConfig
    from wolfvla.policy.clone.modeling_clone import ClonePolicy, train_clone

    root, _ = tiny_dataset
    policy = train_clone(root, CloneConfig(steps=200), out=tmp_path / "clone.pt")
    loaded = ClonePolicy.load(tmp_path / "clone.pt")
    config = get_benchmark("tiny", families=("walk_forward",))
    result = evaluate(loaded, config, tmp_path / "eval", references_dir=references.root, progress=False)
    assert result["episodes"] == 2 and policy.meta["frames"] > 0


def test_evaluate_cli_bad_input(tmp_path):
    result = subprocess.run([sys.executable, "-m", "wolfvla.cli", "evaluate", "--policy", "clone",
                             "--out", str(tmp_path / "x")], capture_output=True, text=True)
    assert result.returncode == 2 and "--dataset" in result.stderr
    result = subprocess.run([sys.executable, "-m", "wolfvla.cli", "evaluate", "--policy", "zero", "--families",
                             "fly", "--out", str(tmp_path / "y")], capture_output=True, text=True)
    assert result.returncode == 2 and "unknown task families" in result.stderr


def test_reference_cache_keys_on_the_ocp(monkeypatch):
    from wolfvla.benchmark import references
    from wolfvla.scene.tasks import sample_task

    cache = references.ReferenceCache(None)
    task = sample_task("squat", 7, "eval")
    key = cache._key(task, 7)
    assert cache._key(task, 7) == key
    monkeypatch.setattr(references, "ocp_fingerprint", lambda: "another-ocp")
    assert cache._key(task, 7) != key  # a changed OCP never serves an old reference
