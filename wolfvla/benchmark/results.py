"""Aggregates of an evaluation: success, soft success and delta-ROM per cell, and the
files that hold them (every file written to a temporary name, then renamed).

delta-ROM (``delta_hip``, ``delta_knee``, ``delta_ankle``) pools the step ROMs of the
cell's *successful* episodes, actual against their references, normalised by the
reference set's ``max_t' mu_R(t', m)`` (``metrics.rom_normaliser``); NaN when the cell
has no success. ``delta_*_all`` is the same over every episode (fallen ones up to the
fall), reported beside it; ``rom_*_mu``/``_sigma`` and ``rom_ref_*_mu``/``_sigma`` are
the statistics across steps behind them (radians).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd

from wolfvla.benchmark.metrics import ROM_METRICS, delta_rom, mu_sigma
from wolfvla.files import write_text_atomically

STAIRS = ("stairs_up", "stairs_up_down")


def _pooled(records: list[dict], key: str, metric: str) -> list[float]:
    return [value for r in records for value in r[key][metric]]


def aggregate(records: list[dict], normaliser: dict[str, float]) -> pd.DataFrame:
    """One row per (family, horizon, distractors): rates in percent, delta-ROM in percent."""
    groups: dict[tuple, list[dict]] = {}
    for record in records:
        groups.setdefault((record["family"], record["horizon"], bool(record["distractors"])), []).append(record)
    rows = []
    for (family, horizon, distractors), part in groups.items():
        won = [r for r in part if r["success"]]
        soft = [r["soft_success"] for r in part if r["soft_success"] is not None]
        row = {"family": family, "horizon": horizon, "distractors": distractors, "episodes": len(part),
               "success": 100.0 * np.mean([r["success"] for r in part]),
               "soft_success": 100.0 * np.mean(soft) if soft else np.nan,
               "fell": 100.0 * np.mean([r["fell"] for r in part]),
               "min_nearest_train_distance": min_unseen_distance(part, default=np.nan)}
        for m in ROM_METRICS:
            actual, reference = _pooled(won, "rom_steps", m), _pooled(won, "rom_reference_steps", m)
            row[f"delta_{m}"] = delta_rom(actual, reference, normaliser[m])
            row[f"delta_{m}_all"] = delta_rom(_pooled(part, "rom_steps", m), _pooled(part, "rom_reference_steps", m),
                                              normaliser[m])
            row[f"rom_{m}_mu"], row[f"rom_{m}_sigma"] = mu_sigma(actual)
            row[f"rom_ref_{m}_mu"], row[f"rom_ref_{m}_sigma"] = mu_sigma(reference)
        rows.append(row)
    return pd.DataFrame(rows)


def min_unseen_distance(records: list[dict], default=None):
    """The smallest recorded distance to a training task (``default`` when none was)."""
    return min((r["nearest_train_distance"] for r in records if r.get("nearest_train_distance") is not None),
               default=default)


def write_results(records: list[dict], table: pd.DataFrame, out: Path, policy: str, config: dict,
                  normaliser: dict) -> None:
    """``aggregate.csv`` and ``summary.json``: the records the reports read (the paper's
    tables of one evaluation: ``wolfvla.reports.evaluation_tables``)."""
    out = Path(out)
    write_text_atomically(out / "aggregate.csv", table.to_csv(index=False))
    summary = {"policy": policy, "config": config, "episodes": len(records),
               "success": float(np.mean([r["success"] for r in records])) * 100 if records else None,
               "rom_normaliser": normaliser,
               "unseen": {"min_nearest_train_distance": min_unseen_distance(records)}}
    write_text_atomically(out / "summary.json", json.dumps(summary, indent=1, default=str))


def pool_seeds(folder: Path | str) -> Path:
    """One evaluation of a policy trained with several seeds: ``folder/seed<S>/`` each hold
    the protocol's records of one seed's run, on the same protocol; their episodes are
    aggregated together into ``folder/aggregate.csv`` and ``summary.json`` (with the seeds
    named), and ``folder/protocol.json`` is the seeds' common protocol. The seeds' own
    folders keep the episodes; nothing is copied twice."""
    from wolfvla.files import read_json_lines

    folder = Path(folder)
    runs = sorted(p.parent for p in folder.glob("seed*/aggregate.csv"))
    if not runs:
        raise FileNotFoundError(f"no finished seed<S>/ evaluation under {folder}")
    protocols = [json.loads((run / "protocol.json").read_text()) for run in runs]
    summaries = [json.loads((run / "summary.json").read_text()) for run in runs]
    for run, protocol, summary in zip(runs[1:], protocols[1:], summaries[1:]):
        if protocol["protocol"] != protocols[0]["protocol"] or summary["rom_normaliser"] != summaries[0]["rom_normaliser"]:
            raise ValueError(f"{run} was examined on another protocol than {runs[0]}: seeds pool only on one protocol")
    per_run = [read_json_lines(run / "episodes.jsonl") for run in runs]
    if any(sorted(r["key"] for r in part) != sorted(r["key"] for r in per_run[0]) for part in per_run[1:]):
        raise ValueError(f"the seeds under {folder} did not run the same episodes")
    records = [r for part in per_run for r in part]
    normaliser = summaries[0]["rom_normaliser"]  # the reference set's record; its "normaliser" the values
    write_results(records, aggregate(records, normaliser["normaliser"]), folder, protocols[0]["policy"],
                  {**summaries[0]["config"], "seeds": [run.name for run in runs]}, normaliser)
    write_text_atomically(folder / "protocol.json", json.dumps(
        {**protocols[0], "seeds": {run.name: p["policy"] for run, p in zip(runs, protocols)}}, indent=1))
    return folder
