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
from wolfvla.reports.published import TABLE_I_GROOT

HORIZONS = ("S", "M", "L")
SETTINGS = (False, True)
STAIRS = ("stairs_up", "stairs_up_down")


def success_key(family: str) -> str:
    """The record field a task is scored by: the stairs count soft success (the fraction of
    the stair levels reached), as the paper's Table I; the others success."""
    return "soft_success" if family in STAIRS else "success"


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


def _success_cells(table: pd.DataFrame, family: str) -> list[float]:
    """A task's success (stairs: soft success) per S/M/L x {No Dist., Dist.}; NaN where not run."""
    return [np.nan if (row := _cell(table, family, h, d)) is None else
            row[success_key(family)] for h in HORIZONS for d in SETTINGS]


def _task_row(table, family):
    cells, successes, standard = [], [], []
    for horizon in HORIZONS:
        for distractors in SETTINGS:
            row = _cell(table, family, horizon, distractors)
            if row is None:
                cells += [None] * 4
                continue
            success = row[success_key(family)]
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
    rows = _success_rows(table)
    means = _nanmean([_success_cells(table, family) for family in families], axis=0)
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
        values = [_success_cells(table, f) for f in chosen]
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


def _success_rows(table: pd.DataFrame) -> list[list[str]]:
    """Per task: success (stairs: soft) per S/M/L x {No Dist., Dist.}, then the average."""
    rows = []
    for family in [f for f in ABBREVIATIONS if f in set(table["family"])]:
        values = _success_cells(table, family)
        rows.append([ABBREVIATIONS[family]] + [_fmt(v) for v in values] + [_fmt(float(_nanmean(values)))])
    return rows


def ablation_table(measured: dict[str, pd.DataFrame], published: dict | None = None) -> tuple[str, str]:
    """Table III's layout: a block of per-task success rows per variant, ours (measured,
    ``aggregate.csv`` tables) first, then the paper's published blocks, marked."""
    from wolfvla.reports.published import SETTINGS as PUBLISHED_SETTINGS

    blocks = [(label, _success_rows(table)) for label, table in measured.items()]
    for label, tasks in (published or {}).items():
        rows = []
        for family in [f for f in ABBREVIATIONS if f in tasks]:
            values = [tasks[family][k] for k in PUBLISHED_SETTINGS]
            rows.append([ABBREVIATIONS[family]] + [_fmt(v) for v in values] + [_fmt(float(np.mean(values)))])
        blocks.append((f"{label} (published)", rows))
    header = ["Tasks"] + [f"{h} {'Dist.' if d else 'No Dist.'}" for h in HORIZONS for d in SETTINGS] + ["Avg. Succ."]
    markdown = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    latex = [r"\begin{tabular}{lccccccc}", r"\toprule",
             r"& \multicolumn{2}{c}{\textbf{S}} & \multicolumn{2}{c}{\textbf{M}} & \multicolumn{2}{c}{\textbf{L}} & \textbf{Avg.} \\",
             r"\textbf{Tasks} & No Dist. & Dist. & No Dist. & Dist. & No Dist. & Dist. & Succ. \\"]
    for label, rows in blocks:
        markdown.append(f"| **{label}** |" + " |" * (len(header) - 1))
        markdown += ["| " + " | ".join(r) + " |" for r in rows]
        latex += [r"\midrule", r"\multicolumn{8}{l}{\textbf{" + label.replace("_", r"\_") + r"}} \\"]
        latex += [" & ".join(r) + r" \\" for r in rows]
    latex += [r"\bottomrule", r"\end{tabular}"]
    return "\n".join(markdown), "\n".join(latex)


def _overall(table: pd.DataFrame, column: str) -> float:
    """An episode-weighted rate over every cell of an ``aggregate.csv`` table."""
    return float(np.average(table[column], weights=table["episodes"])) if len(table) else float("nan")


def _markdown_and_latex(header: list[str], rows: list[list[str]], columns: str) -> tuple[str, str]:
    markdown = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    markdown += ["| " + " | ".join(r) + " |" for r in rows]
    def tex(cells):
        return " & ".join(c.replace("_", r"\_").replace("%", r"\%") for c in cells) + r" \\"

    latex = [r"\begin{tabular}{" + columns + "}", r"\toprule", tex(header), r"\midrule", *map(tex, rows),
             r"\bottomrule", r"\end{tabular}"]
    return "\n".join(markdown), "\n".join(latex)


def robustness_table(results: dict[str, dict[str, pd.DataFrame]], push: dict) -> tuple[str, str]:
    """Success and falls per policy on the same episodes without and with pushes
    (``results[policy]["nominal" | "push"]``: ``aggregate.csv`` tables; standard success)."""
    header = ["Policy", "Episodes", "Success %", f"Success % pushed ({push['count']} x {push['force_n']:g} N)",
              "Change", "Fell %", "Fell % pushed"]
    rows = []
    for policy, settings in results.items():
        nominal, pushed = settings.get("nominal"), settings.get("push")
        if nominal is None or pushed is None:
            continue
        a, b = _overall(nominal, "success"), _overall(pushed, "success")
        rows.append([policy, str(int(nominal["episodes"].sum())), _fmt(a), _fmt(b), f"{b - a:+.1f}",
                     _fmt(_overall(nominal, "fell")), _fmt(_overall(pushed, "fell"))])
    return _markdown_and_latex(header, rows, "lrrrrrr")


SAFETY_LIMITS = ("position", "velocity", "torque")


def safety_rows(records: list[dict]) -> dict | None:
    """Totals of the episodes' safety records (None when no episode has one)."""
    safety = [r["safety"] for r in records if r.get("safety")]
    if not safety:
        return None
    steps = sum(s["steps"] for s in safety)
    out = {"episodes": len(safety), "steps": steps}
    for limit in SAFETY_LIMITS:
        out[f"{limit}_violations"] = sum(s[f"{limit}_violations"] for s in safety)
        out[f"{limit}_worst_ratio"] = max(s[f"{limit}_worst_ratio"] for s in safety)
    per_m = [s["energy_per_m"] for s in safety if s.get("energy_per_m") is not None]
    out["energy_per_m"] = float(np.median(per_m)) if per_m else float("nan")
    out["moving_episodes"] = len(per_m)
    return out


def safety_table(records: dict[str, list[dict]], reference: str = "expert") -> tuple[str, str]:
    """Per policy: limit violations (joint-steps, and the worst ratio to the limit; for the
    torque, the servo's demanded torque against the clamp) and the median energy per metre
    over the episodes in which the base travelled, with its ratio to ``reference``'s."""
    header = ["Policy", "Episodes", "Steps"] + [f"{limit} {what}" for limit in SAFETY_LIMITS
                                                for what in ("violations", "worst ratio")] + ["J/m (median)",
                                                                                              f"J/m / {reference}"]
    totals = {policy: t for policy, part in records.items() if (t := safety_rows(part)) is not None}
    base = totals.get(reference, {}).get("energy_per_m", float("nan"))
    rows = []
    for policy, t in totals.items():
        cells = [policy, str(t["episodes"]), str(t["steps"])]
        for limit in SAFETY_LIMITS:
            cells += [str(t[f"{limit}_violations"]), f"{t[f'{limit}_worst_ratio']:.2f}"]
        ratio = t["energy_per_m"] / base if np.isfinite(base) and base > 0 else float("nan")
        rows.append(cells + [_fmt(t["energy_per_m"]), "-" if not np.isfinite(ratio) else f"{ratio:.2f}"])
    return _markdown_and_latex(header, rows, "lrr" + "rr" * len(SAFETY_LIMITS) + "rr")


PAPER_FAMILIES = tuple(TABLE_I_GROOT)  # the paper's Table I tasks
INTERVALS_INTRO = ("Success per task (stairs: soft success, as Table I) with its 95% Wilson interval and the counts "
                   "behind it. Averages are unweighted means of the task rates: over the paper's four tasks (WF, WA, "
                   "W.CS.U, W.CS.U/D; like for like with its Table I) and over all seven; '-' where a policy was not "
                   "examined on every task the average needs. The interval beside an average is the Wilson "
                   "interval of the pooled counts (the same rate when every task has the same number of episodes).")


def episode_score(record: dict) -> float:
    """An episode's success in [0, 1]: on the stairs the fraction of levels it reached (the
    paper's SSR, 0 when the record has none), elsewhere 0 or 1."""
    return float(record.get(success_key(record["family"])) or 0.0)


def task_counts(records: list[dict], family: str) -> tuple[float, int]:
    """(summed score, episodes) of one task, so that score / episodes is the rate Table I
    prints. On the stairs the score is the SSR, so the sum may be fractional: an episode
    that climbed one of three levels adds 1/3, not a success. A Wilson interval of such a
    mean is conservative (an outcome in [0, 1] with mean p varies at most p (1 - p))."""
    return sum(episode_score(r) for r in records if r["family"] == family), sum(r["family"] == family for r in records)


def _average_cell(counts: dict[str, tuple[float, int]], families: tuple[str, ...]) -> str:
    from wolfvla.intervals import wilson_interval

    if not all(counts.get(f, (0, 0))[1] for f in families):
        return "-"
    mean = 100 * float(np.mean([k / n for k, n in (counts[f] for f in families)]))
    k, n = (sum(counts[f][i] for f in families) for i in (0, 1))
    low, high = wilson_interval(k, n)
    return f"{mean:.1f} [{100 * low:.0f}, {100 * high:.0f}] (n={n})"


def success_intervals_table(records: dict[str, list[dict]]) -> tuple[str, str]:
    """One row per policy (or variant) from its episode records: every task's success with
    its 95% Wilson interval and counts, the averages over the paper's four tasks and all
    seven, and the falls."""
    from wolfvla.intervals import rate_with_interval

    families = [f for f in ABBREVIATIONS if any(r["family"] == f for part in records.values() for r in part)]
    header = ["Policy", "Episodes"] + [ABBREVIATIONS[f] for f in families] + ["Avg. paper's 4", "Avg. all 7", "Fell"]
    rows = []
    for label, part in records.items():
        counts = {f: task_counts(part, f) for f in families}
        cells = [rate_with_interval(k, n) if n else "-" for k, n in counts.values()]
        rows.append([label, str(len(part)), *cells, _average_cell(counts, PAPER_FAMILIES),
                     _average_cell(counts, tuple(ABBREVIATIONS)), str(sum(bool(r["fell"]) for r in part))])
    return _markdown_and_latex(header, rows, "lr" + "r" * (len(families) + 3))
