"""What a generated dataset holds, from its own files: episodes (nominal and perturbed),
plans, what generation rejected or discarded, hours of data, size on disk, the mean
episode length per family and the paper-style statistics table.

    .venv/bin/python benchmarks/dataset_summary.py data/small/dataset --name dataset_small

Writes ``benchmarks/results/<--name>.md`` (the README's dataset row cites it). Nothing
is measured here: the figures are read from the dataset's ``meta/`` files.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from results_file import Results
from wolfvla.dataset.stats import ABBREVIATIONS, statistics_markdown
from wolfvla.dataset.writer import INFO, read_episodes_table


def folder_bytes(root: Path) -> int:
    return sum(p.stat().st_size for p in root.rglob("*") if p.is_file())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("dataset", type=Path)
    parser.add_argument("--name", default="dataset", help="the results file's name")
    args = parser.parse_args()
    out = Results(args.name, f"The dataset at `{args.dataset}`", timed=False)
    info = json.loads((args.dataset / INFO).read_text())
    table = read_episodes_table(args.dataset)
    perturbed = int((table["rollout"] == "perturbed").sum())
    out.line(f"{len(table)} episodes ({len(table) - perturbed} nominal, {perturbed} perturbed) of "
             f"{table['plan_id'].nunique()} plans; {table['length_s'].sum() / 3600:.2f} h of data; "
             f"{folder_bytes(args.dataset) / 1e6:.0f} MB on disk")
    out.line(f"generation: {info['rejected_ocp']} plans rejected by the OCP, {info['rejected_execution']} by the "
             f"expert's execution, {info['discarded_perturbed']} perturbed rollouts discarded by their checks, "
             f"{info['slots_given_up']} slots given up, {info['resumed_slots']} slots resumed")
    means = table.groupby("family")["length_s"].mean()
    out.line("mean episode length: " + ", ".join(f"{ABBREVIATIONS[f]} {means[f]:.1f} s"
                                                  for f in ABBREVIATIONS if f in means))
    out.line()
    for line in statistics_markdown(table).splitlines():
        out.line(line)
    out.write()


if __name__ == "__main__":
    main()
