"""Range of motion per gait step and the paper's delta-ROM.

The paper (eq. ROM, delta-ROM) takes, for each task t and joint metric m (hip, knee,
ankle: the sagittal joints of ``rh5_constants.ROM_JOINTS``), the mean mu and standard
deviation sigma of the ROM *across steps*, and normalises the error of the mean by the
largest reference mean over all tasks:

    ROM = |theta_max - theta_min|,   delta-ROM_{t,m} = |mu_A - mu_R| / max_t' mu_R(t', m).

The unit step here is **one swing phase of one leg** (lift-off to touchdown), and the
ROM of a step is that of the swinging leg's joint over the swing. Swing phases are
found the same way in the reference and in the executed motion: a sole more than
``SWING_HEIGHT_M`` above the ground under it for at least ``MIN_SWING_STEPS`` control
steps (the reference's contact schedule agrees; tested). A squat has no swing: its
unit is the whole episode, once per leg.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from wolfvla.robot import rh5_constants as rh5
from wolfvla.robot.model import RobotModel

ROM_METRICS = ("hip", "knee", "ankle")
LEGS = ("left", "right")
SWING_HEIGHT_M = 0.02
MIN_SWING_STEPS = 3


def sole_heights(q: np.ndarray, robot: RobotModel, terrain) -> np.ndarray:
    """(T, 2) height of the left and right sole above the ground under it."""
    model = robot.pin_model
    data = model.createData()
    ids = [model.getFrameId(rh5.FEET_SITES[leg]) for leg in LEGS]
    out = np.empty((len(q), 2))
    for k, qk in enumerate(q):
        pin.framesForwardKinematics(model, data, qk)
        for j, fid in enumerate(ids):
            x, y, z = data.oMf[fid].translation
            out[k, j] = z - float(terrain.height(np.array([x]), np.array([y]))[0])
    return out


def swing_windows(in_swing: np.ndarray, min_steps: int = MIN_SWING_STEPS) -> list[tuple[int, int, int]]:
    """(leg, first, last) of every run of at least ``min_steps`` swing steps; ``in_swing``
    is (T, 2) bool, legs in ``LEGS`` order."""
    windows = []
    for leg in range(in_swing.shape[1]):
        column = np.r_[False, in_swing[:, leg], False].astype(int)
        starts = np.flatnonzero(np.diff(column) == 1)
        ends = np.flatnonzero(np.diff(column) == -1)
        windows += [(leg, int(s), int(e - 1)) for s, e in zip(starts, ends) if e - s >= min_steps]
    return sorted(windows, key=lambda w: w[1])


def step_roms(q: np.ndarray, robot: RobotModel, terrain) -> dict[str, list[float]]:
    """ROM of every metric in every unit step of a motion (q: (T, 32))."""
    q = np.asarray(q)
    windows = swing_windows(sole_heights(q, robot, terrain) > SWING_HEIGHT_M)
    if not windows:  # no stepping (squat): the whole motion, once per leg
        windows = [(leg, 0, len(q) - 1) for leg in range(len(LEGS))]
    out: dict[str, list[float]] = {m: [] for m in ROM_METRICS}
    for metric in ROM_METRICS:
        columns = 7 + robot.joint_indices(rh5.ROM_JOINTS[metric])  # left, right
        for leg, first, last in windows:
            angles = q[first:last + 1, columns[leg]]
            out[metric].append(float(angles.max() - angles.min()))
    return out


def mu_sigma(values: list[float]) -> tuple[float, float]:
    """Mean and standard deviation across steps (NaN when there are none)."""
    if not values:
        return float("nan"), float("nan")
    return float(np.mean(values)), float(np.std(values))


def rom_normaliser(reference_steps: dict[str, dict[str, list[float]]]) -> dict[str, float]:
    """max_t' mu_R(t', m) for every metric m, over the tasks t' (families) of a
    reference set; ``reference_steps[t][m]`` pools the step ROMs of task t."""
    return {m: max(mu_sigma(steps[m])[0] for steps in reference_steps.values()) for m in ROM_METRICS}


def delta_rom(actual: list[float], reference: list[float], normaliser: float) -> float:
    """delta-ROM in percent from the step ROMs of one task and metric."""
    mu_a, mu_r = mu_sigma(actual)[0], mu_sigma(reference)[0]
    if not np.isfinite(mu_a) or not np.isfinite(mu_r) or normaliser <= 0:
        return float("nan")
    return 100.0 * abs(mu_a - mu_r) / normaliser
