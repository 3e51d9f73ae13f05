"""The closed-form leg kinematics (numpy only) on COMAN's description, and its figures."""

import warnings

import numpy as np
import pytest

from walking.robot.description import FEET, load_description
from walking.robot.kinematics import (
    JointLimitWarning,
    kinematics,
    leg_fk,
    leg_ik,
    sole_to_ankle,
    solve_leg,
)
from walking.robot.rotations import rot_z

STAND_WAIST_HEIGHT = 0.48
COMAN = load_description()
KIN = kinematics(COMAN)


def leg_geometry(side: str):
    return KIN.legs[FEET.index(side)]


def test_figures_from_the_tables():
    assert sum(link.mass for link in COMAN.links.values()) == pytest.approx(31.4639, abs=1e-4)
    assert len([j for j in COMAN.joints.values() if j.type == "revolute"]) == 31
    for side, sign in (("left", 1), ("right", -1)):
        g = leg_geometry(side)
        np.testing.assert_allclose(g.hip, [0.0, sign * 0.0726, 0.0], atol=1e-12)
        assert g.thigh == pytest.approx(0.2258)
        assert g.shank == pytest.approx(0.201)
        assert g.ankle_to_sole == pytest.approx(0.09)
        assert g.ankle_to_ft == pytest.approx(0.065)
    # The IMU is mounted with x_imu = y_waist, y_imu = z_waist, z_imu = x_waist.
    R = COMAN.joints["imu_joint"].rotation
    np.testing.assert_allclose(R, [[0, 0, 1], [1, 0, 0], [0, 1, 0]], atol=1e-11)
    np.testing.assert_array_equal(KIN.imu_in_root, R)
    assert KIN.ft_height == pytest.approx(0.025)


def test_standing_pose():
    for side in FEET:
        g = leg_geometry(side)
        q = leg_ik(g, [g.hip[0], g.hip[1], g.ankle_to_sole - STAND_WAIST_HEIGHT])
        assert q[3] == pytest.approx(0.838, abs=1e-3)
        assert q[0] == pytest.approx(-q[3] / 2, abs=0.03)  # hip pitch
        assert q[0] + q[3] + q[5] == pytest.approx(0.0, abs=1e-12)  # foot flat
        np.testing.assert_allclose(q[[1, 2, 4]], 0.0, atol=1e-12)


@pytest.mark.parametrize("side", FEET)
def test_ik_reaches_random_targets_around_the_stance(side):
    g = leg_geometry(side)
    rng = np.random.default_rng(7)
    stand = np.array([g.hip[0], g.hip[1], g.ankle_to_sole - STAND_WAIST_HEIGHT])
    for _ in range(500):
        target = stand + rng.uniform([-0.08, -0.04, -0.02], [0.08, 0.04, 0.1])
        yaw = rng.uniform(-0.4, 0.4)
        sol = solve_leg(g, target, yaw)
        assert sol.reachable and not sol.clipped
        assert np.all(sol.q >= g.lower) and np.all(sol.q <= g.upper)
        ankle, R = leg_fk(g, sol.q)
        assert np.linalg.norm(ankle - target) < 1e-3
        np.testing.assert_allclose(ankle, target, atol=1e-12)
        np.testing.assert_allclose(R, rot_z(yaw), atol=1e-12)


def test_ik_with_a_full_foot_rotation_and_sole_input():
    rng = np.random.default_rng(2)
    for side in FEET:
        g = leg_geometry(side)
        for _ in range(100):
            q = rng.uniform(0.5 * g.lower, 0.5 * g.upper)
            q[3] = rng.uniform(0.3, 1.5)
            ankle, R = leg_fk(g, q)
            sol = solve_leg(g, ankle, foot_rotation=R)
            np.testing.assert_allclose(sol.q, q, atol=1e-9)
        sole = np.array([0.02, g.hip[1], -0.39])
        ankle = sole_to_ankle(g, sole)
        np.testing.assert_allclose(ankle, sole + [0, 0, 0.09])


def test_ik_clips_and_warns():
    g = leg_geometry("left")
    far = g.hip + [0.0, 0.0, -0.6]  # beyond the straight leg
    sol = solve_leg(g, far)
    assert not sol.reachable
    with pytest.warns(JointLimitWarning, match="out of reach"):
        q = leg_ik(g, far)
    np.testing.assert_allclose(q[3], 0.0, atol=1e-12)
    wide = g.hip + [0.0, -0.25, -0.3]  # needs more inward hip roll than the limit
    sol = solve_leg(g, wide)
    assert sol.clipped
    assert np.all(sol.q >= g.lower) and np.all(sol.q <= g.upper)
    with pytest.warns(JointLimitWarning, match="clipped"):
        leg_ik(g, wide)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        leg_ik(g, wide, warn=False)


def test_a_joint_about_the_opposite_axis_flips_its_angle():
    """A knee about -y (a description's choice of sign) gives the same leg with the
    knee angle negated: FK and IK agree with the original chain's."""
    import dataclasses
    from types import MappingProxyType

    from walking.robot.kinematics import leg_geometry as geometry_of

    knee = COMAN.legs[0].joints[3]
    row = COMAN.joints[knee]
    flipped = dataclasses.replace(COMAN, joints=MappingProxyType({
        **COMAN.joints, knee: dataclasses.replace(row, axis=(0.0, -1.0, 0.0),
                                                  lower=-row.upper, upper=-row.lower)}))
    g, h = leg_geometry("left"), geometry_of(flipped, flipped.legs[0])
    np.testing.assert_array_equal(h.signs, [1, 1, 1, -1, 1, 1])
    target = g.hip + [0.02, 0.01, -0.38]
    q, p = solve_leg(g, target).q, solve_leg(h, target).q
    np.testing.assert_allclose(p, q * [1, 1, 1, -1, 1, 1], atol=1e-15)
    for a, b in zip(leg_fk(g, q), leg_fk(h, p), strict=True):
        np.testing.assert_allclose(a, b, atol=1e-15)


def test_a_chain_the_closed_form_cannot_solve_is_refused():
    import dataclasses
    from types import MappingProxyType

    from walking.exceptions import ModelDefinitionError
    from walking.robot.kinematics import leg_geometry as geometry_of

    hip = COMAN.legs[0].joints[1]
    bad = dataclasses.replace(COMAN, joints=MappingProxyType({
        **COMAN.joints, hip: dataclasses.replace(COMAN.joints[hip], axis=(0.0, 0.0, 1.0))}))
    with pytest.raises(ModelDefinitionError, match="hip roll.*assumes axis"):
        geometry_of(bad, bad.legs[0])
    knee = COMAN.legs[0].joints[3]
    bad = dataclasses.replace(COMAN, joints=MappingProxyType({
        **COMAN.joints, knee: dataclasses.replace(COMAN.joints[knee], pos=(0.01, 0.0, -0.12))}))
    with pytest.raises(ModelDefinitionError, match="x/y parts"):
        geometry_of(bad, bad.legs[0])
