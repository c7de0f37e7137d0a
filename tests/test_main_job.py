"""The README's main job runs end to end on the tiny preset (the session's ``main_job``)."""

from __future__ import annotations

import av

from wolfvla.config import get_preset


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


def test_ocp_dataset_and_figures(main_job):
    report, figures, out = main_job
    assert report["ocp"]["accepted"]
    assert report["dataset"]["valid"], report["dataset"]["problems"]
    assert report["dataset"]["episodes"] >= 2 * len(get_preset("tiny").dataset.families)
    assert "**Total**" in report["dataset"]["statistics"]
    assert (figures / "ocp_walk_forward.png").exists() and (figures / "fig1_snapshots.png").exists()


def test_benchmark_stage(main_job):
    report, _, out = main_job
    bench = report["benchmark"]
    assert set(bench) == {"expert", "stand", "zero", "clone", "clone_nominal_only"}
    assert bench["expert"]["success"] >= 98.0 and bench["stand"]["success"] == bench["zero"]["success"] == 0.0
    for name in bench:
        assert (out / "eval" / name / "table1.md").exists()
