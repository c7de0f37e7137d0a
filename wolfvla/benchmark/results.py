"""Aggregates of an evaluation: success, soft success and delta-ROM per cell."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd

from wolfvla.benchmark.metrics import ROM_METRICS

STAIRS = ("stairs_up", "stairs_up_down")


def aggregate(records: list[dict]) -> pd.DataFrame:
    """One row per (family, horizon, distractors): rates in percent, delta-ROM in percent.

    delta-ROM is normalised, for each joint, by the largest mean reference ROM of any
    task over the whole evaluation (paper, eq. delta-ROM).
    """
    frame = pd.DataFrame(records)
    for m in ROM_METRICS:
        frame[f"rom_{m}"] = [r["rom"][m] for r in records]
        frame[f"rom_ref_{m}"] = [r["rom_reference"][m] for r in records]
    reference_by_task = {t: {m: part[f"rom_ref_{m}"].mean() for m in ROM_METRICS}
                         for t, part in frame.groupby("family")}
    scale = {m: max(v[m] for v in reference_by_task.values()) for m in ROM_METRICS}
    rows = []
    for (family, horizon, distractors), part in frame.groupby(["family", "horizon", "distractors"], sort=False):
        actual = {family: {m: part[f"rom_{m}"].mean() for m in ROM_METRICS}}
        reference = {family: {m: part[f"rom_ref_{m}"].mean() for m in ROM_METRICS}}
        deltas = {m: 100.0 * abs(actual[family][m] - reference[family][m]) / scale[m] if scale[m] > 0 else np.nan
                  for m in ROM_METRICS}
        soft = part["soft_success"].dropna()
        rows.append({
            "family": family, "horizon": horizon, "distractors": bool(distractors), "episodes": len(part),
            "success": 100.0 * part["success"].mean(),
            "soft_success": 100.0 * soft.mean() if len(soft) else np.nan,
            "fell": 100.0 * part["fell"].mean(),
            **{f"delta_{m}": deltas[m] for m in ROM_METRICS},
        })
    return pd.DataFrame(rows)


def write_results(records: list[dict], table: pd.DataFrame, out: Path, policy: str, config: dict) -> None:
    from wolfvla.reports.tables import table1, table_success

    out = Path(out)
    table.to_csv(out / "aggregate.csv", index=False)
    for name, (markdown, latex) in {
        "table1": table1(table, policy),
        "table3": table_success(table, policy, per_task=True),
        "table2": table_success(table, policy, per_task=False),
    }.items():
        (out / f"{name}.md").write_text(markdown + "\n")
        (out / f"{name}.tex").write_text(latex + "\n")
    (out / "summary.json").write_text(json.dumps({"policy": policy, "config": config,
                                                  "episodes": len(records)}, indent=1, default=str))


