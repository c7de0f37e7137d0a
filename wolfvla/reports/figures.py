"""Figures written into ``figures/`` by the main job and the notebooks."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from wolfvla.sim.standing import StandingLog  # noqa: E402


def standing_figure(log: StandingLog, ego_first: np.ndarray, ego_last: np.ndarray,
                    chase: np.ndarray, path: Path) -> Path:
    """Ego views at start and end, a third-person view, base height and CoM over time."""
    fig = plt.figure(figsize=(12, 5.2), dpi=90)
    grid = fig.add_gridspec(2, 4, width_ratios=(1, 1, 1.4, 1))
    for k, (image, title) in enumerate(
        [(ego_first, "ego camera, t = 0"), (ego_last, f"ego camera, t = {log.t[-1]:.1f} s"),
         (chase, "third person, end")]
    ):
        ax = fig.add_subplot(grid[0, k] if k < 2 else grid[:, 2])
        ax.imshow(image)
        ax.set_title(title, fontsize=9)
        ax.axis("off")
    t = np.asarray(log.t)
    h = np.asarray(log.base_height)
    com = np.asarray(log.com)
    ax = fig.add_subplot(grid[1, :2])
    ax.plot(t, (h - h[0]) * 1000, label="base height drift")
    ax.plot(t, (com[:, 2] - com[0, 2]) * 1000, label="CoM height drift")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("[mm]")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    ax = fig.add_subplot(grid[:, 3])
    ax.plot(com[:, 1] * 1000, com[:, 0] * 1000, ".-", ms=2)
    ax.set_xlabel("CoM y [mm]")
    ax.set_ylabel("CoM x [mm]")
    ax.set_title("CoM path (sole midpoint = 0)", fontsize=9)
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(alpha=0.3)
    fig.suptitle("RH5 standing in MuJoCo physics (joint servos + static feed-forward)", fontsize=11)
    return save_figure(fig, path)


def save_figure(fig, path: Path) -> Path:
    """Lay out, write (folders made as needed) and close a figure."""
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path)
    plt.close(fig)
    return path


def snapshot_grid(rows: list[dict], path: Path, title: str = "") -> Path:
    """The paper's Fig. 1 in spirit: one row per episode, ego frames and a third-person view.

    ``rows``: dicts with ``label``, ``ego`` (list of images) and ``chase`` (one image).
    """
    n_ego = max(len(r["ego"]) for r in rows)
    fig, axes = plt.subplots(len(rows), n_ego + 1, figsize=(2.2 * n_ego + 3.0, 2.25 * len(rows)), dpi=80,
                             gridspec_kw={"width_ratios": [1] * n_ego + [1.35]}, squeeze=False)
    for r, row in enumerate(rows):
        for c in range(n_ego + 1):
            ax = axes[r, c]
            ax.axis("off")
            if c < len(row["ego"]):
                ax.imshow(row["ego"][c])
                if r == 0:
                    ax.set_title(row.get("ego_titles", [f"ego {c + 1}"] * n_ego)[c], fontsize=8)
            elif c == n_ego:
                ax.imshow(row["chase"])
                if r == 0:
                    ax.set_title("third person", fontsize=8)
        axes[r, 0].text(-0.05, 0.5, row["label"], transform=axes[r, 0].transAxes, ha="right", va="center",
                        fontsize=7, wrap=True)
    if title:
        fig.suptitle(title, fontsize=10)
    return save_figure(fig, path)
