"""Every plan's OC reference is kept with the dataset, and assembly never replaces an
existing output unasked."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from wolfvla.dataset import schema
from wolfvla.dataset.references import REFERENCES_DIR, iter_references, load_reference, reference_path
from wolfvla.dataset.validate import validate
from wolfvla.dataset.writer import EPISODES_TABLE, DatasetAssembler
from wolfvla.trajectory import ARRAYS


@pytest.fixture(scope="module")
def one_plan(one_squat):
    """A one-episode dataset and the trajectory its episode was executed from (staged)."""
    return one_squat


def test_each_episode_keeps_the_plan_it_executed(one_plan):
    root, executed = one_plan
    table = pd.read_parquet(root / EPISODES_TABLE)
    row = table.iloc[0]
    assert row["reference"] == f"{REFERENCES_DIR}/{row['plan_id']}.npz"
    assert reference_path(root, row).exists() and reference_path(root, row).with_suffix(".json").exists()
    traj = load_reference(root, row)
    assert traj.id == row["plan_id"] == executed.id and traj.family == "squat"
    assert traj.K.shape == (traj.knots, 25, 62) and traj.contacts.shape == (traj.knots + 1, 2)
    for name in ARRAYS:  # bit for bit the staged plan, not a re-solve
        assert np.array_equal(getattr(traj, name), getattr(executed, name)), name
    assert traj.params == executed.params and traj.seed == executed.seed and traj.solver == executed.solver
    # and the episode's recorded states are its execution: one frame per knot, tracking it
    frames = pd.concat([pd.read_parquet(f) for f in sorted((root / "data").glob("chunk-*/*.parquet"))])
    q = np.stack(frames[schema.STATE_KEY].to_numpy())[:, :32]
    assert row["frames"] == len(q) == traj.knots
    assert np.allclose(q[0], traj.q[0], atol=1e-5) and np.abs(q - traj.q[:-1]).max() < 0.05
    assert load_reference(root, row["plan_id"]).id == traj.id
    assert [plan_id for plan_id, _ in iter_references(root)] == [row["plan_id"]]
    assert validate(root) == []


def test_validate_reports_a_missing_or_corrupt_reference(one_plan, tmp_path):
    root = tmp_path / "copy"
    shutil.copytree(one_plan[0], root)
    row = pd.read_parquet(root / EPISODES_TABLE).iloc[0]
    path = reference_path(root, row)
    path.write_bytes(path.read_bytes()[:100])
    with pytest.raises(ValueError, match="unreadable"):
        load_reference(root, row)
    assert any(row["plan_id"] in p and "unreadable" in p for p in validate(root, decode_videos=False))
    path.unlink()
    with pytest.raises(ValueError, match="missing"):
        load_reference(root, row)
    with pytest.raises(ValueError, match="missing"):
        dict(iter_references(root))
    problems = validate(root, decode_videos=False)
    assert len(problems) == 1 and row["plan_id"] in problems[0] and "missing" in problems[0], problems


def _episode(frames: int = 12) -> dict:
    return {"state": np.tile(np.r_[0, 0, 1, 0, 0, 0, 1, np.zeros(56)], (frames, 1)),
            "action": np.zeros((frames, 25)), "images": np.zeros((frames, 224, 224, 3), np.uint8)}


def test_finish_refuses_to_replace_an_existing_output(one_plan, tmp_path):
    generated, executed = one_plan
    meta = pd.read_parquet(generated / EPISODES_TABLE).iloc[0].drop(["episode_index", "reference"]).to_dict()
    source = executed.save(tmp_path / "staged" / "plan.npz")
    root = tmp_path / "dataset"
    root.mkdir()
    (root / "precious.txt").write_text("someone's results")
    assembler = DatasetAssembler(root, "wolfvla/refuse")
    assembler.add(_episode(), {**meta, "frames": 12}, reference=source)
    building = assembler.building
    before = sorted(p.relative_to(building) for p in building.rglob("*"))
    with pytest.raises(FileExistsError, match=str(root)):
        assembler.finish({})
    assert (root / "precious.txt").read_text() == "someone's results" and sorted(root.iterdir()) == [
        root / "precious.txt"]
    assert sorted(p.relative_to(building) for p in building.rglob("*")) == before
    table = assembler.finish({}, overwrite=True)  # asked for: replaced
    assert not building.exists() and not (root / "precious.txt").exists()
    assert load_reference(root, table.iloc[0]).id == executed.id
