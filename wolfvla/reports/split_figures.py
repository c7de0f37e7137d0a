"""The motion split at a glance: training and evaluation task parameters per family."""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from wolfvla.dataset.stats import ABBREVIATIONS
from wolfvla.scene.parameter_split import AXES

# the two coordinates drawn for each family (one-parameter families against a jitter)
_SHOWN = {"stairs_up": ("distance", "rise"), "stairs_up_down": ("distance", "rise"), "walk_around": ("x", "y")}


def parameter_split_figure(training: dict[str, list[dict]], evaluation: dict[str, list[dict]],
                           path: Path | str | None = None):
    """One panel per family: training tasks (grey) and evaluation tasks (red) in the
    family's parameters; the band edges of the split as thin lines."""
    families = [f for f in ABBREVIATIONS if f in training or f in evaluation]
    fig, axes = plt.subplots(1, len(families), figsize=(2.4 * len(families), 2.6))
    for ax, family in zip(np.atleast_1d(axes), families):
        axes_of = {a.name: a for a in AXES[family]}
        names = _SHOWN.get(family, (AXES[family][0].name,))
        for split, colour, size in (("train", "0.6", 6), ("eval", "tab:red", 12)):
            params = (training if split == "train" else evaluation).get(family, [])
            if not params:
                continue
            xs = np.array([axes_of[names[0]].value(p) for p in params])
            ys = (np.array([axes_of[names[1]].value(p) for p in params]) if len(names) > 1
                  else np.random.default_rng(0).uniform(-1, 1, len(params)))
            ax.scatter(xs, ys, s=size, c=colour, label=split, linewidths=0)
        axis = axes_of[names[0]]
        low, high = ax.get_xlim()
        for edge in np.arange(np.floor((low - axis.origin) / axis.band), np.ceil((high - axis.origin) / axis.band) + 1):
            ax.axvline(axis.origin + edge * axis.band, lw=0.3, c="0.8", zorder=0)
        ax.set_title(ABBREVIATIONS[family], fontsize=9)
        ax.set_xlabel(f"{names[0]} [{axis.unit}]", fontsize=8)
        ax.set_ylabel(f"{names[1]} [{axes_of[names[1]].unit}]" if len(names) > 1 else "", fontsize=8)
        if len(names) == 1:
            ax.set_yticks([])
        ax.tick_params(labelsize=7)
    np.atleast_1d(axes)[0].legend(fontsize=7, loc="upper right")
    fig.suptitle("Motions: training plans (grey) and unseen evaluation references (red)", fontsize=9)
    fig.tight_layout()
    if path is not None:
        fig.savefig(path, dpi=110)
    return fig
