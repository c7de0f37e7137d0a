"""Issue 20's overview, ``benchmarks/results/dagger.md``: every DAgger run on `small`, each
round's clones pooled over the seeds it has, from the records committed under this folder
alone (no ``data/``). The page's hand-written reading, after the notes marker, is kept.

    .venv/bin/python benchmarks/results/dagger/index.py
"""

import sys
from pathlib import Path

HERE = Path(__file__).parent
sys.path.insert(0, str(HERE.parents[1]))
from vla_probe import commit, kept_notes  # noqa: E402
from vla_small import FAMILIES, average, episodes, family_rates  # noqa: E402

from wolfvla.intervals import rate_with_interval  # noqa: E402
from wolfvla.reports.tables import PAPER_FAMILIES  # noqa: E402

PAGE = HERE.parent / "dagger.md"
SHORT = {"walk_forward": "WF", "side_walk": "SW", "turn": "T", "walk_around": "WA", "stairs_up": "SU",
         "stairs_up_down": "SUD", "squat": "SQ"}
RUNS = [  # (folder, who collected and how, how the clones were trained, the learner trained otherwise)
    ("clone", "8000-step clone; the 33 steps after the plan's end labelled; no cut", "8000 steps", False),
    ("clone-plan", "8000-step clone; no after-end labels; no cut", "8000 steps", False),
    ("clone-cut", "8000-step clone; cut 0.1 m from the plan (the defaults)", "8000 steps", False),
    ("clone-phase", "8000-step clone; labels from the knot nearest in phase, exam-long episodes", "8000 steps",
     False),
    ("clone-e40", "40-epoch clone (the defaults)", "40 epochs", False),
    ("clone-e40-beta0", "40-epoch clone, beta 0 (the learner alone)", "40 epochs", False),
    ("clone-early", "8000-step clone (the defaults)", "40 epochs", True),
    ("clone-early-clock", "8000-step clone (the defaults); round 1 collected again (seventeenth session), "
     "each later round by the last round's seed-0 clock clone", "40 epochs, with the clock", False),
    ("wolfvla", "WOLF-VLA, the default since 2026-12-25 (seed 0; beta 0.3, cut 0.1 m from the plan)",
     "WOLF-VLA, 25,000 steps x 256 from scratch", False),
]
EXTRA = [  # (run folder, its seed folders' pattern, round, label, who collected, how the clones were trained)
    ("clone-early", "clock/seed*", 1, "clone-early, clock", "8000-step clone (the defaults)",
     "40 epochs, with the clock (seconds since reset)"),
]
TARGET = 60.0  # every family, the clone's target in issue 20; and 70 on the average


def rounds(folder: Path) -> list[tuple[int, list[Path]]]:
    """(round, its evaluated seed folders: round-<r> and round-<r>-seed<S>) in order."""
    found = {}
    for path in sorted(folder.glob("eval/round-*/episodes.jsonl")):
        number = int(path.parent.name.split("-")[1])
        found.setdefault(number, []).append(path.parent)
    return sorted(found.items())


def row(run: str, who: str, trained: str, number: int | str, seeds: list[Path], label: str | None = None) -> str:
    records = [r for folder in seeds for r in episodes(folder)]
    rates = family_rates(records)
    cells = [rate_with_interval(k, n) for k, n in rates.values()]
    mean = average(rates, FAMILIES)
    every = all(100 * k / n >= TARGET for k, n in rates.values() if n)
    met = "**yes**" if every and float(mean) >= 70 else "no"
    return (f"| [{label or run}](dagger/{run}/dagger.md) | {who} | {trained} | {number} | {len(seeds)} | {len(records)} | "
            + " | ".join(cells) + f" | {mean} | {average(rates, PAPER_FAMILIES)} | "
            f"{sum(bool(r['fell']) for r in records)} | {met} |")


def main() -> None:
    lines = ["# DAgger with the OC expert on `small`: every run", "",
             "Each run has its folder under `dagger/`: its table and reading (`dagger.md`), every examined "
             "clone's per-episode records (`eval/round-<r>[-seed<S>]/episodes.jsonl`) and each round's "
             "`rounds/round-<r>.json` (what it collected, the dataset's statistics, the validation). Every "
             "number is closed loop in MuJoCo on the `small` protocol's evaluation split: 210 episodes per "
             "clone (S/M/L x with and without distractors x 5 per family; unseen references, perturbed "
             "starts), stairs by soft success, 95% Wilson intervals, each round's clones pooled over the "
             "seeds it has. Round 0 is the DART dataset (404 episodes, 157,893 frames); its first seed is "
             "the learner that collected round 1. Averages are unweighted, over the seven families and "
             "over the paper's four (WF, WA, SU, SUD). Targets (issue 20, the clone): every family at "
             f"least {TARGET:.0f}%, the average at least 70%.", "",
             "| run | round 1 collected by | clones trained | round | seeds | n | " +
             " | ".join(SHORT[f] for f in FAMILIES) + " | avg 7 | avg 4 | fell | targets met |",
             "|---|---|---|---|---|---|" + "---|" * len(FAMILIES) + "---|---|---|---|"]
    for run, who, trained, learner_apart in RUNS:
        for number, seeds in rounds(HERE / run):
            if number == 0 and learner_apart:  # the learner (seed 0) was trained unlike the other seeds
                lines.append(row(run, who, trained, "0, the learner (8000 steps)", seeds[:1]))
                number, seeds = "0, the other seeds", seeds[1:]
            lines.append(row(run, who, trained, number, seeds))
            who = trained = "\""
    for run, pattern, number, label, who, trained in EXTRA:
        seeds = sorted(p.parent for p in (HERE / run).glob(f"{pattern}/episodes.jsonl"))
        if seeds:
            lines.append(row(run, who, trained, number, seeds, label))
    lines += ["", f"Made by `benchmarks/results/dagger/index.py` at commit {commit()}, from the records alone."]
    PAGE.write_text("\n".join(lines) + "\n" + kept_notes(PAGE))
    print(PAGE.read_text())


if __name__ == "__main__":
    main()
