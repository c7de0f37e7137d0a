"""What a checkpoint observes, saved beside its weights as ``observation.json`` in
``pretrained_model/`` (where LeRobot keeps a policy's config and processors): the state
mode, whether the ego camera is an input, the instruction mode its training texts were
altered by, and the feature cache it was trained from. The examiner reads it, so that a
checkpoint is examined under the observation it learned from without the flags being
repeated by hand (``wolfvla.benchmark.lerobot_policy.observation_protocol``)."""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass
from pathlib import Path

from wolfvla.files import write_text_atomically
from wolfvla.robot.state import STATE_MODES

OBSERVATION_FILE = "observation.json"
IMAGE_MODES = ("on", "off")
INSTRUCTION_MODES = ("tagged", "stripped", "empty")


@dataclass(frozen=True)
class Observation:
    """state: ``full`` or ``proprio`` (``wolfvla.robot.state``); image: ``on`` (the ego
    camera is an input) or ``off``; instruction: ``tagged``, ``stripped`` or ``empty``,
    what training did to the dataset's texts; None where a checkpoint does not say (one
    trained elsewhere). cache: the feature cache the run read (its folder, vision part,
    refresh period m, number of texts); None when it read none."""

    state: str | None = "full"
    image: str | None = "on"
    instruction: str | None = "tagged"
    cache: dict | None = None

    def __post_init__(self):
        for name, value, allowed in (("state", self.state, STATE_MODES), ("image", self.image, IMAGE_MODES),
                                     ("instruction", self.instruction, INSTRUCTION_MODES)):
            if value is not None and value not in allowed:
                raise ValueError(f"unknown {name} mode {value!r}; choose one of {', '.join(allowed)}")

    def save(self, folder: Path | str) -> Path:
        return write_text_atomically(Path(folder) / OBSERVATION_FILE, json.dumps(asdict(self), indent=1) + "\n")

    @classmethod
    def load(cls, folder: Path | str) -> Observation | None:
        """The record in ``folder``; None when there is none; ValueError when it is unreadable."""
        path = Path(folder) / OBSERVATION_FILE
        if not path.is_file():
            return None
        try:
            return cls(**json.loads(path.read_text()))
        except (json.JSONDecodeError, TypeError, ValueError) as exc:
            raise ValueError(f"{path}: not an observation record ({exc})") from None
