"""The paper-layout tables of one evaluation, written beside its results.

The benchmark writes an evaluation's records (``episodes.jsonl``, ``aggregate.csv``,
``summary.json``) and nothing else; whoever wants its tables (the CLI's ``evaluate``, the
main job, the studies) calls ``write_evaluation_tables`` on the folder afterwards, so the
reports read the examiner's results and the examiner never imports the reports.
"""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd

from wolfvla.files import write_text_atomically
from wolfvla.reports.tables import table1, table_success


def write_evaluation_tables(folder: Path | str) -> list[Path]:
    """``table1``, ``table2`` and ``table3`` (.md and .tex) from the folder's
    ``aggregate.csv``, titled with the policy its ``summary.json`` names, and
    ``failures.md`` (why the episodes failed, ``wolfvla.reports.failures``) from its
    ``episodes.jsonl``."""
    folder = Path(folder)
    table = pd.read_csv(folder / "aggregate.csv")
    policy = json.loads((folder / "summary.json").read_text())["policy"]
    written = []
    for name, (markdown, latex) in {
        "table1": table1(table, policy),
        "table3": table_success(table, policy, per_task=True),
        "table2": table_success(table, policy, per_task=False),
    }.items():
        for suffix, text in ((".md", markdown), (".tex", latex)):
            write_text_atomically(folder / f"{name}{suffix}", text + "\n")
            written.append(folder / f"{name}{suffix}")
    if (folder / "episodes.jsonl").exists():
        from wolfvla.files import read_json_lines
        from wolfvla.ocp.skills import SKILLS
        from wolfvla.reports.failures import failure_table

        text = f"# Why {policy}'s episodes failed\n\n" + failure_table(read_json_lines(folder / "episodes.jsonl"),
                                                                        tuple(SKILLS))
        write_text_atomically(folder / "failures.md", text + "\n")
        written.append(folder / "failures.md")
    return written


def write_tables_below(folder: Path | str) -> list[Path]:
    """``write_evaluation_tables`` for every evaluation folder directly under ``folder``
    (a training run's ``validation/<step>/``, one per checkpoint)."""
    folder = Path(folder)
    found = sorted(p for p in folder.iterdir() if (p / "aggregate.csv").exists()) if folder.is_dir() else []
    return [path for evaluation in found for path in write_evaluation_tables(evaluation)]
