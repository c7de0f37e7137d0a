"""Phase plans, references and terrain."""

from __future__ import annotations

import numpy as np
import pytest

from wolfvla.ocp.builder import swing_reference
from wolfvla.ocp.phases import FootPose, Step
from wolfvla.ocp.skills import StairsUpDown, Turn, WalkForward
from wolfvla.ocp.terrain import Staircase


def test_swing_reference_ends_at_target():
    start, end = FootPose(0.0, 0.1), FootPose(0.4, 0.12, 0.0, 0.3)
    ref = swing_reference(start, end, 0.06, 1.0)
    np.testing.assert_allclose(ref.translation, end.position, atol=1e-12)
    mid = swing_reference(start, end, 0.06, 0.5)
    assert mid.translation[2] == pytest.approx(0.06)


def test_stair_swing_clears_the_riser():
    """Going up, the foot is above the new tread before its toe crosses the riser."""
    stairs = Staircase(start_x=0.6)
    start, end = FootPose(0.44, -0.11), FootPose(0.75, -0.11, 0.10)
    for s in np.linspace(0.01, 1.0, 200):
        ref = swing_reference(start, end, 0.05, s)
        toe = ref.translation[0] + 0.11
        assert ref.translation[2] >= stairs.height(np.array([toe]))[0] - 1e-9


def test_staircase_geometry():
    stairs = Staircase(start_x=1.0, rise=0.1, tread=0.3, n_up=3, n_down=3, landing=0.3)
    heights = [b[2] for b in stairs.blocks()]
    assert heights == pytest.approx([0.1, 0.2, 0.3, 0.2, 0.1])
    assert stairs.height(np.array([0.5, 1.1, 1.5, 2.5]))[0] == 0.0
    assert stairs.end_x == pytest.approx(2.5)
    with pytest.raises(ValueError, match="rise"):
        Staircase(start_x=1.0, rise=1.0)


def test_plans_alternate_feet_and_turn_limits():
    phases, _ = WalkForward(distance=1.0).plan()
    swings = [p.swing for p in phases if isinstance(p, Step)]
    assert all(a != b for a, b in zip(swings, swings[1:]))
    phases, _ = Turn().plan()
    yaws = [p.target.yaw for p in phases if isinstance(p, Step)]
    assert np.max(np.abs(np.diff([0.0] + yaws))) <= np.radians(45) + 1e-9
    assert yaws[-1] == pytest.approx(np.pi)
    phases, stairs = StairsUpDown().plan()
    landed = [p.target.z for p in phases if isinstance(p, Step)]
    assert max(landed) == pytest.approx(3 * stairs.rise) and landed[-1] == 0.0
