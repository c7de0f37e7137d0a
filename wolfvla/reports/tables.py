"""Result tables in the paper's layout, as markdown and LaTeX.

Table I: per task, success and delta HR/KR/AR for S/M/L x {No Dist., Dist.}, the
average success; for the stairs tasks "Succ." is the soft success rate and the
average column adds the standard success in brackets; an "All" row averages the
tasks. Tables II/III: success only, the "All" row (II) or every task (III).
"""

from __future__ import annotations

import warnings

import numpy as np
import pandas as pd

from wolfvla.dataset.stats import ABBREVIATIONS

HORIZONS = ("S", "M", "L")
SETTINGS = (False, True)
STAIRS = ("stairs_up", "stairs_up_down")


def _cell(table: pd.DataFrame, family: str, horizon: str, distractors: bool):
    rows = table[(table["family"] == family) & (table["horizon"] == horizon) & (table["distractors"] == distractors)]
    return rows.iloc[0] if len(rows) else None


def _nanmean(values, axis=None):
    """Mean ignoring NaN; all-NaN (a setting not evaluated) gives NaN without a warning."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        return np.nanmean(np.asarray(values, dtype=float), axis=axis)


def _fmt(value) -> str:
    return "-" if value is None or (isinstance(value, float) and np.isnan(value)) else f"{value:.1f}"


def _task_row(table, family):
    cells, successes, standard = [], [], []
    for horizon in HORIZONS:
        for distractors in SETTINGS:
            row = _cell(table, family, horizon, distractors)
            if row is None:
                cells += [None] * 4
                continue
            success = row["soft_success"] if family in STAIRS else row["success"]
            cells += [success, row["delta_hip"], row["delta_knee"], row["delta_ankle"]]
            successes.append(success)
            standard.append(row["success"])
    average = float(np.mean(successes)) if successes else None
    return cells, average, (float(np.mean(standard)) if standard else None)


def table1(table: pd.DataFrame, policy: str) -> tuple[str, str]:
    families = [f for f in ABBREVIATIONS if f in set(table["family"])]
    header = ["Tasks"] + [f"{h} {'Dist.' if d else 'No Dist.'} {m}" for h in HORIZONS for d in SETTINGS
                          for m in ("Succ.", "dHR", "dKR", "dAR")] + ["Avg. Succ."]
    body, all_cells, all_avg = [], [], []
    for family in families:
        cells, average, standard = _task_row(table, family)
        avg = _fmt(average) + (f" ({_fmt(standard)})" if family in STAIRS else "")
        body.append([ABBREVIATIONS[family]] + [_fmt(c) for c in cells] + [avg])
        all_cells.append([np.nan if c is None else c for c in cells])
        all_avg.append(np.nan if average is None else average)
    means = _nanmean(all_cells, axis=0) if all_cells else []
    body.append(["**All**"] + [_fmt(float(m)) for m in means] + [_fmt(float(_nanmean(all_avg)))])
    markdown = [f"**{policy}**", "", "| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    markdown += ["| " + " | ".join(r) + " |" for r in body]
    latex = _latex_table1(body, policy)
    return "\n".join(markdown), latex


def _latex_table1(body, policy) -> str:
    cols = "l" + "cccc" * 6 + "c"
    lines = [r"\begin{tabular}{" + cols + "}", r"\toprule",
             r"& \multicolumn{8}{c}{\textbf{S}} & \multicolumn{8}{c}{\textbf{M}} & \multicolumn{8}{c}{\textbf{L}} & \textbf{Avg.} \\",
             r"\textbf{Tasks} " + "".join(r"& \multicolumn{4}{c}{\textbf{No Dist.}} & \multicolumn{4}{c}{\textbf{Dist.}} "
                                          for _ in HORIZONS) + r"& \textbf{Succ.} \\",
             "& " + " & ".join([r"Succ. & {\tiny $\Delta$}HR & {\tiny $\Delta$}KR & {\tiny $\Delta$}AR"] * 6) + r" & \\",
             r"\midrule", r"\multicolumn{9}{l}{\textbf{" + policy + r"}} \\", r"\midrule"]
    for row in body:
        cells = [c.replace("**", "") for c in row]
        if row[0].startswith("**"):
            lines.append(r"\midrule")
            cells[0] = r"\textbf{All}"
        lines.append(" & ".join(cells) + r" \\")
    lines += [r"\bottomrule", r"\end{tabular}"]
    return "\n".join(lines)


def table_success(table: pd.DataFrame, policy: str, per_task: bool) -> tuple[str, str]:
    """Success only (stairs: soft success), S/M/L x {No Dist., Dist.} and the average."""
    families = [f for f in ABBREVIATIONS if f in set(table["family"])]
    rows = []
    values_by_task = []
    for family in families:
        values = []
        for horizon in HORIZONS:
            for distractors in SETTINGS:
                row = _cell(table, family, horizon, distractors)
                values.append(np.nan if row is None else (row["soft_success"] if family in STAIRS else row["success"]))
        values_by_task.append(values)
        rows.append([ABBREVIATIONS[family]] + [_fmt(v) for v in values] + [_fmt(float(_nanmean(values)))])
    means = _nanmean(values_by_task, axis=0)
    all_row = ["All"] + [_fmt(float(m)) for m in means] + [_fmt(float(_nanmean(means)))]
    rows = rows if per_task else [all_row]
    header = ["Tasks"] + [f"{h} {'Dist.' if d else 'No Dist.'}" for h in HORIZONS for d in SETTINGS] + ["Avg. Succ."]
    markdown = [f"**{policy}**", "", "| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    markdown += ["| " + " | ".join(r) + " |" for r in rows]
    latex = [r"\begin{tabular}{lccccccc}", r"\toprule",
             r"& \multicolumn{2}{c}{\textbf{S}} & \multicolumn{2}{c}{\textbf{M}} & \multicolumn{2}{c}{\textbf{L}} & \textbf{Avg.} \\",
             r"\textbf{Tasks} & No Dist. & Dist. & No Dist. & Dist. & No Dist. & Dist. & Succ. \\", r"\midrule",
             r"\multicolumn{8}{l}{\textbf{" + policy + r"}} \\"]
    latex += [" & ".join(r) + r" \\" for r in rows]
    latex += [r"\bottomrule", r"\end{tabular}"]
    return "\n".join(markdown), "\n".join(latex)


def comparison_table(measured: dict[str, pd.DataFrame], published: dict | None = None,
                     families: tuple[str, ...] | None = None) -> tuple[str, str]:
    """Table II's layout for several policies: the "All" success (stairs: soft success)
    per S/M/L x {No Dist., Dist.} and the average, one row per measured policy
    (``aggregate.csv`` tables) then the paper's published rows, marked. ``families``
    restricts the average to those tasks (the paper's four, say); cells a policy was not
    evaluated on read "-"."""
    from wolfvla.reports.published import SETTINGS as PUBLISHED_SETTINGS, TABLE_II_ALL

    published = TABLE_II_ALL if published is None else published
    header = ["Policy"] + [f"{h} {'Dist.' if d else 'No Dist.'}" for h in HORIZONS for d in SETTINGS] + ["Avg. Succ."]
    rows = []
    for label, table in measured.items():
        chosen = [f for f in ABBREVIATIONS if f in set(table["family"]) and (families is None or f in families)]
        values = [[np.nan if (row := _cell(table, f, h, d)) is None else
                   (row["soft_success"] if f in STAIRS else row["success"]) for h in HORIZONS for d in SETTINGS]
                  for f in chosen]
        means = _nanmean(values, axis=0) if values else [np.nan] * len(header[1:-1])
        rows.append([label] + [_fmt(float(m)) for m in means] + [_fmt(float(_nanmean(means)))])
    for label, (cells, average) in published.items():
        rows.append([label] + [_fmt(cells.get(k)) for k in PUBLISHED_SETTINGS] + [_fmt(average)])
    markdown = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    markdown += ["| " + " | ".join(r) + " |" for r in rows]
    latex = [r"\begin{tabular}{lccccccc}", r"\toprule",
             r"& \multicolumn{2}{c}{\textbf{S}} & \multicolumn{2}{c}{\textbf{M}} & \multicolumn{2}{c}{\textbf{L}} & \textbf{Avg.} \\",
             r"\textbf{Policy} & No Dist. & Dist. & No Dist. & Dist. & No Dist. & Dist. & Succ. \\", r"\midrule"]
    latex += [" & ".join(c.replace("_", r"\_") for c in r) + r" \\" for r in rows]
    latex += [r"\bottomrule", r"\end{tabular}"]
    return "\n".join(markdown), "\n".join(latex)
