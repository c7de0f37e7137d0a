"""The README's main job runs end to end on the tiny preset (the session's ``main_job``
up to WOLF-VLA; the whole job in one call with ``-m slow``)."""

from __future__ import annotations

import json

import av
import pytest

from wolfvla.config import get_preset


def _episodes(folder):
    return [json.loads(line) for line in (folder / "episodes.jsonl").read_text().splitlines()]


def _rates_of(records) -> dict:
    """What a report must say of these episodes (percent, as the protocol rounds them)."""
    return {"episodes": len(records),
            "success": round(100.0 * sum(r["success"] for r in records) / len(records), 1),
            "fell": round(100.0 * sum(r["fell"] for r in records) / len(records), 1)}


def test_standing_stage(main_job):
    report, figures, _ = main_job
    stand = report["stand"]
    assert not stand["fell"] and stand["simulator_warnings"] == {}
    assert stand["base_height_drift_m"] < 0.02
    assert (figures / "standing.png").stat().st_size > 10_000


def test_video_has_every_frame(main_job):
    _, figures, _ = main_job
    with av.open(str(figures / "standing_ego.mp4")) as container:
        frames = list(container.decode(video=0))
    assert len(frames) == round(get_preset("tiny").stand.video_s / 0.03) + 1
    assert (frames[0].height, frames[0].width) == (224, 224)


def test_ocp_dataset_and_figures(main_job):
    report, figures, out = main_job
    assert report["ocp"]["accepted"]
    assert report["dataset"]["valid"], report["dataset"]["problems"]
    assert report["dataset"]["episodes"] >= 2 * len(get_preset("tiny").dataset.families)
    assert "**Total**" in report["dataset"]["statistics"]
    assert (figures / "ocp_walk_forward.png").exists() and (figures / "fig1_snapshots.png").exists()


def test_benchmark_stage(main_job):
    report, _, out = main_job
    bench = report["benchmark"]
    assert set(bench) == {"expert", "stand", "zero", "clone", "clone_nominal_only", "wolfvla"}
    assert bench["expert"]["success"] >= 98.0 and bench["stand"]["success"] == bench["zero"]["success"] == 0.0
    for name in bench:  # the report, the episodes and the tables say the same
        folder = out / "eval" / name
        assert {k: bench[name][k] for k in ("episodes", "success", "fell")} == _rates_of(_episodes(folder)), name
        assert (folder / "table1.md").read_text().startswith(f"**{name}**")


def test_tiny_vla_trains_selects_and_is_evaluated(tiny_vla):
    """The whole path: cache -> training -> validation choice -> LeRobot loading -> protocol."""
    from lerobot.policies.factory import get_policy_class

    from wolfvla.benchmark.protocol import get_benchmark
    from wolfvla.config import get_preset

    vla, run = tiny_vla["report"], tiny_vla["run"]
    steps = get_preset("tiny").vla.steps
    assert vla["steps"] == steps and vla["episodes"] == len(get_benchmark("tiny").families) * 2
    records = _episodes(tiny_vla["eval"])
    assert {k: vla[k] for k in ("episodes", "success", "fell")} == _rates_of(records)
    assert vla["min_nearest_train_distance"] == min(r["nearest_train_distance"] for r in records) >= 0.5
    config = json.loads((run / "checkpoints" / "last" / "pretrained_model" / "config.json").read_text())
    assert config["type"] == "wolfvla" and config["chunk_size"] == 1 and config["n_action_steps"] == 1
    assert (config["head"], config["vl_path"], config["task_frame"]) == ("regression", "task", "polar")
    assert config["task_steps"] == 200  # the tiny preset's short task fits
    # LeRobot's own loading takes the checkpoint, the task estimator fitted (its statistics set)
    policy = get_policy_class("wolfvla").from_pretrained(run / "checkpoints" / "last" / "pretrained_model")
    assert policy.config.num_inference_steps == 4
    assert float(policy.task.target_mean.abs().sum()) > 0 and (run / "task_fit.json").exists()
    validation = json.loads((run / "validation.json").read_text())
    assert validation["protocol"]["split"] == "validation"
    assert [r["step"] for r in validation["checkpoints"]] == [steps // 2, steps]
    assert (run / "checkpoints" / "best").resolve().name == f"{vla['chosen_step']:06d}"
    assert vla["validation_success"] == max(r["success"] for r in validation["checkpoints"])  # the best one
    assert {r["policy"] for r in records} == {"wolfvla"}
    lines = (run / "train_log.csv").read_text().splitlines()
    assert lines[0].startswith("step,loss") and len(lines) == 1 + steps // get_preset("tiny").vla.log_every
    assert (run / "loss.png").exists()


@pytest.mark.slow
def test_the_whole_main_job_in_one_call(tmp_path, references):
    """``run_main_job`` as the README's first command runs it: every stage, its own checks
    passed, the studies and the paper at the end (the session's fixture stops before them)."""
    from wolfvla.pipeline import main_job_passed, run_main_job

    report = run_main_job(get_preset("tiny"), figures_dir=tmp_path / "figures", out_dir=tmp_path / "run",
                          workers=2, references_dir=references.root)
    assert list(report) == ["preset", "stand", "ocp", "dataset", "figures", "benchmark", "studies", "paper"]
    assert main_job_passed(report), report["benchmark"]
    assert set(report["studies"]["ablations"]) == set(get_preset("tiny").ablations.variants)
    assert set(report["studies"]["robustness"]) == {"expert", "clone", "clone_nominal_only", "wolfvla"}
    assert report["paper"]["written"] > 0 and (tmp_path / "run" / "paper" / "table3.md").exists()
