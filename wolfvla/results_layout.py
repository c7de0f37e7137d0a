"""Where a preset's results live on disk: the main job, the studies, ``wolfvla paper``
and the notebooks agree on one layout, so the paper is regenerated from files alone.

    <project>/data/runs/<preset>/
        dataset/                  the preset's dataset (main job)
        vla/                      WOLF-VLA's training run (main job)
        eval/<policy>/            the protocol's results per policy (aggregate.csv, episodes.jsonl)
        ablations/<variant>/      variant.json, train/ (its run), eval/
        robustness/<policy>/      the protocol under pushes
        scaling/                  the data-scaling curve (benchmarks/vla_scaling.py --out)

One rule says where ``<project>`` is, for every command and notebook (``project_root``):
the checkout you work in, found from the working directory upwards (so a notebook's
folder finds its checkout's results, and a checkout whose virtualenv was installed from
another clone keeps its own), else the checkout this package was imported from.
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass
from pathlib import Path

PROJECT = "wolfvla"
RUNS = Path("data") / "runs"


def _is_project(folder: Path) -> bool:
    """``folder`` holds a pyproject.toml of this project."""
    try:
        return tomllib.loads((folder / "pyproject.toml").read_text()).get("project", {}).get("name") == PROJECT
    except (OSError, tomllib.TOMLDecodeError):
        return False


def project_root(start: Path | str | None = None) -> Path:
    """The nearest folder at or above ``start`` (the working directory) that is a checkout
    of this project; else the checkout this package was imported from; else ``start``."""
    start = Path(start if start is not None else Path.cwd()).resolve()
    for folder in (start, *start.parents):
        if _is_project(folder):
            return folder
    package_checkout = Path(__file__).resolve().parents[1]
    return package_checkout if _is_project(package_checkout) else start


def default_runs_dir() -> Path:
    """``data/runs`` of the project (``project_root``): the results root of every command."""
    return project_root() / RUNS


@dataclass(frozen=True)
class RunsLayout:
    root: Path

    @classmethod
    def for_preset(cls, preset: str, runs_dir: Path | str | None = None) -> "RunsLayout":
        """The preset's folder under ``runs_dir`` (default: the project's ``data/runs``)."""
        return cls(Path(runs_dir if runs_dir is not None else default_runs_dir()) / preset)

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
