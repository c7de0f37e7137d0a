"""What an action is, defined once for the dataset, the environment and every policy.

An action is 25 **delta joint targets** in radians, in the order of
``rh5_constants.ACTUATED_JOINTS``, relative to the joint positions **measured** at
the start of the control step:

    q_target = q_measured + action

The servo targets are held for one control period (30 ms), then the next action is
read. The dataset records, at each step, the action that produced the executed
targets (``targets - q_measured``); the gymnasium environment applies exactly the
inverse. Measured, not previous-target, reference: a policy then never needs to
remember what it commanded, and a delta of zero means "hold where you are".
"""

from __future__ import annotations

import numpy as np

ACTION_DIM = 25


def action_from_targets(joint_targets: np.ndarray, q_measured_joints: np.ndarray) -> np.ndarray:
    return np.asarray(joint_targets, dtype=float) - np.asarray(q_measured_joints, dtype=float)


def targets_from_action(action: np.ndarray, q_measured_joints: np.ndarray) -> np.ndarray:
    action = np.asarray(action, dtype=float)
    if action.shape != (ACTION_DIM,):
        raise ValueError(f"an action is {ACTION_DIM} delta joint targets, got shape {action.shape}")
    if not np.all(np.isfinite(action)):
        raise ValueError("the action contains NaN or infinite values")
    return np.asarray(q_measured_joints, dtype=float) + action
