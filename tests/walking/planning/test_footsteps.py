"""Tests of footstep planning from a path and from commands (Sect. 4.1, Fig. 3)."""

import math

import numpy as np
import pytest

from walking.exceptions import ModelDefinitionError
from walking.planning.footsteps import (
    CommandFilter,
    Footstep,
    Side,
    commands_from_schedule,
    plan_footsteps_along_path,
    plan_footsteps_from_commands,
    plan_straight_footsteps,
    step_from_command,
)

R, D = 0.1, 0.05


def _frame(footsteps, origin, yaw):
    """Footstep positions in a frame at ``origin`` heading ``yaw``: (along, across),
    shape (n, 2)."""
    c, s = math.cos(yaw), math.sin(yaw)
    offsets = np.array([f.position for f in footsteps]) - origin
    return offsets @ np.array([[c, -s], [s, c]])


def _assert_side_by_side(a: Footstep, b: Footstep, half_width: float) -> None:
    assert a.side is b.side.other
    np.testing.assert_allclose(a.yaw, b.yaw)
    lateral = np.array([-math.sin(a.yaw), math.cos(a.yaw)])
    np.testing.assert_allclose(a.position - b.position, 2 * half_width * a.side.value * lateral,
                               atol=1e-12)


def test_side_other_and_sign():
    assert Side.LEFT.other is Side.RIGHT and Side.RIGHT.other is Side.LEFT
    assert Side.LEFT.value == 1 and Side.RIGHT.value == -1


@pytest.mark.parametrize("yaw", [0.0, 0.7, -2.5])
def test_straight_path_spacing(yaw):
    origin = np.array([0.3, -0.2])
    heading = np.array([math.cos(yaw), math.sin(yaw)])
    footsteps = plan_footsteps_along_path([origin, origin + 1.0 * heading], R, D)
    assert len(footsteps) == 2 + 10 + 1
    local = _frame(footsteps, origin, yaw)
    np.testing.assert_allclose(local[2:-1, 0], R * np.arange(1, 11), atol=1e-12)
    np.testing.assert_allclose(local[:, 1], [D * f.side.value for f in footsteps], atol=1e-12)
    np.testing.assert_allclose([f.yaw for f in footsteps], yaw)
    np.testing.assert_allclose(np.abs(np.diff(local[2:-1, 1])), 2 * D)
    for side in Side:
        along = [p for p, f in zip(local[2:-1, 0], footsteps[2:-1], strict=True) if f.side is side]
        np.testing.assert_allclose(np.diff(along), 2 * R)


def test_order_and_side_by_side_pairs():
    footsteps = plan_footsteps_along_path([[0, 0], [0.45, 0]], R, D, first_swing=Side.LEFT)
    assert footsteps[0].side is Side.RIGHT and footsteps[1].side is Side.LEFT
    # five steps, then closing
    assert [f.side for f in footsteps[2:]] == [Side.LEFT, Side.RIGHT] * 3
    _assert_side_by_side(footsteps[0], footsteps[1], D)
    _assert_side_by_side(footsteps[-1], footsteps[-2], D)
    np.testing.assert_allclose(0.5 * (footsteps[-1].position + footsteps[-2].position), [0.45, 0],
                               atol=1e-12)
    np.testing.assert_allclose([f.x for f in footsteps[2:-1]], [0.1, 0.2, 0.3, 0.4, 0.45])


def test_yaw_follows_a_quarter_circle():
    radius = 1.0
    theta = np.linspace(0.0, math.pi / 2, 400)
    path = radius * np.column_stack([np.cos(theta), np.sin(theta)])
    footsteps = plan_footsteps_along_path(path, R, D)
    body = np.array([f.position - f.side.value * D * np.array([-math.sin(f.yaw), math.cos(f.yaw)])
                     for f in footsteps])
    angle = np.arctan2(body[:, 1], body[:, 0])
    yaw = np.array([f.yaw for f in footsteps])
    np.testing.assert_allclose(np.linalg.norm(body, axis=1), radius, atol=1e-4)
    # Between equally spaced samples the chord is the tangent; the last sample before the
    # goal is closer than R to it, and the end headings use one-sided differences.
    np.testing.assert_allclose(yaw[2:-3], angle[2:-3] + math.pi / 2, atol=1e-3)
    half_turn = 0.5 * R / radius
    np.testing.assert_allclose(yaw[-3], angle[-3] + math.pi / 2, atol=half_turn)
    np.testing.assert_allclose(yaw[[0, -1]], [math.pi / 2, math.pi], atol=half_turn + 1e-3)
    assert np.all(np.diff(yaw[1:-1]) > 0)
    radii = np.linalg.norm([f.position for f in footsteps], axis=1)
    np.testing.assert_allclose(radii, [radius - D * f.side.value for f in footsteps], atol=2e-3)
    _assert_side_by_side(footsteps[-1], footsteps[-2], D)


@pytest.mark.parametrize(
    ("waypoints", "step_length", "half_width"),
    [([[0, 0], [1, 0]], 0.0, D), ([[0, 0], [1, 0]], R, -D), ([[0, 0]], R, D),
     ([[0, 0], [0, 0]], R, D)],
)
def test_path_footsteps_bad_arguments(waypoints, step_length, half_width):
    with pytest.raises(ModelDefinitionError):
        plan_footsteps_along_path(waypoints, step_length, half_width)


def test_straight_footsteps_positions():
    yaw, length = 0.4, 0.15
    footsteps = plan_straight_footsteps(5, length, D, start_xy=(1.0, 2.0), yaw=yaw)
    assert len(footsteps) == 2 + 5 + 1
    assert [f.side for f in footsteps] == [Side.LEFT, Side.RIGHT] + [Side.RIGHT, Side.LEFT] * 3
    local = _frame(footsteps, np.array([1.0, 2.0]), yaw)
    np.testing.assert_allclose(local[:, 0], length * np.array([0, 0, 1, 2, 3, 4, 5, 5]), atol=1e-12)
    np.testing.assert_allclose(local[:, 1], [D * f.side.value for f in footsteps], atol=1e-12)
    _assert_side_by_side(footsteps[-1], footsteps[-2], D)
    assert len(plan_straight_footsteps(0, length, D)) == 2


def test_command_filter_converges_geometrically():
    gain = 0.3
    command = np.array([0.1, -0.02, 0.2])
    command_filter = CommandFilter(gain)
    for k in range(1, 30):
        np.testing.assert_allclose(command_filter.update(command), (1 - (1 - gain) ** k) * command)
    command_filter.reset()
    np.testing.assert_allclose(command_filter.update(command), gain * command)
    np.testing.assert_allclose(CommandFilter(1.0).update(command), command)


@pytest.mark.parametrize("gain", [0.0, -0.1, 1.5])
def test_command_filter_bad_gain(gain):
    with pytest.raises(ModelDefinitionError):
        CommandFilter(gain)


def _initial_pair(yaw=0.0, origin=(0.0, 0.0)):
    lateral = D * np.array([-math.sin(yaw), math.cos(yaw)])
    left = Footstep(*(np.asarray(origin) + lateral), yaw, Side.LEFT)
    right = Footstep(*(np.asarray(origin) - lateral), yaw, Side.RIGHT)
    return left, right


def test_zero_commands_keep_the_feet_in_place():
    left, right = _initial_pair(yaw=0.8, origin=(0.5, -0.3))
    footsteps = plan_footsteps_from_commands(left, right, np.zeros((6, 3)), D, gain=0.5)
    assert footsteps[:2] == [left, right]
    for f in footsteps:
        expected = left if f.side is Side.LEFT else right
        np.testing.assert_allclose([f.x, f.y, f.yaw], [expected.x, expected.y, expected.yaw],
                                   atol=1e-12)


def test_constant_forward_command_advances_by_x_per_step():
    left, right = _initial_pair()
    footsteps = plan_footsteps_from_commands(left, right, np.tile([0.12, 0.0, 0.0], (6, 1)), D,
                                             first_swing=Side.LEFT)
    assert footsteps[0] is right and footsteps[1] is left
    np.testing.assert_allclose([f.x for f in footsteps[2:]], 0.12 * np.arange(1, 7))
    np.testing.assert_allclose([f.y for f in footsteps], [D * f.side.value for f in footsteps])


def test_filtered_commands_lag():
    left, right = _initial_pair()
    footsteps = plan_footsteps_from_commands(left, right, np.tile([0.1, 0.0, 0.0], (4, 1)), D,
                                             gain=0.5)
    np.testing.assert_allclose(np.diff([f.x for f in footsteps[1:]]),
                               [0.05, 0.075, 0.0875, 0.09375])


def test_lateral_and_turn_commands():
    support = Footstep(0.0, 0.0, math.pi / 2, Side.RIGHT)
    step = step_from_command(support, [0.1, 0.02, 0.3], D)
    assert step.side is Side.LEFT
    np.testing.assert_allclose([step.x, step.y, step.yaw],
                               [-(0.02 + 2 * D), 0.1, math.pi / 2 + 0.3])
    back = step_from_command(Footstep(0.0, 0.0, 0.0, Side.LEFT), [0.0, 0.02, 0.0], D)
    np.testing.assert_allclose([back.x, back.y], [0.0, 0.02 - 2 * D])
    with pytest.raises(ModelDefinitionError, match="cross"):
        step_from_command(Footstep(0.0, 0.0, 0.0, Side.LEFT), [0.0, 2 * D, 0.0], D)


def test_commands_bad_arguments():
    left, right = _initial_pair()
    with pytest.raises(ModelDefinitionError):
        plan_footsteps_from_commands(right, left, np.zeros((2, 3)), D)
    with pytest.raises(ModelDefinitionError):
        plan_footsteps_from_commands(left, right, np.zeros((2, 2)), D)


def test_a_schedule_gives_each_step_the_command_in_force_when_it_starts():
    starts = np.array([0.0, 1.0, 2.0])
    commands = np.array([[0.0, 0.0, 0.0], [0.1, 0.0, 0.0], [0.2, 0.05, -0.25]])
    u = commands_from_schedule(starts, commands, 0.4, 3.0)
    assert u.shape == (7, 3)  # steps at 0, 0.4, ..., 2.4 s
    assert u[:, 0] == pytest.approx([0, 0, 0, 0.1, 0.1, 0.2, 0.2])
    assert u[5] == pytest.approx([0.2, 0.05, -0.25 * 0.4])  # a yaw rate becomes a turn per step
    with pytest.raises(ModelDefinitionError):
        commands_from_schedule(np.array([1.0, 0.0]), commands[:2], 0.4, 3.0)
