"""Why episodes failed: each reason from the record's end state, counted per family."""

from __future__ import annotations

import json

import pytest

from wolfvla.reports.evaluation_tables import write_evaluation_tables
from wolfvla.reports.failures import failure_reason, failure_table

AT_GOAL = {"goal_distance_m": 0.05, "heading_error_deg": 2.0, "still": True, "base_drop_m": 0.0, "squatted": False}


def _record(family, success=False, fell=False, soft=None, **end):
    return {"family": family, "success": success, "fell": fell, "soft_success": soft, "end": {**AT_GOAL, **end}}


@pytest.mark.parametrize("record,reason", [
    (_record("walk_forward", success=True), None),
    (_record("walk_forward", fell=True, goal_distance_m=0.01), "fell"),
    (_record("walk_forward", goal_distance_m=0.4, heading_error_deg=30.0), "far from the goal"),
    (_record("turn", heading_error_deg=30.0), "heading wrong"),
    (_record("side_walk", still=False), "still moving"),
    (_record("walk_around"), "goal not held"),
    (_record("squat", squatted=False), "not squatted deep"),
    (_record("squat", squatted=True, base_drop_m=0.08), "not back up"),
    (_record("stairs_up", soft=2 / 3), "stairs not all climbed"),
    (_record("stairs_up_down", soft=1.0, still=False), "still moving"),
    ({"family": "walk_forward", "success": False, "fell": False}, "no end state recorded"),
])
def test_each_failure_has_the_first_condition_it_missed(record, reason):
    assert failure_reason(record) == reason


def test_the_table_counts_every_episode_once_per_family(tmp_path):
    records = [_record("walk_forward", success=True), _record("walk_forward", goal_distance_m=0.5),
               _record("walk_forward", goal_distance_m=0.3), _record("squat", fell=True)]
    table = failure_table(records, ("walk_forward", "side_walk", "squat")).splitlines()
    assert table[0] == "| family | n | success | fell | far from the goal |"
    assert table[2] == "| walk_forward | 3 | 1 | 0 | 2 |" and table[3] == "| squat | 1 | 0 | 1 | 0 |"
    assert "side_walk" not in "\n".join(table)  # no episodes, no row
    assert "walk_forward 0.40 m (n=2)" in table[-1]

    folder = tmp_path / "eval"
    folder.mkdir()
    (folder / "aggregate.csv").write_text("family,horizon,distractors,episodes,success,soft_success,fell,"
                                          "delta_hip,delta_knee,delta_ankle\nwalk_forward,S,False,3,33.3,,0,,,\n")
    (folder / "summary.json").write_text(json.dumps({"policy": "clone"}))
    (folder / "episodes.jsonl").write_text("".join(json.dumps(r) + "\n" for r in records))
    assert folder / "failures.md" in write_evaluation_tables(folder)
    assert "| walk_forward | 3 | 1 | 0 | 2 |" in (folder / "failures.md").read_text()
