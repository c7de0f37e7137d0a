"""The README's main job runs end to end on the tiny preset."""

from __future__ import annotations

import av
import pytest

from wolfvla.config import get_preset
from wolfvla.pipeline import run_main_job


@pytest.fixture(scope="module")
def main_job(tmp_path_factory):
    figures = tmp_path_factory.mktemp("figures")
    out = tmp_path_factory.mktemp("run")
    return run_main_job(get_preset("tiny"), figures_dir=figures, out_dir=out), figures, out


def test_standing_stage(main_job):
    report, figures, _ = main_job
    stand = report["stand"]
    assert not stand["fell"] and stand["simulator_warnings"] == {}
    assert stand["base_height_drift_m"] < 0.02
    assert (figures / "standing.png").stat().st_size > 10_000


def test_video_has_every_frame(main_job):
    _, figures, _ = main_job
    with av.open(str(figures / "standing_ego.mp4")) as container:
        frames = list(container.decode(video=0))
    assert len(frames) == round(get_preset("tiny").stand.video_s / 0.03) + 1
    assert (frames[0].height, frames[0].width) == (224, 224)


def test_solve_stage_accepts_every_family(main_job):
    report, figures, out = main_job
    assert set(report["solve"]) == set(get_preset("tiny").solve.families)
    for family, result in report["solve"].items():
        assert result["accepted"], family
        assert (out / "trajectories" / f"{family}.npz").exists()
    assert (figures / "ocp_walk_forward.png").exists()
