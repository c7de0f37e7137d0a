"""An evaluation's tables come from the results the benchmark left on disk: the
benchmark writes records only, the reports read them."""

from __future__ import annotations

import pandas as pd

from wolfvla.benchmark.results import write_results
from wolfvla.reports.evaluation_tables import write_tables_below


def _cell(family, distractors, success, delta):
    return {"family": family, "horizon": "S", "distractors": distractors, "episodes": 1, "success": success,
            "soft_success": float("nan"), "fell": 0.0, "delta_hip": delta, "delta_knee": delta, "delta_ankle": delta}


def test_tables_are_written_from_the_results_on_disk(tmp_path):
    validation = tmp_path / "run" / "validation"
    table = pd.DataFrame([_cell("walk_forward", False, 100.0, 1.5), _cell("walk_forward", True, 0.0, float("nan"))])
    write_results([{"success": True}, {"success": False}], table, validation / "000004", "step-4 policy", {}, {})
    (validation / "000004" / "not an evaluation").mkdir()
    (validation / "notes").mkdir()
    assert sorted(p.name for p in (validation / "000004").iterdir()) == ["aggregate.csv", "not an evaluation",
                                                                         "summary.json"]  # records only

    written = write_tables_below(validation)

    assert sorted(p.name for p in written) == sorted(f"table{n}.{s}" for n in (1, 2, 3) for s in ("md", "tex"))
    table1 = (validation / "000004" / "table1.md").read_text().splitlines()
    assert table1[0] == "**step-4 policy**"  # the policy its summary.json names
    assert table1[4].startswith("| WF | 100.0 | 1.5 | 1.5 | 1.5 | 0.0 | - | - | - |")  # read back from the csv
    assert "| All | 100.0 | 0.0 | - | - | - | - | 50.0 |" in (validation / "000004" / "table2.md").read_text()
    assert not list((validation / "notes").iterdir())
