"""Where a run leaves its work before the dataset exists: ``<out>.staging/``.

Every finished slot leaves its episodes, its trajectory and, last, its marker there,
each written atomically, so a killed run resumed with ``--resume`` knows exactly which
slots are done. The staging area also holds the run's identity (its config and the OCP
it solves with): a resumed run must share it. The checks here run before anything is
written, so a run that cannot start leaves nothing behind.
"""

from __future__ import annotations

import json
import os
import tempfile
from dataclasses import asdict
from pathlib import Path

import numpy as np

from wolfvla.files import json_default, write_text_atomically
from wolfvla.generate.config import DatasetConfig
from wolfvla.ocp.synthesize import ocp_fingerprint

STAGING_SUFFIX = ".staging"


class Staging:
    """The folder where slots leave their results (all writes atomic)."""

    def __init__(self, root: Path):
        self.root = Path(root)

    def slot_marker(self, family: str, slot: int) -> Path:
        return self.root / "slots" / f"{family}-{slot:06d}.json"

    def episode_path(self, key: str) -> Path:
        return self.root / "episodes" / f"{key}.npz"

    def trajectory_path(self, family: str, slot: int) -> Path:
        return self.root / "trajectories" / f"{family}-{slot:06d}.npz"

    def write_json(self, path: Path, data: dict) -> None:
        write_text_atomically(path, json.dumps(data, default=json_default))

    def write_episode(self, key: str, arrays: dict, meta: dict) -> None:
        path = self.episode_path(key)
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(path.stem + ".part.npz")
        np.savez(tmp, meta=np.array(json.dumps(meta, default=json_default)), **arrays)
        os.replace(tmp, path)

    def read_episode(self, key: str) -> tuple[dict, dict]:
        with np.load(self.episode_path(key)) as data:
            meta = json.loads(str(data["meta"]))
            return {k: data[k] for k in ("state", "action", "images")}, meta

    def done(self, family: str, slot: int) -> dict | None:
        path = self.slot_marker(family, slot)
        return json.loads(path.read_text()) if path.exists() else None


class OutputExists(ValueError):
    pass


def staging_for(out: Path) -> Path:
    return out.with_name(out.name + STAGING_SUFFIX)


def run_identity(config: DatasetConfig) -> dict:
    """What a resumed run must share with the run it continues: the configuration (any
    dataclass: a generation's, a DAgger round's) and the OCP it solves with
    (``ocp_fingerprint``)."""
    return {**json.loads(json.dumps(asdict(config), default=json_default)), "ocp_fingerprint": ocp_fingerprint()}


def check_output(out: Path, config: DatasetConfig, resume: bool, identity: dict | None = None) -> None:
    """Raise ValueError when the run cannot start here; leaves nothing behind.
    ``identity``: what a resumed run must share (default ``run_identity(config)``)."""
    out = Path(out)
    staging = staging_for(out)
    if out.exists() and not out.is_dir():
        raise OutputExists(f"{out} exists and is not a folder")
    check_writable(out)
    if out.exists() and any(out.iterdir()):
        if not resume:
            raise OutputExists(f"{out} exists and is not empty; use --resume or another --out")
        if not staging.exists():
            raise OutputExists(f"{out} is a finished dataset (no {staging.name} to resume from)")
    config_file = staging / "config.json"
    wanted = identity if identity is not None else run_identity(config)
    if staging.exists():
        if not resume:
            raise OutputExists(f"{staging} holds an unfinished run; use --resume to continue it")
        stored = json.loads(config_file.read_text()) if config_file.exists() else None
        if stored is not None and stored != wanted:
            raise ValueError(f"{staging} was started with another configuration or OCP version; "
                             "remove it to start over")


def check_writable(out: Path) -> None:
    """ValueError unless the folder that will hold ``out`` and its ``.staging`` and
    ``.assembling`` siblings can be created and written: a probe file is created and
    removed in the nearest existing ancestor (permissions alone say nothing for root)."""
    parent = Path(os.path.abspath(out)).parent
    while not parent.exists() and not parent.is_symlink():
        parent = parent.parent
    if not parent.is_dir():
        raise ValueError(f"cannot write {out}: {parent} is not a folder")
    try:
        fd, probe = tempfile.mkstemp(prefix=".wolfvla-probe-", dir=parent)
    except OSError as exc:
        raise ValueError(f"cannot write {out}: {parent} is not writable ({exc.strerror or exc})") from None
    os.close(fd)
    os.unlink(probe)


def prepare(out: Path, config: DatasetConfig, resume: bool, identity: dict | None = None) -> Staging:
    """Check the output, then create (or reopen) the staging area."""
    check_output(out, config, resume, identity)
    staging = staging_for(Path(out))
    config_file = staging / "config.json"
    staging.mkdir(parents=True, exist_ok=True)
    if not config_file.exists():
        Staging(staging).write_json(config_file, identity if identity is not None else run_identity(config))
    return Staging(staging)
