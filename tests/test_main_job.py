"""The README's main job runs end to end on the tiny preset."""

from __future__ import annotations

from wolfvla.config import get_preset
from wolfvla.pipeline import run_main_job


def test_main_job_tiny(tmp_path):
    report = run_main_job(get_preset("tiny"), figures_dir=tmp_path)
    stand = report["stand"]
    assert not stand["fell"] and stand["simulator_warnings"] == {}
    assert stand["base_height_drift_m"] < 0.02
    assert (tmp_path / "standing.png").stat().st_size > 10_000
    assert (tmp_path / "standing_ego.mp4").stat().st_size > 1_000


def test_main_job_video_has_every_frame(tmp_path):
    import av

    preset = get_preset("tiny")
    run_main_job(preset, figures_dir=tmp_path)
    with av.open(str(tmp_path / "standing_ego.mp4")) as container:
        frames = [f for f in container.decode(video=0)]
    assert len(frames) == round(preset.stand.video_s / 0.03) + 1
    assert (frames[0].height, frames[0].width) == (224, 224)
