"""Bad input to the CLI: exit status 2, one line naming the problem, nothing written."""

from __future__ import annotations

import json
import os
import pickle
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from wolfvla.cli import main
from wolfvla.trajectory import Trajectory


def _trajectory(knots: int = 3) -> Trajectory:
    """A small well-formed trajectory (files only: never executed)."""
    n = knots + 1
    return Trajectory(family="squat", params={"height": 0.8}, seed=0, dt=0.03, t=np.arange(n) * 0.03,
                      q=np.zeros((n, 32)), v=np.zeros((n, 31)), tau=np.zeros((knots, 25)),
                      K=np.zeros((knots, 25, 62)), contacts=np.ones((n, 2), bool), feet_ref=np.zeros((n, 2, 4)),
                      com_ref=np.zeros((knots, 3)), forces=np.zeros((knots, 2, 6)), report={"accepted": True})


@pytest.fixture
def bad_trajectories(tmp_path) -> dict[str, Path]:
    """A garbage .npz, a truncated real one (each with a valid .json) and a missing one."""
    real = _trajectory(40).save(tmp_path / "real.npz")
    garbage = tmp_path / "garbage.npz"
    garbage.write_bytes(os.urandom(2000))
    garbage.with_suffix(".json").write_text(real.with_suffix(".json").read_text())
    truncated = tmp_path / "truncated.npz"
    truncated.write_bytes(real.read_bytes()[: real.stat().st_size // 2])
    truncated.with_suffix(".json").write_text(real.with_suffix(".json").read_text())
    return {"garbage": garbage, "truncated": truncated, "missing": tmp_path / "missing.npz"}


def _assert_usage_error(code: int, err: str, command: str, *names: str) -> None:
    assert code == 2, err
    assert "Traceback" not in err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith(f"wolfvla {command}: error: "), err
    for name in names:
        assert name in lines[0], (name, err)


def _listing(folder: Path) -> list[str]:
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*"))


# -- trajectories -----------------------------------------------------------------------------
def test_trajectory_load_names_unreadable_files(bad_trajectories, tmp_path):
    for kind in ("garbage", "truncated"):
        with pytest.raises(ValueError, match="not a readable trajectory"):
            Trajectory.load(bad_trajectories[kind])
    with pytest.raises(FileNotFoundError):
        Trajectory.load(bad_trajectories["missing"])
    partial = tmp_path / "partial.npz"  # a real npz without the gains
    np.savez(partial, **{name: np.zeros(2) for name in ("t", "q", "v", "tau")})
    partial.with_suffix(".json").write_text(bad_trajectories["garbage"].with_suffix(".json").read_text())
    with pytest.raises(ValueError, match="'K'"):
        Trajectory.load(partial)


@pytest.mark.parametrize("kind", ["garbage", "truncated", "missing"])
def test_execute_and_preview_refuse_a_bad_trajectory(bad_trajectories, tmp_path, capsys, kind):
    path = bad_trajectories[kind]
    before = _listing(tmp_path)
    code = main(["execute", str(path), "--out", str(tmp_path / "episode")])
    _assert_usage_error(code, capsys.readouterr().err, "execute", path.stem)
    code = main(["preview", str(path), "--html", str(tmp_path / "x.html")])
    _assert_usage_error(code, capsys.readouterr().err, "preview", path.stem)
    assert _listing(tmp_path) == before


# -- calibrate-noise --------------------------------------------------------------------------
@pytest.mark.parametrize("argv, names", [
    (["--plans", "0"], ["--plans", "0"]),
    (["--rollouts", "0"], ["--rollouts", "0"]),
    (["--families", "squat", "moonwalk"], ["moonwalk"]),
])
def test_calibrate_noise_refuses_bad_counts_and_families(capsys, argv, names):
    code = main(["calibrate-noise", *argv])
    _assert_usage_error(code, capsys.readouterr().err, "calibrate-noise", *names)


# -- generate ---------------------------------------------------------------------------------
def test_generate_with_ray_backend_needs_ray(tmp_path):
    out = tmp_path / "dataset"
    code = ("import sys; sys.modules['ray'] = None; from wolfvla.cli import main; "
            f"sys.exit(main(['generate', '--backend', 'ray', '--families', 'squat', '--out', {str(out)!r}]))")
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    _assert_usage_error(run.returncode, run.stderr, "generate", "Ray")
    assert _listing(tmp_path) == []


def test_generate_dart_per_plan_sets_the_rollouts_and_refuses_a_negative_count(tmp_path, capsys):
    from wolfvla.config import get_preset
    from wolfvla.generate import with_overrides

    tiny = get_preset("tiny").dataset
    grown = with_overrides(tiny, ("squat",), episodes=10, dart_per_plan=4)
    assert grown.perturbed_per_plan == 4 and grown.episodes_per_plan == 5
    assert grown.plans_per_family == 2  # --episodes counts the grown plans' rollouts
    code = main(["generate", "--families", "squat", "--dart-per-plan", "-1", "--out", str(tmp_path / "ds")])
    _assert_usage_error(code, capsys.readouterr().err, "generate", "--dart-per-plan")
    assert _listing(tmp_path) == []


def test_generate_refuses_an_output_it_cannot_write(tmp_path, capsys):
    blocker = tmp_path / "a_file"
    blocker.write_text("not a folder")
    for out in (blocker / "dataset", blocker):
        code = main(["generate", "--families", "squat", "--out", str(out)])
        _assert_usage_error(code, capsys.readouterr().err, "generate", str(blocker), "not a folder")
    assert _listing(tmp_path) == ["a_file"] and blocker.read_text() == "not a folder"
    code = main(["generate", "--families", "squat", "--out", "/proc/wolfvla-dataset"])  # root cannot write there
    _assert_usage_error(code, capsys.readouterr().err, "generate", "/proc", "not writable")
    assert not Path("/proc/wolfvla-dataset").exists()


def test_writability_probe_leaves_nothing(tmp_path):
    from wolfvla.generate import check_writable

    check_writable(tmp_path / "new" / "deeper" / "dataset")
    assert _listing(tmp_path) == []


# -- evaluate and the clone checkpoint ---------------------------------------------------------
class _Payload:
    """Unpickling this would create ``marker``: a checkpoint that runs code."""

    def __init__(self, marker: Path):
        self.marker = marker

    def __reduce__(self):
        return (open, (str(self.marker), "w"))


def _payload_checkpoint(tmp_path: Path) -> tuple[Path, Path]:
    marker = tmp_path / "code_ran"
    path = tmp_path / "payload.pt"
    path.write_bytes(pickle.dumps({"config": _Payload(marker)}, protocol=2))
    return path, marker


def test_clone_checkpoint_round_trip_and_refuses_code(tmp_path):
    from wolfvla.policy.clone.configuration_clone import CloneConfig
    from wolfvla.policy.clone.modeling_clone import ClonePolicy, _MLP

    config = CloneConfig(width=8, depth=1)
    stats = {"x_mean": np.zeros(4), "x_std": np.ones(4), "y_mean": np.zeros(2), "y_std": np.ones(2)}
    policy = ClonePolicy(_MLP(4, 2, 8, 1), stats, config, {"dataset": "d", "frames": 3, "final_loss": 0.5})
    loaded = ClonePolicy.load(policy.save(tmp_path / "clone.pt"))
    assert loaded.config == config and loaded.meta == policy.meta
    x = np.ones((1, 4), np.float32)
    import torch

    with torch.no_grad():
        assert np.allclose(loaded.net(torch.from_numpy(x)).numpy(), policy.net(torch.from_numpy(x)).numpy())

    payload, marker = _payload_checkpoint(tmp_path)
    with pytest.raises(ValueError, match="not a clone checkpoint"):
        ClonePolicy.load(payload)
    assert not marker.exists()
    (tmp_path / "garbage.pt").write_bytes(os.urandom(500))
    with pytest.raises(ValueError, match="not a clone checkpoint"):
        ClonePolicy.load(tmp_path / "garbage.pt")


def test_evaluate_refuses_bad_checkpoint_and_out(tmp_path, capsys):
    payload, marker = _payload_checkpoint(tmp_path)
    garbage = tmp_path / "garbage.pt"
    garbage.write_bytes(os.urandom(500))
    out = tmp_path / "eval"
    for checkpoint in (tmp_path / "missing.pt", garbage, payload):
        code = main(["evaluate", "--policy", "clone", "--checkpoint", str(checkpoint), "--out", str(out)])
        _assert_usage_error(code, capsys.readouterr().err, "evaluate", "--checkpoint", checkpoint.name)
    assert not marker.exists() and not out.exists()
    taken = tmp_path / "results.txt"
    taken.write_text("keep me")
    code = main(["evaluate", "--policy", "zero", "--out", str(taken)])
    _assert_usage_error(code, capsys.readouterr().err, "evaluate", "--out", str(taken), "not a folder")
    assert taken.read_text() == "keep me"


def test_evaluate_refuses_a_policy_that_is_neither_built_in_nor_a_checkpoint(tmp_path, capsys):
    out = tmp_path / "eval"
    code = main(["evaluate", "--policy", str(tmp_path / "nowhere"), "--out", str(out)])
    _assert_usage_error(code, capsys.readouterr().err, "evaluate", "nowhere", "built-in")
    folder = tmp_path / "not_a_checkpoint"
    folder.mkdir()
    code = main(["evaluate", "--policy", str(folder), "--out", str(out)])
    _assert_usage_error(code, capsys.readouterr().err, "evaluate", "not a LeRobot checkpoint")
    assert not out.exists()


def test_train_refuses_bad_input_before_any_work(tmp_path, capsys):
    out = tmp_path / "run"
    code = main(["train", "--dataset", str(tmp_path / "missing"), "--out", str(out)])
    _assert_usage_error(code, capsys.readouterr().err, "train", "missing", "not a dataset")
    code = main(["train", "--dataset", str(tmp_path), "--out", str(out), "--set", "nonsense"])
    _assert_usage_error(code, capsys.readouterr().err, "train", "not a dataset")
    assert not out.exists()


def test_train_refuses_unknown_settings_and_a_finished_run(tiny_vla, tmp_path, capsys):
    out = tmp_path / "run"
    code = main(["train", "--dataset", str(tiny_vla["dataset"]), "--out", str(out), "--set", "widht=3"])
    _assert_usage_error(code, capsys.readouterr().err, "train", "widht")
    code = main(["train", "--dataset", str(tiny_vla["dataset"]), "--out", str(tiny_vla["run"]),
                 "--cache", str(tiny_vla["cache"])])
    _assert_usage_error(code, capsys.readouterr().err, "train", "resume")
    assert not out.exists()


# -- studies and the paper ---------------------------------------------------------------------
@pytest.mark.parametrize("extra,names", [
    (["--variants", "full", "bogus"], ["bogus", "no_vision"]),
    (["--steps", "0"], ["--steps"]),
    (["--steps", "10", "--budget-minutes", "5"], ["--budget-minutes"]),
    (["--budget-minutes", "-1"], ["--budget-minutes"]),
    (["--episodes", "0"], ["--episodes"]),
    (["--families", "flying"], ["flying"]),
    ([], ["not a dataset"]),
])
def test_ablate_bad_input(tmp_path, capsys, extra, names):
    out = tmp_path / "ablations"
    code = main(["ablate", "--preset", "tiny", "--dataset", str(tmp_path / "none"), "--out", str(out), *extra])
    _assert_usage_error(code, capsys.readouterr().err, "ablate", *names)
    assert not out.exists()


@pytest.mark.parametrize("extra,names", [
    (["--policies", "mystery"], ["mystery", "mystery=PATH"]),
    (["--policies", "clone"], ["clone.pt", "does not exist"]),
    (["--push", "0"], ["at least one push"]),
    (["--workers", "0"], ["--workers"]),
])
def test_robustness_bad_input(tmp_path, capsys, extra, names):
    out = tmp_path / "robustness"
    code = main(["robustness", "--preset", "tiny", "--runs", str(tmp_path), "--out", str(out), *extra])
    _assert_usage_error(code, capsys.readouterr().err, "robustness", *names)
    assert not out.exists()


def test_paper_bad_input(tmp_path, capsys):
    code = main(["paper", "--preset", "tiny", "--runs", str(tmp_path)])
    _assert_usage_error(code, capsys.readouterr().err, "paper", "wolfvla run --preset tiny")
    (tmp_path / "tiny").mkdir()
    (tmp_path / "file").write_text("x")
    code = main(["paper", "--preset", "tiny", "--runs", str(tmp_path), "--out", str(tmp_path / "file")])
    _assert_usage_error(code, capsys.readouterr().err, "paper", "not a folder")


def test_paper_from_records_of_another_preset_or_of_none_is_refused(tmp_path, capsys):
    """--results reads its preset from the records' protocol.json; one it cannot tell, or
    one that contradicts --preset, is a usage error and nothing is written."""
    records, out = tmp_path / "records", tmp_path / "paper"
    (records / "eval").mkdir(parents=True)
    code = main(["paper", "--results", str(records), "--out", str(out)])
    _assert_usage_error(code, capsys.readouterr().err, "paper", "give --preset")
    for policy, preset in (("clone", "small"), ("expert", "tiny")):
        (records / "eval" / policy).mkdir()
        (records / "eval" / policy / "protocol.json").write_text(json.dumps({"protocol": {"dataset_preset": preset}}))
    code = main(["paper", "--results", str(records), "--out", str(out)])
    _assert_usage_error(code, capsys.readouterr().err, "paper", "mixes", "small, tiny")
    (records / "eval" / "expert" / "protocol.json").unlink()
    code = main(["paper", "--preset", "tiny", "--results", str(records), "--out", str(out)])
    _assert_usage_error(code, capsys.readouterr().err, "paper", "preset small, not tiny")
    assert not out.exists()


# -- the learning commands' bad input ----------------------------------------------------------
def _fake_dataset(folder: Path) -> Path:
    """Enough of a dataset folder to pass the dataset check (never read)."""
    (folder / "meta").mkdir(parents=True)
    (folder / "meta" / "info.json").write_text("{}")
    return folder


@pytest.mark.parametrize("policy", ["wolfvla", "act"])
def test_train_refuses_zero_counts_and_an_out_it_cannot_write(tmp_path, capsys, policy):
    dataset = _fake_dataset(tmp_path / "dataset")
    blocker = tmp_path / "a_file"
    blocker.write_text("not a folder")
    before = _listing(tmp_path)
    train = ["train", "--policy", policy, "--dataset", str(dataset)]
    for flag in ("--steps", "--save-every", "--batch-size"):
        code = main([*train, "--out", str(tmp_path / "run"), flag, "0"])
        _assert_usage_error(code, capsys.readouterr().err, "train", flag, "0")
    code = main([*train, "--out", str(blocker / "run")])
    _assert_usage_error(code, capsys.readouterr().err, "train", "--out", str(blocker), "not a folder")
    code = main([*train, "--out", "/proc/wolfvla-run"])  # root cannot write there
    _assert_usage_error(code, capsys.readouterr().err, "train", "/proc", "not writable")
    assert _listing(tmp_path) == before and not Path("/proc/wolfvla-run").exists()


def _fake_checkpoint(folder: Path, state_width: int = 63, cut_short: bool = False) -> Path:
    """A LeRobot checkpoint folder: a config naming its features and real safetensors weights."""
    import json

    import torch
    from safetensors.torch import save_file

    folder.mkdir(parents=True)
    features = {"observation.state": {"type": "STATE", "shape": [state_width]},
                "observation.images.ego": {"type": "VISUAL", "shape": [3, 64, 64]}}
    (folder / "config.json").write_text(json.dumps({"type": "wolfvla", "input_features": features}))
    weights = folder / "model.safetensors"
    save_file({"w": torch.zeros(64, 64)}, str(weights))
    if cut_short:
        weights.write_bytes(weights.read_bytes()[: weights.stat().st_size // 2])
    return folder


def test_evaluate_refuses_cut_short_weights_and_another_state_before_writing(tmp_path, capsys):
    out = tmp_path / "eval"
    cut = _fake_checkpoint(tmp_path / "cut", cut_short=True)
    code = main(["evaluate", "--policy", str(cut), "--out", str(out)])
    _assert_usage_error(code, capsys.readouterr().err, "evaluate", "model.safetensors", "not readable")
    full = _fake_checkpoint(tmp_path / "full")
    code = main(["evaluate", "--policy", str(full), "--state", "proprio", "--out", str(out)])
    _assert_usage_error(code, capsys.readouterr().err, "evaluate", "--state proprio", "--state full")
    assert not out.exists()


def test_a_checkpoint_is_examined_under_the_observation_it_was_trained_on(tiny_vla, references, tmp_path, capsys):
    import json

    run = tmp_path / "proprio_blind"
    code = main(["train", "--dataset", str(tiny_vla["dataset"]), "--out", str(run), "--cache", str(tiny_vla["cache"]),
                 "--steps", "2", "--save-every", "2", "--state", "proprio", "--image", "off",
                 "--set", "mlp_width=32", "hidden_dim=32", "num_heads=2", "expert_layers=2"])
    assert code == 0, capsys.readouterr().err
    recorded = json.loads((run / "checkpoints" / "last" / "pretrained_model" / "observation.json").read_text())
    assert (recorded["state"], recorded["image"], recorded["instruction"]) == ("proprio", "off", "tagged")
    assert recorded["cache"]["vision"] in {p.name for p in tiny_vla["cache"].iterdir()}
    exam = ["evaluate", "--policy", str(run), "--families", "squat", "--horizons", "S", "--episodes", "1",
            "--references", str(references.root)]
    out = tmp_path / "eval"
    code = main([*exam, "--out", str(out)])
    assert code == 0, capsys.readouterr().err
    protocol = json.loads((out / "protocol.json").read_text())["protocol"]
    assert (protocol["state"], protocol["image"], protocol["instruction"]) == ("proprio", "off", "tagged")
    capsys.readouterr()
    refused = tmp_path / "refused"
    for flag in (["--state", "full"], ["--image", "on"], ["--instruction", "empty"]):
        code = main([*exam, *flag, "--out", str(refused)])
        _assert_usage_error(code, capsys.readouterr().err, "evaluate", " ".join(flag), "--state proprio",
                            "--image off", "--instruction tagged|paraphrased")
    code = main([*exam, "--instruction", "paraphrased", "--state", "proprio", "--out", str(refused)])
    assert code == 0 and json.loads((refused / "protocol.json").read_text())["protocol"]["instruction"] == "paraphrased"
    capsys.readouterr()
    cut = tmp_path / "cut"
    shutil.copytree(run / "checkpoints" / "last" / "pretrained_model", cut)
    weights = cut / "model.safetensors"
    weights.write_bytes(weights.read_bytes()[:-100])
    code = main([*exam, "--policy", str(cut), "--out", str(tmp_path / "cut_eval")])
    _assert_usage_error(code, capsys.readouterr().err, "evaluate", "model.safetensors")
    assert not (tmp_path / "cut_eval").exists()


@pytest.mark.parametrize("extra,names", [
    (["--rounds", "0"], "--rounds"), (["--beta", "1.5"], "beta"), (["--retrain", "none", "--rounds", "2"], "none"),
    (["--workers", "0"], "--workers"), (["--beta-decay", "2"], "--beta-decay"),
    (["--label-window", "-1"], "label_window"), (["--time-limit-factor", "0.5"], "time_limit_factor"),
    (["--train-epochs", "0"], "--train-epochs"), (["--train-epochs", "5", "--train-steps", "9"], "--train-epochs"),
])
def test_dagger_bad_input(tmp_path, capsys, extra, names):
    """One line, exit 2, nothing written (the learner is a built-in policy: nothing loads)."""
    out = tmp_path / "out"
    argv = ["dagger", "--policy", "stand", "--dataset", str(tmp_path), "--out", str(out), "--retrain", "none", *extra]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert names in err and len(err.splitlines()) == 1 and not out.exists()


def test_dagger_refuses_a_missing_dataset_or_learner(tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["dagger", "--policy", "stand", "--dataset", str(tmp_path), "--out", str(out), "--retrain",
                 "none"]) == 2
    assert "not a dataset" in capsys.readouterr().err and not out.exists()
    assert main(["dagger", "--policy", str(tmp_path / "nope.pt"), "--dataset", str(tmp_path), "--out",
                 str(out)]) == 2
    assert "not found" in capsys.readouterr().err and not out.exists()


@pytest.mark.parametrize("extra,names", [
    (["--samples-per-family", "0"], "--samples-per-family"), (["--workers", "0"], "--workers"),
    (["--window", "-1"], "--window"), ([], "no dagger episodes"),
])
def test_dagger_labels_bad_input(tmp_path, capsys, extra, names):
    """One line, exit 2, nothing written; the dataset has nominal episodes only."""
    import pandas as pd

    dataset = tmp_path / "dataset"
    (dataset / "meta").mkdir(parents=True)
    (dataset / "meta" / "info.json").write_text("{}")
    pd.DataFrame({"episode_index": [0], "plan_id": ["p"], "family": ["squat"], "rollout": ["nominal"]}).to_parquet(
        dataset / "meta" / "wolfvla_episodes.parquet")
    out = tmp_path / "out"
    assert main(["dagger-labels", "--dataset", str(dataset), "--out", str(out), *extra]) == 2
    err = capsys.readouterr().err.strip()
    assert names in err and len(err.splitlines()) == 1 and not out.exists()
    assert main(["dagger-labels", "--dataset", str(tmp_path / "nothing"), "--out", str(out)]) == 2
    assert "not a dataset" in capsys.readouterr().err and not out.exists()


def test_dagger_coverage_bad_input(tmp_path, capsys):
    """One line, exit 2, nothing written: not a dataset; a dataset without frames; an
    episode whose OC reference is missing."""
    import pandas as pd

    out = tmp_path / "out"
    assert main(["dagger-coverage", "--dataset", str(tmp_path / "nothing"), "--out", str(out)]) == 2
    assert "not a dataset" in capsys.readouterr().err and not out.exists()
    dataset = tmp_path / "dataset"
    (dataset / "meta").mkdir(parents=True)
    (dataset / "meta" / "info.json").write_text("{}")
    pd.DataFrame({"episode_index": [0], "plan_id": ["p"], "family": ["squat"], "rollout": ["nominal"]}).to_parquet(
        dataset / "meta" / "wolfvla_episodes.parquet")
    assert main(["dagger-coverage", "--dataset", str(dataset), "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert "no frames" in err and len(err.splitlines()) == 1 and not out.exists()
    (dataset / "data" / "chunk-000").mkdir(parents=True)
    pd.DataFrame({"episode_index": [0], "frame_index": [0], "observation.state": [[0.0] * 63],
                  "action": [[0.0] * 25]}).to_parquet(dataset / "data" / "chunk-000" / "file-000.parquet")
    assert main(["dagger-coverage", "--dataset", str(dataset), "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert "reference of plan p" in err and len(err.splitlines()) == 1 and not out.exists()
