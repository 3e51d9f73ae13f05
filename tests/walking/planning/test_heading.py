"""A straight walk steered back to its heading (walking.planning.heading)."""

import math

import numpy as np
import pytest

from walking.exceptions import ModelDefinitionError
from walking.planning.circuit import PlanToWorld
from walking.planning.footsteps import plan_straight_footsteps
from walking.planning.heading import keep_heading

D, L = 0.0726, 0.1


def test_a_robot_on_its_plan_keeps_the_plan():
    feet = plan_straight_footsteps(12, L, D)
    kept = keep_heading(feet, 5, PlanToWorld.identity(), 0.0, L, D, 0.3)
    assert len(kept) == len(feet)
    for a, b in zip(feet, kept, strict=True):
        assert a.side is b.side and a.yaw == b.yaw
        np.testing.assert_allclose(b.position, a.position, atol=1e-12)


@pytest.mark.parametrize("drift", [0.05, -0.2, 0.7])
def test_a_turned_robot_turns_back_by_at_most_max_turn_a_step(drift):
    feet = plan_straight_footsteps(20, L, D)
    anchor = feet[4].position
    to_world = PlanToWorld(anchor, anchor, drift)  # the support foot turned by drift
    kept = keep_heading(feet, 5, to_world, 0.0, L, D, 0.3)
    headings = [to_world.heading(f.yaw) for f in kept]
    assert headings[:5] == pytest.approx([drift] * 5)  # the previewed ones stay
    turns = np.diff(headings[4:])
    assert np.all(np.abs(turns) <= 0.3 + 1e-12)
    assert np.all(np.sign(turns[turns != 0]) == -math.copysign(1, drift))  # back, never past
    steps = math.ceil(abs(drift) / 0.3 - 1e-12)
    assert headings[4 + steps:] == pytest.approx([0.0] * (len(kept) - 4 - steps), abs=1e-12)
    # the same step length along each step's own heading, sides alternating, and a
    # closing step beside the last
    assert all(a.side is not b.side for a, b in zip(kept[4:], kept[5:], strict=False))
    for support, foot in zip(kept[4:-2], kept[5:-1], strict=True):
        c, s = math.cos(support.yaw), math.sin(support.yaw)
        forward = c * (foot.x - support.x) + s * (foot.y - support.y)
        assert forward == pytest.approx(L)
    assert kept[-1].yaw == kept[-2].yaw
    c, s = math.cos(kept[-2].yaw), math.sin(kept[-2].yaw)
    assert c * (kept[-1].x - kept[-2].x) + s * (kept[-1].y - kept[-2].y) == pytest.approx(0.0)


@pytest.mark.parametrize("first", [1, 22, 23])
def test_first_must_leave_the_initial_pair_and_the_closing_step(first):
    feet = plan_straight_footsteps(20, L, D)  # 23 footsteps
    with pytest.raises(ModelDefinitionError, match="first"):
        keep_heading(feet, first, PlanToWorld.identity(), 0.0, L, D, 0.3)
