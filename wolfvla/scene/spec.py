"""A scene is data: the target, the distractors, the stairs. Serialisable and seeded."""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field
from pathlib import Path

from wolfvla.files import write_text_atomically
from wolfvla.ocp.terrain import Staircase
from wolfvla.scene.objects import STAIR_TYPES, SceneObject
from wolfvla.scene.splits import check_split


@dataclass(frozen=True)
class SceneSpec:
    """Everything a scene holds besides the robot and the floor.

    family: the task family the scene was made for.
    target: the object the instruction names (for stairs: the staircase, at its first riser).
    staircase: the stairs' geometry when the target is a staircase (the OCP plans on it).
    grid_cell: the (i, j) cell of the family's 40 x 40 placement grid.
    """

    family: str
    target: SceneObject
    distractors: tuple[SceneObject, ...] = ()
    staircase: Staircase | None = None
    split: str = "train"
    seed: int = 0
    grid_cell: tuple[int, int] = (0, 0)
    extra: dict = field(default_factory=dict)

    def __post_init__(self):
        check_split(self.split)
        if (self.target.type in STAIR_TYPES) != (self.staircase is not None):
            raise ValueError("a staircase target needs its staircase geometry, and only it")

    def to_dict(self) -> dict:
        out = asdict(self)
        out["staircase"] = self.staircase.to_dict() if self.staircase else None
        return out

    @classmethod
    def from_dict(cls, data: dict) -> "SceneSpec":
        try:
            return cls(
                family=data["family"], target=SceneObject(**data["target"]),
                distractors=tuple(SceneObject(**d) for d in data.get("distractors", ())),
                staircase=Staircase(**data["staircase"]) if data.get("staircase") else None,
                split=data.get("split", "train"), seed=int(data.get("seed", 0)),
                grid_cell=tuple(data.get("grid_cell", (0, 0))), extra=dict(data.get("extra", {})),
            )
        except (KeyError, TypeError) as exc:
            raise ValueError(f"not a scene spec: {exc}") from None

    def save(self, path: Path | str) -> Path:
        return write_text_atomically(path, json.dumps(self.to_dict(), indent=1))

    @classmethod
    def load(cls, path: Path | str) -> "SceneSpec":
        try:
            data = json.loads(Path(path).read_text())
        except (OSError, json.JSONDecodeError) as exc:
            raise ValueError(f"cannot read scene spec {path}: {exc}") from None
        return cls.from_dict(data)

    @property
    def objects(self) -> tuple[SceneObject, ...]:
        return (self.target, *self.distractors)
