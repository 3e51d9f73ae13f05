"""The disk circuit (Sect. 7.2.1): closes its lap, keeps its distance, steers by position."""

import math

import numpy as np
import pytest

from walking.exceptions import ModelDefinitionError
from walking.planning.circuit import Circuit, PlanToWorld, plan_footsteps_around, track_radius
from walking.planning.footsteps import Footstep, Side

D = 0.0726
CENTER = np.array([0.0, 1.8])
LEFT, RIGHT = Footstep(0.0, D, 0.0, Side.LEFT), Footstep(0.0, -D, 0.0, Side.RIGHT)


def _bodies(feet, to_world=None):
    p = np.array([f.position for f in feet])
    mid = 0.5 * (p[1:] + p[:-1])
    return mid if to_world is None else to_world.point(mid)


@pytest.mark.parametrize("step", [0.08, 0.15, 0.25])
def test_the_lap_closes_at_the_start_keeping_its_distance(step):
    feet = plan_footsteps_around(LEFT, RIGHT, CENTER, 2.0, step, D)
    bodies = _bodies(feet)
    assert np.linalg.norm(bodies[-1]) < step  # back at the start, within a step
    distance = np.linalg.norm(bodies - CENTER, axis=1)
    half = len(distance) // 2  # halfway round: at the kept distance
    assert distance[half] == pytest.approx(2.0, abs=0.07)  # chords of long steps
    assert distance.min() > 1.75 and distance.max() < 2.1
    assert feet[-1].yaw == pytest.approx(2 * math.pi, abs=0.25)  # one turn, rejoining tangent
    assert all(a.side is not b.side for a, b in zip(feet[2:], feet[3:], strict=False))
    assert feet[2].side is Side.RIGHT  # the first step is the first swing foot's
    turns = np.abs(np.diff([f.yaw for f in feet]))
    assert turns.max() <= 0.3 + 1e-12


def test_continuing_on_the_plan_reproduces_the_plan():
    feet = plan_footsteps_around(LEFT, RIGHT, CENTER, 2.0, 0.15, D)
    circuit = Circuit(CENTER, np.zeros(2), 2.0, 0.15, D)
    again = circuit.continue_from(feet[:30])
    assert np.array([(f.x, f.y, f.yaw) for f in again]) == pytest.approx(
        np.array([(f.x, f.y, f.yaw) for f in feet]))


def test_a_drifted_robot_is_steered_back_to_its_real_start():
    feet = plan_footsteps_around(LEFT, RIGHT, CENTER, 2.0, 0.15, D)
    # the robot is 0.2 m aside and turned 0.15 rad from its plan at footstep 20
    to_world = PlanToWorld(feet[20].position, feet[20].position + [0.0, -0.2], 0.15)
    drifted = Circuit(CENTER, np.zeros(2), 2.0, 0.15, D).continue_from(feet[:21], to_world)
    world = _bodies(drifted, to_world)
    assert np.linalg.norm(world[-1]) < 0.15
    unsteered = _bodies(feet, to_world)  # the old plan, walked from the drifted pose
    assert np.linalg.norm(unsteered[-1]) > 0.3


def test_the_transform_is_rigid():
    t = PlanToWorld(np.array([1.0, 0.0]), np.array([2.0, 1.0]), math.pi / 2)
    assert t.point(np.array([1.0, 0.0])) == pytest.approx([2.0, 1.0])
    assert t.point(np.array([2.0, 0.0])) == pytest.approx([2.0, 2.0])
    assert t.heading(0.1) == pytest.approx(0.1 + math.pi / 2)


def test_the_track_blends_from_and_back_to_the_start_radius():
    assert track_radius(0.0, 2.0, 1.8) == pytest.approx(1.8)
    assert track_radius(math.pi, 2.0, 1.8) == pytest.approx(2.0)
    assert track_radius(2 * math.pi, 2.0, 1.8) == pytest.approx(1.8)
    assert track_radius(7.0, 2.0, 1.8) == pytest.approx(1.8)


def test_a_centre_on_the_right_cannot_be_circled_counter_clockwise():
    with pytest.raises(ModelDefinitionError, match="did not close"):
        plan_footsteps_around(LEFT, RIGHT, np.array([0.0, -1.8]), 2.0, 0.2, D, max_turn=0.01)
