"""An executed episode on disk, as ``wolfvla execute`` leaves it: ``scene.json``,
``episode.npz`` (time, state, recorded action, executed targets, base error; written
under a temporary name and renamed, so a kill leaves no half file), the ego and chase
videos when it was rendered, and ``report.json`` last."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from wolfvla.sim.video import write_gif, write_mp4


def write_episode(out: Path | str, episode, scene, fps: float) -> Path:
    """Write ``episode`` (``sim.execute.Episode``) and its scene into ``out``; the videos'
    paths go into its report. Returns ``out``."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    scene.save(out / "scene.json")
    tmp = out / "episode.part.npz"
    np.savez_compressed(tmp, t=episode.t, state=episode.state, action=episode.action,
                        executed_targets=episode.executed_targets, base_error=episode.base_error)
    tmp.replace(out / "episode.npz")
    if episode.images is not None:
        episode.report["ego_video"] = str(write_mp4(list(episode.images), out / "ego.mp4", fps))
        episode.report["chase_video"] = str(write_mp4(list(episode.chase), out / "chase.mp4", fps))
        episode.report["chase_gif"] = str(write_gif(list(episode.chase[::2]), out / "chase.gif", fps / 2))
    (out / "report.json").write_text(json.dumps(episode.report, indent=1))
    return out
