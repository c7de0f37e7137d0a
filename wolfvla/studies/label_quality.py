"""The label-quality report of a DAgger dataset: how often the OC expert recovers from the
states the learner visited, from the time-index knot and from the knot nearest in phase.

    wolfvla dagger-labels --dataset OUT/round-1/dataset --out OUT/round-1/labels

The measurement is ``wolfvla.dagger.label_quality.measure_label_quality``; this writes
``label_quality.json`` (settings and per-family counts), ``samples.jsonl`` (one line per
sampled state: its frame, both knots, both runs) and ``label_quality.md`` (the table,
each rate with its 95% Wilson interval).
"""

from __future__ import annotations

import json
from pathlib import Path

from wolfvla.files import json_default, write_text_atomically

COLUMNS = ("family", "states", "recovers at time index", "recovers at nearest phase", "only at nearest",
           "only at time", "shifted", "mean |shift| (knots)")


def label_quality_table(result: dict) -> str:
    """The markdown table of ``measure_label_quality``'s result."""
    from wolfvla.intervals import rate_with_interval

    settings = result["settings"]
    lines = [f"Label quality of `{settings['dataset']}`: the expert alone from {settings['samples_per_family']} "
             f"sampled visited states per family (seed {settings['seed']}), to the plan's end and "
             f"{settings['extra_steps']} steps more; recovered = no fall and the feet midpoint within "
             f"{settings['final_error_m']} m of the plan's end. Nearest phase: within "
             f"{settings['window']} knots of the time index, the one nearest it among those within "
             f"{settings['tolerance_m']} m of the nearest.",
             "", "| " + " | ".join(COLUMNS) + " |", "|" + "---|" * len(COLUMNS)]
    for family, s in result["families"].items():
        if not s["n"]:
            continue
        cells = [f"**{family}**" if family == "all" else family, str(s["n"]),
                 rate_with_interval(s["recovered_time"], s["n"]), rate_with_interval(s["recovered_nearest"], s["n"]),
                 str(s["nearest_only"]), str(s["time_only"]), str(s["shifted"]), f"{s['mean_abs_shift']:.1f}"]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def write_label_quality(out: Path | str, result: dict) -> list[Path]:
    """The three files in ``out``; returns their paths."""
    out = Path(out)
    summary = {"settings": result["settings"], "families": result["families"]}
    samples = "".join(json.dumps(r, default=json_default) + "\n" for r in result["samples"])
    return [write_text_atomically(out / "label_quality.json", json.dumps(summary, indent=1, default=json_default)),
            write_text_atomically(out / "samples.jsonl", samples),
            write_text_atomically(out / "label_quality.md", label_quality_table(result))]
