"""Regenerate the golden solver log of tests/ocp/test_golden.py.

Run after an intended change to the OCP (weights, references, solver settings):
    .venv/bin/python scripts/regenerate_golden.py
and commit tests/golden/ocp_walk_forward.json with the change that explains it.
"""

from __future__ import annotations

import json
from pathlib import Path

import wolfvla  # noqa: F401
from wolfvla.ocp import make_skill, synthesize

GOLDEN = Path(__file__).resolve().parents[1] / "tests" / "golden" / "ocp_walk_forward.json"
CASE = {"family": "walk_forward", "params": {"distance": 0.5}}


def golden_record(traj) -> dict:
    return {
        **CASE,
        "iterations": traj.solver["iterations"],
        "cost": traj.solver["cost"],
        "cost_history": traj.solver["history"]["cost"],
        "cost_terms": traj.cost_terms,
        "accepted": traj.accepted,
    }


def main() -> None:
    traj = synthesize(make_skill(CASE["family"], **CASE["params"]))
    GOLDEN.parent.mkdir(parents=True, exist_ok=True)
    GOLDEN.write_text(json.dumps(golden_record(traj), indent=1) + "\n")
    print(f"wrote {GOLDEN}: {traj.solver['iterations']} iterations, cost {traj.solver['cost']:.6g}")


if __name__ == "__main__":
    main()
