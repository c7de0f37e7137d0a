"""Small instances of every task family, solved once per test session."""

from __future__ import annotations

import pytest


@pytest.fixture(scope="session")
def small_trajectories():
    from wolfvla.ocp import make_skill, synthesize
    from wolfvla.ocp.skills import SMALL_PARAMS

    return {family: synthesize(make_skill(family, **params)) for family, params in SMALL_PARAMS.items()}
