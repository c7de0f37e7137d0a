"""Writing files so that a reader never sees half of one: to a temporary name beside it,
then renamed over it (atomic on one file system); reading the one file that grows line
by line instead (a JSON-lines log a kill may have cut short); and numpy values in JSON."""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np


def write_text_atomically(path: Path | str, text: str) -> Path:
    """Write ``text`` to ``path`` via a temporary ``path.<pid>.part`` (this process's own,
    so two writers of one cache entry never rename each other's file away); creates the
    parent folder."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f"{path.name}.{os.getpid()}.part")
    tmp.write_text(text)
    os.replace(tmp, path)
    return path


def read_json_lines(path: Path | str) -> list[dict]:
    """The records of a JSON-lines file up to its first unreadable line (the one a kill
    cut short); [] when there is no file."""
    path = Path(path)
    if not path.exists():
        return []
    records = []
    for line in path.read_text().splitlines():
        try:
            records.append(json.loads(line))
        except json.JSONDecodeError:
            break
    return records


def json_default(value):
    """``json.dumps(..., default=json_default)`` for numpy values: arrays as lists,
    scalars as Python numbers."""
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, (np.floating, np.integer, np.bool_)):
        return value.item()
    raise TypeError(f"not JSON serialisable: {type(value).__name__}")
