"""The foot stabilizers together: each switched on alone acts where it should, all off is
the identity (walking.robot.foot_stabilizers)."""

import numpy as np

from walking.robot.ankle_compliance import ComplianceGains
from walking.robot.command import PoseTargets
from walking.robot.description import load_description
from walking.robot.foot_stabilizers import FootStabilizers, FootStabilizerSettings
from walking.robot.force_difference import ForceDifferenceSettings
from walking.robot.kinematics import kinematics, standing_pose

from .test_landing_compliance import straight_plan

KIN = kinematics(load_description())  # COMAN
DT, WEIGHT = 0.02, 300.0
OFFSETS = np.zeros((2, 2))  # sole centres under the ankles


def _double_support(k: int = 1) -> PoseTargets:
    soles = np.array([[[0.0, 0.07, 0.0], [0.0, -0.07, 0.0]]] * k)
    ankles = soles + [0.0, 0.0, KIN.legs[0].ankle_to_sole]
    return PoseTargets(times=np.arange(1, k + 1) * DT / k, waist=np.array([[0.0, 0.0, 0.48]] * k),
                       waist_yaw=np.zeros(k), ankles=ankles, foot_yaws=np.zeros((k, 2)),
                       soles=soles, zmp=np.zeros((k, 2)), single_support=np.zeros(k, bool),
                       stance=np.zeros(k, int))


def _stabilizers(**settings) -> FootStabilizers:
    return FootStabilizers(KIN, straight_plan(), OFFSETS, FootStabilizerSettings(**settings))


def _readings(cop_x: float) -> tuple[np.ndarray, np.ndarray]:
    """Raw F/T readings of two feet carrying half the weight each, the left one's
    centre of pressure ``cop_x`` ahead of its ankle (the right one's under it)."""
    h = KIN.ft_height
    forces = np.array([[0.0, 0.0, -WEIGHT / 2]] * 2)  # the sensor reads the foot's push
    torques = np.zeros((2, 3))
    torques[0, 1] = cop_x * WEIGHT / 2  # foot_cop: x = -(ty + h fx) / fz
    assert h > 0
    return forces, torques


def _adjust(stabilizers: FootStabilizers, cop_x: float):
    targets = _double_support()
    q = standing_pose(KIN)[None]
    forces, torques = _readings(cop_x)
    cops = np.zeros((2, 3))
    cops[:, :2] = targets.soles[0, :, :2]
    return q, stabilizers.adjust_joints(0.0, DT, q, targets, cops, q[0], np.eye(3), forces,
                                        torques, np.zeros(2))


def test_all_off_changes_nothing():
    stabilizers = _stabilizers()
    targets = _double_support()
    assert stabilizers.adjust_targets(targets, np.array([0.5, 0.5]), np.array([200.0, 100.0]),
                                      DT) is targets
    q, (adjusted, stiffness) = _adjust(stabilizers, 0.03)
    np.testing.assert_array_equal(adjusted, q)
    np.testing.assert_array_equal(stiffness, np.ones(KIN.n_joints))
    np.testing.assert_allclose(stabilizers.telemetry["cop_error_m"][0], [0.03, 0.0], atol=1e-12)


def test_the_force_difference_control_moves_the_feet_apart_in_height_only():
    stabilizers = _stabilizers(force_difference=ForceDifferenceSettings(gain_mpns=1e-4))
    targets = _double_support()
    out = stabilizers.adjust_targets(targets, np.array([0.5, 0.5]), np.array([200.0, 100.0]), DT)
    lift = out.ankles[0, :, 2] - targets.ankles[0, :, 2]
    assert lift[0] > 0 > lift[1]  # the overloaded left foot goes up, the right one down
    np.testing.assert_allclose(lift[0], -lift[1])
    np.testing.assert_array_equal(out.ankles[..., :2], targets.ankles[..., :2])


def test_the_foot_damping_turns_the_loaded_ankle_towards_the_wanted_cop_only():
    stabilizers = _stabilizers(ankle=ComplianceGains())
    q, (adjusted, _) = _adjust(stabilizers, 0.03)
    changed = np.flatnonzero(np.abs(adjusted[0] - q[0]) > 0)
    ankles, _ = KIN.ankle_joints()
    assert set(changed) <= set(ankles[:2])  # the left ankle alone: its CoP is off
    assert changed.size > 0
    q2, (again, _) = _adjust(_stabilizers(ankle=ComplianceGains()), -0.03)
    np.testing.assert_allclose(again[0] - q2[0], -(adjusted[0] - q[0]))  # the other way
