"""Any LeRobot checkpoint as a benchmark policy, through LeRobot's own loading.

``pretrained_model/`` folders (``config.json`` + ``model.safetensors`` + the saved
processors) of any registered type (wolfvla, act, diffusion, ...) are loaded with
``get_policy_class(type).from_pretrained`` and ``make_pre_post_processors``; the
observation goes in as LeRobot expects it (``observation.state``, images as [0, 1]
float CHW, ``task``), the action comes out through the postprocessor. The ego camera is
rendered only when the checkpoint has an image feature. Nothing but the observation is
handed over: these policies never see the reference. A checkpoint is examined under the
observation it was trained on (``observation.json`` beside its weights, else read from
its config's features): flags that ask for another one are refused before any episode.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from wolfvla.policy.observation import Observation

CONFIG, WEIGHTS = "config.json", "model.safetensors"
# the protocol's instruction modes a checkpoint may be examined under, by its training
# texts' mode: held-out paraphrases of the tagged texts are the paraphrase test
EXAMINED_UNDER = {"tagged": ("tagged", "paraphrased"), "stripped": ("stripped",), "empty": ("empty",)}


def checkpoint_folder(path: Path | str) -> Path:
    """The ``pretrained_model`` folder of a checkpoint path (a training run's ``out`` takes
    the checkpoint chosen on validation tasks, ``best``, else its last); ValueError naming
    what is missing."""
    path = Path(path)
    for candidate in (path, path / "pretrained_model", path / "checkpoints" / "best" / "pretrained_model",
                      path / "checkpoints" / "last" / "pretrained_model"):
        if (candidate / CONFIG).is_file() and (candidate / WEIGHTS).is_file():
            return candidate
    raise ValueError(f"{path} is not a LeRobot checkpoint (no {CONFIG} and {WEIGHTS} in it, in "
                     f"pretrained_model/ or in checkpoints/best|last/pretrained_model/)")


def checkpoint_config(path: Path | str) -> dict:
    """The checkpoint's LeRobot policy config; ValueError when it is not one."""
    folder = checkpoint_folder(path)
    try:
        config = json.loads((folder / CONFIG).read_text())
        config["type"]
    except (json.JSONDecodeError, KeyError) as exc:
        raise ValueError(f"{folder / CONFIG}: not a LeRobot policy config ({exc})") from None
    return config


def checkpoint_type(path: Path | str) -> str:
    return checkpoint_config(path)["type"]


def check_weights(path: Path | str) -> Path:
    """The checkpoint's ``model.safetensors``; ValueError when it is cut short or is not
    one (its header read and its tensors' extent checked against the file's size)."""
    import safetensors

    weights = checkpoint_folder(path) / WEIGHTS
    try:
        with safetensors.safe_open(str(weights), "pt"):
            pass
    except Exception as exc:  # safetensors raises its own SafetensorError, and OSError
        raise ValueError(f"{weights} is not readable weights ({str(exc).splitlines()[0]})") from None
    return weights


def checkpoint_observation(path: Path | str) -> Observation:
    """What the checkpoint observes: its ``observation.json``; else what its config's input
    features say (the state's width, an image input or none), the instruction mode unknown."""
    from wolfvla.robot.state import STATE_MODES, state_dim

    folder = checkpoint_folder(path)
    recorded = Observation.load(folder)
    if recorded is not None:
        return recorded
    features = checkpoint_config(folder).get("input_features", {})
    width = (features.get("observation.state", {}).get("shape") or [None])[0]
    return Observation(state={state_dim(m): m for m in STATE_MODES}.get(width),
                       image="on" if any(f.get("type") == "VISUAL" for f in features.values()) else "off",
                       instruction=None)


def observation_protocol(observation: Observation, state: str | None = None, image: str | None = None,
                         instruction: str | None = None) -> dict:
    """The protocol's state, image and instruction settings for a checkpoint that observes
    ``observation``: a setting not given takes the checkpoint's; ValueError in one line
    naming what the checkpoint expects when a given one differs."""
    expected = {"state": (observation.state,), "image": (observation.image,),
                "instruction": EXAMINED_UNDER.get(observation.instruction, (None,))}
    given = {"state": state, "image": image, "instruction": instruction}
    conflicts = [f"--{k} {v}" for k, v in given.items() if v is not None and expected[k][0] is not None
                 and v not in expected[k]]
    if conflicts:
        expects = " ".join(f"--{k} {'|'.join(v)}" for k, v in expected.items() if v[0] is not None)
        raise ValueError(f"{', '.join(conflicts)}: the checkpoint was trained to observe {expects} "
                         "(leave the flag out to examine it so)")
    settings = {k: v if v is not None else expected[k][0] for k, v in given.items()}
    return {k: v for k, v in settings.items() if v is not None}


def apply_overrides(config, overrides: dict) -> None:
    """Sets inference settings on a loaded LeRobot config (``n_action_steps``,
    ``temporal_ensemble_coeff``, ...) and re-runs its own checks; ValueError naming an
    unknown key or the check that failed."""
    for key, value in overrides.items():
        if not hasattr(config, key):
            raise ValueError(f"policy type {config.type} has no setting {key!r}")
        setattr(config, key, value)
    try:
        config.__post_init__()
    except (ValueError, NotImplementedError) as exc:
        raise ValueError(f"{', '.join(f'{k}={v}' for k, v in overrides.items())}: {exc}") from None


def load_config(path: Path | str, overrides: dict | None = None):
    """The checkpoint's LeRobot config object (plugins registered), with ``overrides``."""
    from lerobot.configs.policies import PreTrainedConfig
    from lerobot.policies import factory  # noqa: F401  (registers LeRobot's own types: act, diffusion, ...)
    from lerobot.utils.import_utils import register_third_party_plugins

    import wolfvla.policy.vla.configuration_wolfvla  # noqa: F401  (type wolfvla, even without the plugin)

    register_third_party_plugins()
    config = PreTrainedConfig.from_pretrained(checkpoint_folder(path))
    config.device = "cpu"
    if overrides:
        apply_overrides(config, overrides)
    return config


def image_period(config: dict) -> int:
    """Control steps between the frames a checkpoint reads (``Policy.image_every``), from
    its config (``config.json`` with the inference overrides). WOLF-VLA reads the image only
    at a vision-language refresh: every ``vl_refresh_every`` steps when it is queried every
    step (one action executed, or a temporal ensemble), else at the first query at least
    that many steps after the last, i.e. every ``n * ceil(m / n)`` steps for queries every
    ``n = n_action_steps``. Every other type: 1 (LeRobot's queues may read every frame)."""
    if config.get("type") != "wolfvla":
        return 1
    refresh = int(config.get("vl_refresh_every", 1))
    if config.get("temporal_ensemble_coeff") is not None:
        return refresh
    queried = int(config.get("n_action_steps", 1))
    return queried * -(-refresh // queried)


class LeRobotCheckpointPolicy:
    sees_reference = False

    def __init__(self, path: Path | str, threads: int | None = None, overrides: dict | None = None):
        """``overrides``: inference settings of the loaded config, e.g. ``n_action_steps=1``
        and ``temporal_ensemble_coeff=0.01`` to re-query ACT every step; checked here."""
        self.path = checkpoint_folder(path)
        config = checkpoint_config(self.path)
        self.overrides = dict(overrides or {})
        if self.overrides:
            load_config(self.path, self.overrides)  # a bad setting fails now, not in a worker
        settings = ",".join(f"{k}={v}" for k, v in self.overrides.items())
        self.name = config["type"] + (f"[{settings}]" if settings else "")
        self.threads = threads
        self.needs_images = any(f.get("type") == "VISUAL" for f in config.get("input_features", {}).values())
        self.observation = checkpoint_observation(self.path)
        self.image_every = image_period({**config, **self.overrides})
        self._loaded = None

    def __getstate__(self):  # worker processes load the checkpoint themselves
        return {"path": self.path, "name": self.name, "threads": self.threads, "needs_images": self.needs_images,
                "overrides": self.overrides, "observation": self.observation, "image_every": self.image_every,
                "_loaded": None}

    def _load(self):
        import torch
        from lerobot.policies.factory import get_policy_class, make_pre_post_processors

        if self.threads:
            torch.set_num_threads(self.threads)
        config = load_config(self.path, self.overrides)
        # strict: LeRobot's default loads what matches and leaves the rest at random init, so a
        # config that no longer describes its weights would be examined as another network
        policy = get_policy_class(config.type).from_pretrained(self.path, config=config, strict=True)
        pre, post = make_pre_post_processors(config, pretrained_path=str(self.path),
                                             preprocessor_overrides={"device_processor": {"device": "cpu"}})
        state = config.robot_state_feature.shape[0] if config.robot_state_feature else None
        self._loaded = (policy, pre, post, list(config.image_features), state)

    def reset(self, observation):
        if self._loaded is None:
            self._load()
        policy, pre, post, _, state = self._loaded
        if state is not None and len(observation["state"]) != state:
            raise ValueError(f"{self.path} reads a {state}-value state; the environment gives "
                             f"{len(observation['state'])} (choose --state to match)")
        policy.reset()
        pre.reset()
        post.reset()

    def act(self, observation) -> np.ndarray:
        import torch

        policy, pre, post, image_keys, _ = self._loaded
        batch = {"observation.state": torch.as_tensor(np.asarray(observation["state"]), dtype=torch.float32),
                 "task": observation["instruction"]}
        for key in image_keys:
            batch[key] = torch.from_numpy(np.ascontiguousarray(observation["image"])).permute(2, 0, 1).float() / 255
        with torch.inference_mode():
            action = post(policy.select_action(pre(batch)))
        return action.reshape(-1).numpy().astype(np.float64)
