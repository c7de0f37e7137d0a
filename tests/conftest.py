"""Shared fixtures. Slow tests run only with ``-m slow``; notebooks run in smoke mode."""

from __future__ import annotations

import os

import pytest

import wolfvla  # noqa: F401  (selects headless EGL rendering before any test imports mujoco)

os.environ.setdefault("WOLFVLA_SMOKE", "1")  # inherited by the nbval kernels


def pytest_collection_modifyitems(config, items):
    if "slow" in (config.getoption("-m") or ""):
        return
    skip = pytest.mark.skip(reason="slow: run with -m slow")
    for item in items:
        if "slow" in item.keywords:
            item.add_marker(skip)


@pytest.fixture(scope="session")
def robot():
    from wolfvla.robot import RobotModel

    return RobotModel.load()
