"""The protocol names its two registries apart: the benchmark preset whose reference set
fixes the delta-ROM normaliser, and the dataset preset whose training tasks the unseen
distance is measured against; results written before the split still resume."""

from __future__ import annotations

import json

import pytest

import wolfvla.benchmark.protocol as protocol
from wolfvla.benchmark.protocol import get_benchmark
from wolfvla.task.references import ReferenceCache


class _Stop(Exception):
    pass


def test_the_normaliser_reads_the_benchmark_preset(monkeypatch, tmp_path):
    seen = []

    def capture(config):
        seen.append(config)
        raise _Stop

    monkeypatch.setattr(protocol, "episode_specs", capture)
    config = get_benchmark("tiny", normaliser_preset="small", dataset_preset="tiny")
    with pytest.raises(_Stop):
        protocol.reference_normaliser(config, ReferenceCache(tmp_path))
    assert seen[0].normaliser_preset == "small" and seen[0].episodes == get_benchmark("small").episodes


def test_the_unseen_distance_reads_the_dataset_preset(monkeypatch, tmp_path):
    import wolfvla.benchmark.unseen as unseen
    from wolfvla.benchmark.policies import ZeroPolicy
    from wolfvla.config import get_preset

    seen = []

    def capture(dataset_config, root):
        seen.append(dataset_config)
        raise _Stop

    monkeypatch.setattr(unseen, "cached_training_parameters", capture)
    config = get_benchmark("tiny", normaliser_preset="tiny", dataset_preset="small")
    with pytest.raises(_Stop):
        protocol.evaluate(ZeroPolicy(), config, tmp_path / "out", references_dir=tmp_path / "refs", progress=False)
    assert seen == [get_preset("small").dataset] and get_preset("small").dataset != get_preset("tiny").dataset


def _written_before_the_split(out, config, preset: str) -> None:
    recorded = config.to_dict()
    del recorded["normaliser_preset"], recorded["dataset_preset"]
    out.mkdir()
    (out / "protocol.json").write_text(json.dumps({"policy": "zero", "protocol": {"preset": preset, **recorded}}))
    (out / "episodes.jsonl").write_text(json.dumps({"key": "squat/S/0/0"}) + "\n")


def test_results_written_with_one_preset_name_resume(tmp_path):
    config = get_benchmark("tiny")
    identity = {"policy": "zero", "protocol": config.to_dict()}
    _written_before_the_split(tmp_path / "same", config, "tiny")
    assert protocol._read_done(tmp_path / "same", identity) == [{"key": "squat/S/0/0"}]
    _written_before_the_split(tmp_path / "other", config, "small")
    with pytest.raises(ValueError, match="another protocol"):
        protocol._read_done(tmp_path / "other", identity)
