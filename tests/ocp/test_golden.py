"""Box-FDDP's iterations and costs on one fixed case match the stored golden log.

A change here means the OCP changed; if intended, run scripts/regenerate_golden.py.
"""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
spec = importlib.util.spec_from_file_location("regenerate_golden", ROOT / "scripts" / "regenerate_golden.py")
regenerate_golden = importlib.util.module_from_spec(spec)
spec.loader.exec_module(regenerate_golden)


def test_golden_solver_log(small_trajectories):
    golden = json.loads(regenerate_golden.GOLDEN.read_text())
    traj = small_trajectories[golden["family"]]
    assert traj.params == {**traj.params, **golden["params"]}
    record = regenerate_golden.golden_record(traj)
    assert record["iterations"] == golden["iterations"]
    assert record["accepted"] == golden["accepted"]
    assert record["cost"] == pytest.approx(golden["cost"], rel=1e-6)
    assert record["cost_history"] == pytest.approx(golden["cost_history"], rel=1e-6)
    for term, value in golden["cost_terms"].items():
        assert record["cost_terms"][term] == pytest.approx(value, rel=1e-5, abs=1e-9), term
