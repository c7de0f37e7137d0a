"""The dataset statistics table in the layout of the paper's Table "WOLF-VLA dataset
episode statistics": episodes and average episode length per task."""

from __future__ import annotations

import pandas as pd

ABBREVIATIONS = {
    "walk_forward": "WF", "walk_around": "WA", "stairs_up": "W.CS.U", "stairs_up_down": "W.CS.U/D",
    "side_walk": "SW", "turn": "T", "squat": "SQ",
}


def statistics_table(episodes: pd.DataFrame) -> pd.DataFrame:
    rows = []
    for family, abbreviation in ABBREVIATIONS.items():
        part = episodes[episodes["family"] == family]
        if len(part):
            rows.append({"Task": abbreviation, "# Episodes": len(part), "Avg. episode length(s)": part["length_s"].mean()})
    rows.append({"Task": "Total", "# Episodes": len(episodes),
                 "Avg. episode length(s)": episodes["length_s"].mean() if len(episodes) else 0.0})
    return pd.DataFrame(rows)


def statistics_markdown(episodes: pd.DataFrame) -> str:
    table = statistics_table(episodes)
    lines = ["| Task | # Episodes | Avg. episode length(s) |", "|---|---:|---:|"]
    for _, row in table.iterrows():
        bold = row["Task"] == "Total"
        cells = [str(row["Task"]), str(int(row["# Episodes"])), f"{row['Avg. episode length(s)']:.1f}"]
        lines.append("| " + " | ".join(f"**{c}**" if bold else c for c in cells) + " |")
    hours = episodes["length_s"].sum() / 3600 if len(episodes) else 0.0
    lines.append("")
    lines.append(f"{len(episodes)} episodes, {hours:.3f} hours "
                 f"({(episodes['rollout'] == 'perturbed').sum() if len(episodes) else 0} perturbed rollouts).")
    return "\n".join(lines)
