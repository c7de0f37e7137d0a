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


@pytest.fixture(scope="session")
def small_trajectories():
    """The quick instance of every task family, solved once per session."""
    from wolfvla.ocp import make_skill, synthesize
    from wolfvla.ocp.skills import SMALL_PARAMS

    return {family: synthesize(make_skill(family, **params)) for family, params in SMALL_PARAMS.items()}


@pytest.fixture(scope="session")
def default_trajectories():
    """Every task family at its default parameters (about a minute on 2 cores)."""
    from wolfvla.ocp import SKILLS, make_skill, synthesize

    return {family: synthesize(make_skill(family)) for family in SKILLS}
