"""Trajectories save, load and reproduce exactly."""

from __future__ import annotations

import json
import subprocess
import sys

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
