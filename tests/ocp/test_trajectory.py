"""Trajectories save, load and reproduce exactly."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np

from wolfvla.ocp import make_skill, synthesize
from wolfvla.trajectory import ARRAYS, Trajectory


def test_save_load_round_trip(small_trajectories, tmp_path):
    traj = small_trajectories["turn"]
    path = traj.save(tmp_path / "turn.npz")
    assert path.exists() and path.with_suffix(".json").exists()
    assert not list(tmp_path.glob("*.part.*"))
    loaded = Trajectory.load(path)
    for name in ARRAYS:
        np.testing.assert_array_equal(getattr(loaded, name), getattr(traj, name))
    assert loaded.report == json.loads(json.dumps(traj.report))
    assert loaded.id == traj.id


def test_same_parameters_same_trajectory(small_trajectories):
    again = synthesize(make_skill("walk_forward", distance=0.5))
    first = small_trajectories["walk_forward"]
    np.testing.assert_array_equal(again.q, first.q)
    np.testing.assert_array_equal(again.tau, first.tau)
    assert again.id == first.id


def _solve_cli(*args):
    return subprocess.run([sys.executable, "-m", "wolfvla.cli", "solve", *args],
                          capture_output=True, text=True)


def test_cli_solve_prints_report(tmp_path):
    out = tmp_path / "squat.npz"
    result = _solve_cli("squat", "--param", "height=0.95", "--out", str(out))
    assert result.returncode == 0, result.stderr
    report = json.loads(result.stdout)
    for key in ("family", "converged", "iterations", "solve_s", "motion_s", "max_joint_limit_ratio",
                "max_torque_ratio", "friction_cone_ok", "final_target_error_m", "accepted"):
        assert key in report
    assert report["accepted"] and out.exists()


def test_cli_bad_input_exits_2_without_file(tmp_path):
    for args in (["walk_fwd"], ["walk_forward", "--param", "distance=-1"],
                 ["stairs_up", "--param", "rise=1.0"], ["walk_forward", "--param", "nope=1"],
                 ["walk_forward", "--param", "distance"]):
        out = tmp_path / "x.npz"
        result = _solve_cli(*args, "--out", str(out))
        assert result.returncode == 2, (args, result.stderr)
        assert "error" in result.stderr
        assert not list(tmp_path.iterdir())


def test_two_processes_saving_one_trajectory_do_not_collide(tmp_path):
    """Two evaluations may solve the same reference at once: each writes under its own
    temporary name, and both saves succeed."""
    import multiprocessing

    context = multiprocessing.get_context("spawn")
    with context.Pool(2) as pool:
        paths = pool.starmap(_save_small, [(str(tmp_path / "same"), i) for i in range(6)])
    assert set(paths) == {str(tmp_path / "same.npz")}
    assert not list(tmp_path.glob("*.part*"))


def _save_small(path: str, seed: int) -> str:
    n = 40
    traj = Trajectory(family="squat", params={"height": 0.8}, seed=0, dt=0.03, t=np.arange(n) * 0.03,
                      q=np.full((n, 32), float(seed)), v=np.zeros((n, 31)), tau=np.zeros((n - 1, 25)),
                      K=np.zeros((n - 1, 25, 62)), contacts=np.ones((n, 2), bool), feet_ref=np.zeros((n, 2, 4)),
                      com_ref=np.zeros((n - 1, 3)), forces=np.zeros((n - 1, 2, 6)), report={"accepted": True})
    for _ in range(20):
        traj.save(path)
    return str(Path(path).with_suffix(".npz"))
