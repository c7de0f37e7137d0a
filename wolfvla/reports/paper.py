"""The paper regenerated from results on disk, without training or rolling out anything.

    wolfvla paper --preset small --out paper/small

Reads a preset's results folder (``wolfvla.results_layout``) and writes each table as
markdown and LaTeX, our numbers beside the paper's published ones (marked), and the
figures: Table I (WOLF-VLA per task, horizon and setting), Table II (every evaluated
policy's "All" row), Table III (the ablations), each task's success with its 95% Wilson
interval and counts beside II and III (``*_intervals``), the dataset statistics, the
robustness and safety tables, Fig. 1 snapshots, the ROM comparison, success bars, loss curves and
the data-scaling curve. What is missing is named, with the command that makes it, in
``missing.md`` and in the returned report, never skipped in silence. Records alone
suffice (a policy's training seeds pooled, ``read_episodes``); only Fig. 1 needs the
dataset's videos.
"""

from __future__ import annotations

import json
import re
import shutil
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from wolfvla.dataset.stats import ABBREVIATIONS
from wolfvla.files import read_json_lines, write_text_atomically
from wolfvla.reports.tables import (INTERVALS_INTRO, ablation_table, comparison_table, robustness_table,
                                    safety_table, success_intervals_table, success_key, table1)
from wolfvla.results_layout import RunsLayout

POLICY_ORDER = ("wolfvla", "act", "diffusion", "clone", "clone_nominal_only", "expert", "stand", "zero")
ROM_JOINTS = ("hip", "knee", "ankle")


# -- reading results ---------------------------------------------------------------------------
def read_aggregate(folder: Path | str) -> pd.DataFrame | None:
    path = Path(folder) / "aggregate.csv"
    return pd.read_csv(path) if path.exists() else None


def read_episodes(folder: Path | str) -> list[dict]:
    """An evaluation's episode records; one pooled over training seeds (``aggregate.csv``
    beside ``seed<S>/`` folders, ``wolfvla.benchmark.results.pool_seeds``) reads every
    seed's."""
    folder = Path(folder)
    if (folder / "episodes.jsonl").exists():
        return read_json_lines(folder / "episodes.jsonl")
    return [r for path in sorted(folder.glob("seed*/episodes.jsonl")) for r in read_json_lines(path)]


def records_presets(layout: RunsLayout) -> set[str]:
    """The presets whose protocol every evaluation under ``layout`` was examined on
    (``protocol.json``'s ``dataset_preset``, seeds included): a records folder says which
    preset its commands belong to, so ``wolfvla paper --results`` need not be told."""
    files = [*layout.root.glob("eval/*/protocol.json"), *layout.root.glob("eval/*/seed*/protocol.json")]
    return {json.loads(path.read_text())["protocol"]["dataset_preset"] for path in files}


def evaluated_policies(layout: RunsLayout) -> dict[str, list[Path]]:
    """Every ``eval/<policy>`` folder with results, the paper's policies first; a policy's
    other training seeds examined beside it as ``eval/<policy>-seed<S>`` (``vla_small.py
    --clone-seeds``) are listed with it, so that its rows pool every seed's episodes."""
    root = layout.root / "eval"
    found = {p.name: p for p in sorted(root.iterdir()) if (p / "aggregate.csv").exists()} if root.is_dir() else {}
    siblings = {name: name.rsplit("-seed", 1)[0] for name in found
                if re.fullmatch(r".+-seed\d+", name) and name.rsplit("-seed", 1)[0] in found}
    policies = [n for n in found if n not in siblings]
    return {name: [found[name], *[found[s] for s in sorted(siblings) if siblings[s] == name]]
            for name in [*[n for n in POLICY_ORDER if n in policies], *[n for n in policies if n not in POLICY_ORDER]]}


POOLED_RATES = ("success", "soft_success", "fell")  # per cell, weighted by its episodes


def evaluation_table(folders: list[Path]) -> pd.DataFrame | None:
    """One policy's aggregate: its folder's, or its seeds' cells pooled: episodes summed,
    the rates weighted by them. The ROM columns are left out of a pooled one (pooling them
    needs every step's record: ``wolfvla.benchmark.results.pool_seeds``, the examiner's)."""
    if len(folders) == 1:
        return read_aggregate(folders[0])
    cells = ["family", "horizon", "distractors"]
    tables = pd.concat([read_aggregate(folder) for folder in folders], ignore_index=True)
    weighted = tables[list(POOLED_RATES)].mul(tables["episodes"], axis=0).assign(episodes=tables["episodes"])
    grouped = pd.concat([tables[cells], weighted], axis=1).groupby(cells, sort=False, dropna=False).sum(min_count=1)
    pooled = grouped[list(POOLED_RATES)].div(grouped["episodes"], axis=0).assign(episodes=grouped["episodes"])
    nearest = tables.groupby(cells, sort=False, dropna=False)["min_nearest_train_distance"].min()
    return pooled.assign(min_nearest_train_distance=nearest).reset_index()[
        [*cells, "episodes", *POOLED_RATES, "min_nearest_train_distance"]]


def evaluation_episodes(folders: list[Path]) -> list[dict]:
    return [r for folder in folders for r in read_episodes(folder)]


def ablation_results(folder: Path | str) -> dict[str, pd.DataFrame]:
    """Finished variants under an ablations folder, in the study's order: label -> aggregate."""
    folder = Path(folder)
    found = []
    for record_path in sorted(folder.glob("*/variant.json")):
        record = json.loads(record_path.read_text())
        table = read_aggregate(record_path.parent / "eval")
        if record.get("finished") and table is not None:
            found.append((record.get("index", 99), record["variant"]["label"], table))
    return {label: table for _, label, table in sorted(found, key=lambda item: item[0])}


def ablation_records(folder: Path | str) -> dict[str, list[dict]]:
    """Finished variants' episode records, in the study's order: label -> records."""
    found = []
    for record_path in sorted(Path(folder).glob("*/variant.json")):
        record = json.loads(record_path.read_text())
        if record.get("finished") and (record_path.parent / "eval" / "episodes.jsonl").exists():
            found.append((record.get("index", 99), record["variant"]["label"], read_episodes(record_path.parent / "eval")))
    return {label: records for _, label, records in sorted(found, key=lambda item: item[0])}


# -- figures -------------------------------------------------------------------------------------
def success_bars(tables: dict[str, pd.DataFrame], path: Path) -> Path:
    """Success per task (stairs: soft success) of every policy, grouped by task."""
    families = [f for f in ABBREVIATIONS if any(f in set(t["family"]) for t in tables.values())]
    fig = Figure(figsize=(max(5.0, 1.1 * len(families) * max(1, len(tables)) / 2), 3.2))
    ax = fig.subplots()
    width = 0.8 / max(1, len(tables))
    for k, (policy, table) in enumerate(tables.items()):
        values = []
        for family in families:
            part = table[table["family"] == family]
            score = part[success_key(family)].fillna(0)
            values.append(float(np.average(score, weights=part["episodes"])) if len(part) else 0.0)
        ax.bar(np.arange(len(families)) + k * width, values, width, label=policy)
    ax.set_xticks(np.arange(len(families)) + width * (len(tables) - 1) / 2, [ABBREVIATIONS[f] for f in families])
    ax.set_ylabel("success on unseen tasks [%]")
    ax.set_ylim(0, 105)
    ax.legend(fontsize=7, ncol=min(4, len(tables)))
    ax.set_title("Success per task (stairs: soft success)", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    return path


def rom_comparison(records: list[dict], policy: str, path: Path) -> Path:
    """Mean step ROM (and its spread across steps) of hip, knee and ankle per task, the
    policy's against its references', over its successful episodes (all of them when none
    succeeded, marked in the title)."""
    won = [r for r in records if r["success"]]
    chosen, which = (won, "successful episodes") if won else (records, "all episodes: none succeeded")
    families = [f for f in ABBREVIATIONS if any(r["family"] == f for r in chosen)]
    fig = Figure(figsize=(3.0 * len(ROM_JOINTS), 3.0))
    axes = fig.subplots(1, len(ROM_JOINTS), squeeze=False)[0]
    x = np.arange(len(families))
    for ax, joint in zip(axes, ROM_JOINTS):
        for offset, key, label in ((-0.2, "rom_reference_steps", "OC reference"), (0.2, "rom_steps", policy)):
            values = [[v for r in chosen if r["family"] == f for v in r[key][joint]] for f in families]
            means = [np.degrees(np.mean(v)) if v else np.nan for v in values]
            spread = [np.degrees(np.std(v)) if v else 0.0 for v in values]
            ax.bar(x + offset, means, 0.4, yerr=spread, capsize=2, label=label)
        ax.set_xticks(x, [ABBREVIATIONS[f] for f in families], fontsize=7)
        ax.set_title(f"{joint} ROM per step [deg]", fontsize=9)
    axes[0].legend(fontsize=7)
    fig.suptitle(f"{policy} against its OC references ({which})", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    return path


def loss_curves(logs: dict[str, Path], path: Path) -> Path:
    """Training loss of each run (a diagnostic: success is measured closed loop)."""
    fig = Figure(figsize=(6, 3.2))
    ax = fig.subplots()
    for label, log in logs.items():
        table = pd.read_csv(log)
        ax.semilogy(table["step"], table["loss"], label=label, lw=1)
    ax.set_xlabel("step")
    ax.set_ylabel("training loss")
    ax.legend(fontsize=6, ncol=2)
    ax.set_title("Training loss (diagnostic; success is measured closed loop)", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    return path


def scaling_figure(rows: pd.DataFrame, path: Path, title: str = "WOLF-VLA data scaling") -> Path:
    """Success against plans per family: each run, and the mean over seeds."""
    fig = Figure(figsize=(4.5, 3))
    ax = fig.subplots()
    means = rows.groupby("plans")["success"].mean()
    ax.plot(means.index, means.values, "o-", label="mean over seeds")
    ax.plot(rows["plans"], rows["success"], "k.", alpha=0.5, label="one run")
    ax.set_xscale("log")
    ax.set_xlabel("plans per family (all rollouts)")
    ax.set_ylabel("success on unseen tasks [%]")
    ax.legend(fontsize=7)
    ax.set_title(title, fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    return path


# -- the whole paper -----------------------------------------------------------------------------
@dataclass
class PaperReport:
    written: list[str] = field(default_factory=list)
    missing: list[tuple[str, str]] = field(default_factory=list)  # (what, the command that makes it)

    def to_dict(self) -> dict:
        return {"written": self.written, "missing": [{"what": w, "command": c} for w, c in self.missing]}


def _write_table(out: Path, name: str, tables: tuple[str, str], report: PaperReport, intro: str = "") -> None:
    markdown, latex = tables
    write_text_atomically(out / f"{name}.md", (intro + "\n\n" if intro else "") + markdown + "\n")
    write_text_atomically(out / f"{name}.tex", latex + "\n")
    report.written += [f"{name}.md", f"{name}.tex"]


def regenerate(layout: RunsLayout, out: Path | str, preset: str, work: RunsLayout | None = None) -> PaperReport:
    """Every table and figure whose results are on disk; the rest named as missing.

    work: the layout the missing results' commands read their dataset from and write to
    (default ``layout``). Records read from a committed folder (``--results``) name the
    working folder there, ``data/runs/<preset>``: the records hold no dataset to train on,
    and a command must not write checkpoints into the repository."""
    from wolfvla.reports import published

    work = work or layout
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    report = PaperReport()
    evaluated = evaluated_policies(layout)
    tables = {name: evaluation_table(folders) for name, folders in evaluated.items()}
    main = f"wolfvla run --preset {preset}"

    # Table I: WOLF-VLA in full, beside the paper's published GR00T success rows
    if "wolfvla" in tables:
        markdown, latex = table1(tables["wolfvla"], "WOLF-VLA (ours, measured)")
        published_block, published_tex = ablation_table({}, {"GR00T-N1": published.TABLE_I_GROOT})
        _write_table(out, "table1", (markdown + "\n\nThe paper's Table I, success only:\n\n" + published_block,
                                     latex + "\n% the paper's Table I, success only\n" + published_tex), report)
    else:
        report.missing.append(("Table I: WOLF-VLA's evaluation (eval/wolfvla)", main))

    # Table II: every evaluated policy's "All" row, beside the published baselines and GR00T
    if tables:
        rows = {**published.TABLE_II_ALL,
                "GR00T-N1 (published, Table I)": (published.TABLE_I_GROOT_ALL, published.TABLE_I_GROOT_AVERAGE)}
        _write_table(out, "table2", comparison_table(tables, rows), report,
                     "Success % (stairs: soft success), the average over the tasks each policy was examined on.")
    for baseline in ("act", "diffusion"):
        if baseline not in tables:
            report.missing.append((f"Table II: the {baseline} baseline (eval/{baseline})",
                                   f"wolfvla train --policy {baseline} --preset {preset} --dataset "
                                   f"{work.dataset} --out {work.root}/baselines/{baseline} && wolfvla evaluate "
                                   f"--policy {work.root}/baselines/{baseline} --preset {preset} --dataset "
                                   f"{work.dataset} --out {work.eval(baseline)}"))

    # the same policies per task with n and 95% intervals (Table II's cells are averages)
    if tables:
        _write_table(out, "table2_intervals", success_intervals_table(
            {name: evaluation_episodes(folders) for name, folders in evaluated.items()}), report, INTERVALS_INTRO)

    # Table III: the ablations
    variants = ablation_results(layout.ablations)
    if variants:
        _write_table(out, "table3", ablation_table(variants, published.TABLE_III), report)
        _write_table(out, "table3_intervals", success_intervals_table(ablation_records(layout.ablations)), report,
                     INTERVALS_INTRO)
    else:
        report.missing.append(("Table III: the ablations (ablations/)", f"wolfvla ablate --preset {preset}"))

    # the dataset statistics
    episodes_table = layout.dataset / "meta" / "wolfvla_episodes.parquet"
    if episodes_table.exists():
        from wolfvla.dataset.stats import statistics_markdown

        episodes = pd.read_parquet(episodes_table)
        paper_rows = ["| Task | # Episodes | Avg. episode length(s) |", "|---|---:|---:|"]
        paper_rows += [f"| {ABBREVIATIONS[f]} | {n} | {s:.1f} |" for f, (n, s) in published.DATASET_STATISTICS.items()]
        n, s = published.DATASET_STATISTICS_TOTAL
        paper_rows.append(f"| **Total** | **{n}** | **{s:.0f}** |")
        markdown = ("Ours (measured):\n\n" + statistics_markdown(episodes) + "\n\nThe paper's (published):\n\n"
                    + "\n".join(paper_rows))
        from wolfvla.dataset.stats import statistics_table

        table = statistics_table(episodes)
        latex = [r"\begin{tabular}{lcc}", r"\toprule",
                 r"\textbf{Task} & \textbf{\# Episodes} & \textbf{Avg. episode length(s)} \\", r"\midrule"]
        latex += [f"{r['Task']} & {int(r['# Episodes'])} & {r['Avg. episode length(s)']:.1f} \\\\"
                  for _, r in table.iterrows()]
        latex += [r"\bottomrule", r"\end{tabular}"]
        _write_table(out, "dataset_statistics", (markdown, "\n".join(latex)), report)
        from wolfvla.reports.dataset_figures import SNAPSHOTS, dataset_snapshots

        recorded = layout.dataset / SNAPSHOTS  # drawn from the frames when the records were published
        if (layout.dataset / "meta" / "info.json").exists():  # the frames: the whole dataset, not its records
            report.written.append(dataset_snapshots(layout.dataset, out / SNAPSHOTS).name)
        elif recorded.exists():
            shutil.copyfile(recorded, out / SNAPSHOTS)
            report.written.append(SNAPSHOTS)
        else:
            report.missing.append(("Fig. 1's snapshots (the dataset's videos)", main))
    else:
        report.missing.append(("the dataset statistics and Fig. 1 (dataset/)", main))

    # robustness and safety
    robustness_root = layout.root / "robustness"
    pushed = {p.name: {s: read_aggregate(p / s) for s in ("nominal", "push")}
              for p in sorted(robustness_root.iterdir())} if robustness_root.is_dir() else {}
    pushed = {p: s for p, s in pushed.items() if all(t is not None for t in s.values())}
    if pushed:
        push = json.loads((robustness_root / next(iter(pushed)) / "push" / "protocol.json").read_text())
        _write_table(out, "robustness", robustness_table(pushed, push["protocol"]["push"]), report,
                     "The same episodes without and with seeded torso pushes; standard success.")
    else:
        report.missing.append(("the robustness table (robustness/)", f"wolfvla robustness --preset {preset}"))
    records, borrowed = {}, []  # per policy: its evaluation's episodes, else its unpushed robustness ones
    for name in sorted({*evaluated, *pushed}, key=lambda n: (POLICY_ORDER.index(n) if n in POLICY_ORDER else 99, n)):
        own = evaluation_episodes(evaluated[name]) if name in evaluated else []
        if not any(r.get("safety") for r in own) and name in pushed:
            own = read_episodes(robustness_root / name / "nominal")
            borrowed.append(name)
        records[name] = own
    if any(r.get("safety") for part in records.values() for r in part):
        source = f" Episodes of the robustness study's unpushed runs for: {', '.join(borrowed)}." if borrowed else ""
        _write_table(out, "safety", safety_table(records), report,
                     "Limit violations in joint-steps (a joint over its limit for one 30 ms step) and the worst "
                     "ratio to the limit; torque: the servo's demanded torque against its clamp. Energy: the "
                     "median over episodes whose base travelled at least 0.25 m." + source)
    else:
        report.missing.append(("the safety table (episodes with safety records)",
                               f"{main} (evaluations made before the safety meter are not measured)"))

    # figures
    if tables:
        report.written.append(success_bars(tables, out / "success_bars.png").name)
    for name in [n for n in ("wolfvla", "clone") if n in records and records[n]]:
        report.written.append(rom_comparison(records[name], name, out / f"rom_{name}.png").name)
    logs = {"WOLF-VLA": layout.vla / "train_log.csv"} if (layout.vla / "train_log.csv").exists() else {}
    logs.update({f"WOLF-VLA {p.parent.name}": p for p in sorted(layout.eval("wolfvla").glob("seed*/train_log.csv"))})
    logs.update({p.parent.parent.name: p for p in sorted(layout.ablations.glob("*/train/train_log.csv"))})
    if logs:
        report.written.append(loss_curves(logs, out / "loss_curves.png").name)
    else:
        report.missing.append(("the loss curves (vla/train_log.csv)", main))
    scaling = layout.scaling / "scaling.csv"
    if scaling.exists():
        report.written.append(scaling_figure(pd.read_csv(scaling), out / "scaling.png").name)
        write_text_atomically(out / "scaling.md", (layout.scaling / "scaling.md").read_text())
        report.written.append("scaling.md")
    else:
        report.missing.append(("the data-scaling curve (scaling/scaling.csv)",
                               f"python benchmarks/vla_scaling.py --dataset {work.dataset} --preset {preset} "
                               f"--out {work.scaling}"))

    lines = ["# Missing results", ""] + [f"- {what}: `{command}`" for what, command in report.missing]
    write_text_atomically(out / "missing.md", "\n".join(lines if report.missing else ["# Nothing missing"]) + "\n")
    write_text_atomically(out / "paper.json", json.dumps(report.to_dict(), indent=1))
    return report
