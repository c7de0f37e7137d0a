"""The OC reference of every plan, kept with the dataset it was executed into.

An episode is the physics execution of one solved plan; without that plan a dataset
cannot be replayed, compared with its expert or re-executed under other noise. Each
plan's ``Trajectory`` is stored once (``Trajectory.save`` format) under
``meta/wolfvla_references/<plan_id>.npz`` (+ ``.json``), and the episodes table's
``reference`` column gives that path relative to the dataset root.

    for plan_id, traj in iter_references("data/tiny"): ...
"""

from __future__ import annotations

import shutil
from collections.abc import Iterator, Mapping
from pathlib import Path

from wolfvla.trajectory import Trajectory

REFERENCES_DIR = "meta/wolfvla_references"


def relative_path(plan_id: str) -> str:
    """Where a plan's reference lives, relative to the dataset root."""
    return f"{REFERENCES_DIR}/{plan_id}.npz"


def copy_reference(source: Path | str, root: Path | str, plan_id: str) -> str:
    """Copy a saved trajectory (``.npz`` and ``.json``) into the dataset at ``root``
    as plan ``plan_id``; returns its relative path (a plan already there is kept)."""
    source = Path(source).with_suffix(".npz")
    relative = relative_path(plan_id)
    target = Path(root) / relative
    if target.exists() and target.with_suffix(".json").exists():
        return relative
    for suffix in (".npz", ".json"):
        if not source.with_suffix(suffix).exists():
            raise FileNotFoundError(f"reference of plan {plan_id}: {source.with_suffix(suffix)} not found")
    target.parent.mkdir(parents=True, exist_ok=True)
    for suffix in (".json", ".npz"):  # the .npz last: its presence means complete
        shutil.copyfile(source.with_suffix(suffix), target.with_suffix(suffix))
    return relative


def reference_path(root: Path | str, row: Mapping) -> Path:
    """The reference file of an episodes-table row (its ``reference``, else its plan id)."""
    relative = row.get("reference") if hasattr(row, "get") else None
    if not isinstance(relative, str) or not relative:
        relative = relative_path(str(row["plan_id"]))
    return Path(root) / relative


def load_reference(root: Path | str, plan_id_or_row: str | Mapping) -> Trajectory:
    """The plan an episode was executed from; ValueError when missing or unreadable."""
    if isinstance(plan_id_or_row, str):
        plan_id, path = plan_id_or_row, Path(root) / relative_path(plan_id_or_row)
    else:
        plan_id, path = str(plan_id_or_row["plan_id"]), reference_path(root, plan_id_or_row)
    try:
        traj = Trajectory.load(path)
    except FileNotFoundError:
        raise ValueError(f"reference of plan {plan_id} missing: {path} (and its .json)") from None
    except ValueError as exc:
        raise ValueError(f"reference of plan {plan_id} unreadable: {exc}") from None
    if traj.id != plan_id:
        raise ValueError(f"reference {path} holds plan {traj.id}, not {plan_id}")
    return traj


def iter_references(root: Path | str) -> Iterator[tuple[str, Trajectory]]:
    """(plan_id, Trajectory) of every plan of the dataset, in episode order, loaded one
    at a time (a paper-size dataset's gains do not fit in memory at once)."""
    from wolfvla.dataset.writer import read_episodes_table

    table = read_episodes_table(root)
    for _, row in table.drop_duplicates("plan_id").iterrows():
        yield str(row["plan_id"]), load_reference(root, row)
