"""The humanoid command strategy, without a simulator."""

import dataclasses

import numpy as np
import pytest

from walking.framework import CycleSolution, FootCorrection, FrameworkSettings, WalkingFramework
from walking.models import BoundThreeMass, LegBinding, LipmModel
from walking.planning.footsteps import Footstep, Side, plan_footsteps_from_commands
from walking.planning.gait import FootGeometry, GaitPlan
from walking.robot.command import PoseTargets, WaistFeetCommand
from walking.robot.description import load_description
from walking.robot.kinematics import kinematics
from walking.robot.mass_map import BodyGeometry, MassMap
from walking.state_machine import PhaseTimings, WalkState

DT = 0.02
KIN = kinematics(load_description())  # COMAN
GEOMETRY = BodyGeometry(
    sole_offsets=np.array([[0.03, 0.0], [0.03, 0.0]]), ankle_height=0.09, waist_height=0.48,
    hips=np.array([leg.hip for leg in KIN.legs]),
    leg_com_offsets=np.array([[0.0345, 0.001], [0.0345, -0.001]]),
    torso_com_offset=np.array([0.009, 0.0]), leg_masses=np.array([6.42, 6.42]),
    torso_mass=18.62)
MODEL = BoundThreeMass(LegBinding(
    leg_masses=np.array([6.42, 6.42]), leg_heights=np.array([0.276, 0.276]), torso_mass=18.62,
    torso_height=0.670, leg_com_offsets=GEOMETRY.leg_com_offsets, hips=GEOMETRY.hips[:, :2],
    torso_offset=GEOMETRY.torso_com_offset, sole_offsets=GEOMETRY.sole_offsets))


def turning_plan(turn: float = 0.1) -> GaitPlan:
    left = Footstep(0.03, 0.0726, 0.0, Side.LEFT)
    right = Footstep(0.03, -0.0726, 0.0, Side.RIGHT)
    steps = plan_footsteps_from_commands(left, right, np.array([[0.05, 0.0, turn]] * 3),
                                         0.0726)
    return GaitPlan(steps, PhaseTimings(0.4, 0.24, 0.16), FootGeometry(0.2, 0.1, 0.9, 0.04),
                    0.509, t_start=0.2)


def _cycle(time, estimate, jerk, plan, model=MODEL, correction=None):
    horizon = plan.sample(time + DT * np.arange(1, 81))
    first = np.zeros((2, model.input_dim))
    first[:, model.torso_index] = jerk
    correction = correction or FootCorrection(None, np.zeros((2, 3)), np.zeros(2), 0.0)
    return CycleSolution(time, 0, estimate, first, [], horizon,
                         horizon.feet[:, :, :2], correction)


def test_waist_follows_the_cubic_of_the_jerk_and_stays_continuous():
    plan = turning_plan()
    command = WaistFeetCommand(MODEL, plan, MassMap.three_mass(GEOMETRY), DT, substeps=4)
    x = np.array([[0.01, 0.1, 0.5], [0.0, -0.05, 0.2]])
    targets, jerks = command.command(_cycle(0.0, x, np.array([3.0, -1.0]), plan))
    tau = DT * np.arange(1, 5) / 4
    expected_x = 0.01 + 0.1 * tau + 0.5 * tau**2 / 2 + 3.0 * tau**3 / 6 - 0.009
    np.testing.assert_allclose(targets.waist[:, 0], expected_x, atol=1e-12)
    np.testing.assert_allclose(targets.waist[:, 2], 0.48)
    np.testing.assert_allclose(jerks[:, 1], [3.0, -1.0])
    # The next period starts where this one ended, whatever the estimate says now.
    x[:, 0] += 0.05
    later, _ = command.command(_cycle(DT, x, np.zeros(2), plan))
    step = (later.waist[0, 0] - targets.waist[-1, 0])
    assert abs(step) < 0.1 * DT  # a velocity-sized step, not the 5 cm jump
    np.testing.assert_allclose(targets.ankles[:, 0], [[0.0, 0.0726, 0.09]] * 4, atol=1e-12)


def test_the_swing_foot_takes_the_correction_the_mpc_chose():
    plan = turning_plan(0.0)
    single = next(p for p in plan.phases if p.state is WalkState.SINGLE_SUPPORT)
    moving = 0 if single.other.side is Side.LEFT else 1
    command = WaistFeetCommand(MODEL, plan, MassMap.three_mass(GEOMETRY), DT, substeps=4)
    now = single.t_start + 0.1
    remaining = single.t_start + single.duration - now
    state = np.array([[0.01, 0.0, 0.0], [-0.005, 0.0, 0.0]])
    correction = FootCorrection(moving, state, np.array([0.03, -0.02]), remaining)
    plain, _ = command.command(_cycle(now, np.zeros((2, 3)), np.zeros(2), plan))
    moved, _ = command.command(_cycle(now, np.zeros((2, 3)), np.zeros(2), plan,
                                      correction=correction))
    offset = moved.ankles[:, :, :2] - plain.ankles[:, :, :2]
    np.testing.assert_allclose(offset[:, 1 - moving], 0.0, atol=1e-15)  # the stance foot
    np.testing.assert_allclose(offset[:, moving], correction.at(DT * np.arange(1, 5) / 4)[
        :, moving], atol=1e-15)
    assert np.all(np.diff(offset[:, moving, 0]) > 0)  # on its way to the 3 cm landing
    np.testing.assert_allclose(moved.ankles[:, :, 2], plain.ankles[:, :, 2])  # same lift


def test_support_loads_follow_the_zmp_reference():
    soles = np.array([[[0.0, 0.1, 0.0], [0.0, -0.1, 0.0]]] * 2)
    targets = PoseTargets(np.zeros(2), np.zeros((2, 3)), np.zeros(2), np.zeros((2, 2, 3)),
                          np.zeros((2, 2)), soles, np.array([[0.0, 0.05], [0.01, -0.1]]),
                          np.array([False, True]), np.array([0, 1]))
    share, cops = targets.support_loads(0)
    np.testing.assert_allclose(share, [0.75, 0.25])
    np.testing.assert_allclose(cops, soles[0])
    share, cops = targets.support_loads(1)
    np.testing.assert_allclose(share, [0.0, 1.0])
    np.testing.assert_allclose(cops[1], [0.01, -0.1, 0.0])


@pytest.mark.parametrize("model", [MODEL, LipmModel(31.46, 0.509)])
def test_the_framework_drives_the_humanoid_strategy(model):
    plan = turning_plan()
    lipm = isinstance(model, LipmModel)
    mass_map = (MassMap.lipm(GEOMETRY, np.array([0.0194, 0.0])) if lipm
                else MassMap.three_mass(GEOMETRY))
    command = WaistFeetCommand(model, plan, mass_map, DT)
    measured = np.array([[0.0345, 0.009, 0.0345, 0.03], [0.0736, 0.0, -0.0736, 0.0]])
    fw = WalkingFramework(model, plan, FrameworkSettings(), command=command,
                          initial_measurement=measured, decide_landing=not lipm)
    targets, tel = fw.step(0.0, measured)
    assert isinstance(targets, PoseTargets) and targets.waist.shape == (5, 3)
    np.testing.assert_allclose(tel.estimated_masses[0 if lipm else 1], measured[:, 1],
                               atol=1e-3)
    # The waist starts where the measurement puts it: the model's torso (or COM)
    # minus its offset from the waist.
    waist = measured[:, 1] - mass_map.torso_offset
    np.testing.assert_allclose(targets.waist[0, :2], waist, atol=1e-3)


def test_moved_targets_are_dataclasses_replace():
    rng = np.random.default_rng(0)
    targets = PoseTargets(*(rng.normal(size=shape) for shape in (
        (3,), (3, 3), (3,), (3, 2, 3), (3, 2), (3, 2, 3), (3, 2))),
        np.array([True, False, True]), np.array([0, 1, 0]))
    ankles, waist = rng.normal(size=(3, 2, 3)), rng.normal(size=(3, 3))
    for got, expected in ((targets.moved(ankles), dataclasses.replace(targets, ankles=ankles)),
                          (targets.moved(ankles, waist),
                           dataclasses.replace(targets, ankles=ankles, waist=waist))):
        assert all(getattr(got, f) is getattr(expected, f)
                   for f in PoseTargets.__dataclass_fields__)
