"""A solved motion: states, torques, feedback gains, contacts, references and its report.

Knots are uniform in time (30 ms): touchdown impulses, which take no time, are folded
into the knot after them (that knot starts with the post-impact velocity). Knot k runs
from t[k] to t[k+1] with torque tau[k] and gains K[k]; q, v have one more row (the
final state). Everything is in Pinocchio's conventions.

Saved as ``NAME.npz`` (arrays) next to ``NAME.json`` (parameters, solver log, cost
terms, feasibility report); both are written to temporary names first, so a failed
save never leaves a half-written trajectory behind.
"""

from __future__ import annotations

import json
import os
import zipfile
import zlib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

ARRAYS = ("t", "q", "v", "tau", "K", "contacts", "feet_ref", "com_ref", "forces")


@dataclass
class Trajectory:
    family: str
    params: dict
    seed: int
    dt: float
    t: np.ndarray  # (T + 1,)
    q: np.ndarray  # (T + 1, 32)
    v: np.ndarray  # (T + 1, 31)
    tau: np.ndarray  # (T, 25)
    K: np.ndarray  # (T, 25, 62): u = tau - K (x (-) x*)
    contacts: np.ndarray  # (T + 1, 2) bool: left, right sole in contact
    feet_ref: np.ndarray  # (T + 1, 2, 4): planned sole pose (x, y, z, yaw) of left, right
    com_ref: np.ndarray  # (T, 3): the CoM target of each knot's phase
    forces: np.ndarray  # (T, 2, 6): contact wrench of each foot (world axes, at the sole)
    terrain: dict = field(default_factory=dict)
    footsteps: list = field(default_factory=list)
    cost_terms: dict = field(default_factory=dict)
    solver: dict = field(default_factory=dict)
    report: dict = field(default_factory=dict)

    @property
    def knots(self) -> int:
        return len(self.tau)

    @property
    def duration_s(self) -> float:
        return float(self.t[-1])

    @property
    def accepted(self) -> bool:
        return bool(self.report.get("accepted", False))

    @property
    def id(self) -> str:
        """A short id from family, parameters and seed (names reference trajectories)."""
        import hashlib

        text = json.dumps({"family": self.family, "params": self.params, "seed": self.seed}, sort_keys=True)
        return f"{self.family}-{hashlib.sha1(text.encode()).hexdigest()[:10]}"

    # -- files -----------------------------------------------------------------------------
    def metadata(self) -> dict:
        return {
            "id": self.id, "family": self.family, "params": self.params, "seed": self.seed,
            "dt": self.dt, "knots": self.knots, "duration_s": self.duration_s,
            "terrain": self.terrain, "footsteps": self.footsteps, "cost_terms": self.cost_terms,
            "solver": self.solver, "report": self.report,
        }

    def save(self, path: Path | str) -> Path:
        path = Path(path).with_suffix(".npz")
        path.parent.mkdir(parents=True, exist_ok=True)
        # temporary names of this process only: two evaluations solving the same reference
        # at once each write their own and the last rename wins (same content)
        tmp_npz = path.with_name(f"{path.stem}.{os.getpid()}.part.npz")
        tmp_json = path.with_name(f"{path.stem}.{os.getpid()}.part.json")
        try:
            np.savez_compressed(tmp_npz, **{name: getattr(self, name) for name in ARRAYS})
            tmp_json.write_text(json.dumps(self.metadata(), indent=1, default=_jsonable))
            os.replace(tmp_npz, path)
            os.replace(tmp_json, path.with_suffix(".json"))
        finally:
            tmp_npz.unlink(missing_ok=True)
            tmp_json.unlink(missing_ok=True)
        return path

    @classmethod
    def load(cls, path: Path | str) -> "Trajectory":
        """FileNotFoundError when either file is missing; ValueError, naming the file,
        when one is unreadable (truncated, foreign, arrays or keys missing)."""
        path = Path(path).with_suffix(".npz")
        if not path.exists() or not path.with_suffix(".json").exists():
            raise FileNotFoundError(f"{path} (and its .json) not found")
        if not zipfile.is_zipfile(path):  # numpy would call it pickled data and suggest allow_pickle
            raise ValueError(f"{path} is not a readable trajectory: not an .npz archive (truncated or foreign)")
        try:
            meta = json.loads(path.with_suffix(".json").read_text())
            with np.load(path) as arrays:
                missing = [name for name in ARRAYS if name not in arrays.files]
                if missing:
                    raise ValueError(f"arrays {missing} missing")
                data = {name: arrays[name] for name in ARRAYS}
            return cls(family=meta["family"], params=meta["params"], seed=meta["seed"], dt=meta["dt"],
                       terrain=meta["terrain"], footsteps=meta["footsteps"], cost_terms=meta["cost_terms"],
                       solver=meta["solver"], report=meta["report"], **data)
        except FileNotFoundError:
            raise
        # a truncated or foreign file fails in numpy, zipfile, zlib or json with their own errors
        except (OSError, EOFError, ValueError, KeyError, TypeError, AttributeError, zipfile.BadZipFile,
                zlib.error) as exc:
            raise ValueError(f"{path} is not a readable trajectory: {_one_line(exc)}") from None


def _one_line(exc: Exception) -> str:
    text = str(exc).strip().splitlines()
    return f"{type(exc).__name__}: {text[0] if text else ''}".rstrip(": ")


def _jsonable(value):
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, (np.floating, np.integer, np.bool_)):
        return value.item()
    raise TypeError(f"not JSON serialisable: {type(value).__name__}")
