"""Where a preset's results live on disk: the main job, the studies and ``wolfvla paper``
agree on one layout, so the paper is regenerated from files alone.

    data/runs/<preset>/
        dataset/                  the preset's dataset (main job)
        vla/                      WOLF-VLA's training run (main job)
        eval/<policy>/            the protocol's results per policy (aggregate.csv, episodes.jsonl)
        ablations/<variant>/      variant.json, train/ (its run), eval/
        robustness/<policy>/      the protocol under pushes
        scaling/                  the data-scaling curve (benchmarks/vla_scaling.py --out)
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

RUNS_DIR = Path("data/runs")


@dataclass(frozen=True)
class RunsLayout:
    root: Path

    @classmethod
    def for_preset(cls, preset: str, runs_dir: Path | str = RUNS_DIR) -> "RunsLayout":
        return cls(Path(runs_dir) / preset)

    @property
    def dataset(self) -> Path:
        return self.root / "dataset"

    @property
    def vla(self) -> Path:
        return self.root / "vla"

    def eval(self, policy: str) -> Path:
        return self.root / "eval" / policy

    @property
    def ablations(self) -> Path:
        return self.root / "ablations"

    def robustness(self, policy: str) -> Path:
        return self.root / "robustness" / policy

    @property
    def scaling(self) -> Path:
        return self.root / "scaling"
