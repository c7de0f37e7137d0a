"""The training-length test's table, from the records in this folder and ../clone-cut/eval/:
the clone trained 8000 steps (clone-cut's rounds) against 24,000 or more, on the same data
and seed, closed loop on the `small` protocol's 210 unseen episodes.

    .venv/bin/python benchmarks/results/dagger/clone-epochs/table.py
"""

import sys
from pathlib import Path

HERE = Path(__file__).parent
sys.path.insert(0, str(HERE.parents[2]))
from vla_small import FAMILIES, average, episodes, family_rates, paired_overall  # noqa: E402

from wolfvla.intervals import mcnemar_exact, rate_with_interval  # noqa: E402
from wolfvla.reports.tables import PAPER_FAMILIES  # noqa: E402

CUT = HERE.parent / "clone-cut" / "eval"
ROWS = [  # (data, steps, seed, folder, the 8000-step run on the same data and seed)
    ("DART (round 0)", "8,000", 0, CUT / "round-0", None),
    ("DART (round 0)", "24,000", 0, HERE / "r0-steps24k", CUT / "round-0"),
    ("DART (round 0)", "24,671 (40 epochs)", 0, HERE / "study-clone-40-epochs", CUT / "round-0"),
    ("+ DAgger round 1", "8,000", 0, CUT / "round-1", None),
    ("+ DAgger round 1", "24,000", 0, HERE / "r1-steps24k", CUT / "round-1"),
    ("+ DAgger rounds 1-2", "8,000", 0, CUT / "round-2", None),
    ("+ DAgger rounds 1-2", "8,000", 1, CUT / "round-2-seed1", None),
    ("+ DAgger rounds 1-2", "8,000", 2, CUT / "round-2-seed2", None),
    ("+ DAgger rounds 1-2", "24,000", 0, HERE / "r2-steps24k", CUT / "round-2"),
    ("+ DAgger rounds 1-2", "24,000", 1, HERE / "r2-steps24k-seed1", CUT / "round-2-seed1"),
    ("+ DAgger rounds 1-2", "24,000", 2, HERE / "r2-steps24k-seed2", CUT / "round-2-seed2"),
    ("+ DAgger rounds 1-2", "48,000", 0, HERE / "r2-steps48k", CUT / "round-2"),
]


def paired(records: list[dict], control: list[dict]) -> str:
    won, lost = paired_overall(records, control)
    return f"+{won} / -{lost} (p={mcnemar_exact(won, lost):.3f})"


def main() -> None:
    short = {"walk_forward": "WF", "side_walk": "SW", "turn": "T", "walk_around": "WA", "stairs_up": "SU",
             "stairs_up_down": "SUD", "squat": "SQ"}
    print("| data | steps | seed | n | " + " | ".join(short[f] for f in FAMILIES) +
          " | avg 7 | avg paper 4 | fell | paired vs 8,000 steps |")
    print("|---|---|---|---|" + "---|" * len(FAMILIES) + "---|---|---|---|")
    for data, steps, seed, folder, control in ROWS:
        records = episodes(folder)
        rates = family_rates(records)
        cells = [rate_with_interval(k, n) for k, n in rates.values()]
        fell = sum(bool(r["fell"]) for r in records)
        versus = paired(records, episodes(control)) if control else "-"
        print(f"| {data} | {steps} | {seed} | {len(records)} | " + " | ".join(cells) +
              f" | {average(rates, FAMILIES)} | {average(rates, PAPER_FAMILIES)} | {fell} | {versus} |")


if __name__ == "__main__":
    main()
