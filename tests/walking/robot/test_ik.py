"""Joint targets from waist and feet targets, and roll-pitch (``walking.robot.ik``)."""

import numpy as np
import pytest

from walking.robot.command import PoseTargets
from walking.robot.description import load_description
from walking.robot.ik import joint_targets, joint_targets_of, roll_pitch
from walking.robot.kinematics import kinematics, leg_fk, solve_leg, standing_pose
from walking.robot.rotations import rot_x, rot_y, rot_z

KIN = kinematics(load_description())  # COMAN


def _pose_targets(waist, waist_yaw, ankles, foot_yaws) -> PoseTargets:
    k = len(waist)
    return PoseTargets(times=np.arange(k) * 0.004, waist=np.asarray(waist, dtype=float),
                       waist_yaw=np.asarray(waist_yaw, dtype=float),
                       ankles=np.asarray(ankles, dtype=float),
                       foot_yaws=np.asarray(foot_yaws, dtype=float), soles=np.zeros((k, 2, 3)),
                       zmp=np.zeros((k, 2)), single_support=np.zeros(k, dtype=bool),
                       stance=np.zeros(k, dtype=int))


def _loop_joint_targets(kin, targets, base, waist_tilt=(0.0, 0.0)):
    """joint_targets as it was: one solve_leg per substep and leg."""
    k = targets.times.size
    q = np.tile(np.asarray(base, dtype=float), (k, 1))
    tilt = rot_y(waist_tilt[1]) @ rot_x(waist_tilt[0])
    exact = True
    for j in range(k):
        R_w = rot_z(targets.waist_yaw[j]) @ tilt
        for i, leg in enumerate(kin.legs):
            relative = R_w.T @ (targets.ankles[j, i] - targets.waist[j])
            foot = R_w.T @ rot_z(targets.foot_yaws[j, i])
            sol = solve_leg(leg, relative, foot_rotation=foot)
            q[j, leg.indices] = sol.q
            exact = exact and sol.reachable and not sol.clipped
    return q, exact


def _targets(rng, k, spread):
    stand = standing_pose(KIN)
    ankles = np.stack([leg_fk(leg, stand[leg.indices])[0] for leg in KIN.legs])
    yaw = rng.uniform(-np.pi, np.pi)
    waist = np.array([0.1, -0.2, 0.0]) + rng.normal(0.0, 0.01, (k, 3))
    turn = rot_z(yaw)
    feet = waist[:, None] + (ankles @ turn.T)[None] + rng.normal(0.0, spread, (k, 2, 3))
    return PoseTargets(times=np.arange(k) * 0.004, waist=waist,
                       waist_yaw=yaw + rng.normal(0.0, 0.05, k), ankles=feet,
                       foot_yaws=yaw + rng.normal(0.0, 0.1, (k, 2)), soles=feet,
                       zmp=np.zeros((k, 2)), single_support=np.zeros(k, dtype=bool),
                       stance=np.zeros(k, dtype=int))


def _assert_fk_reaches(q, targets, tilt=(0.0, 0.0), atol=1e-12):
    for j in range(targets.times.size):
        R_w = rot_z(targets.waist_yaw[j]) @ rot_y(tilt[1]) @ rot_x(tilt[0])
        for i, leg in enumerate(KIN.legs):
            ankle, R_foot = leg_fk(leg, q[j, leg.indices])
            np.testing.assert_allclose(targets.waist[j] + R_w @ ankle, targets.ankles[j, i],
                                       atol=atol)
            np.testing.assert_allclose(R_w @ R_foot, rot_z(targets.foot_yaws[j, i]), atol=atol)


def test_ik_of_the_standing_targets_is_the_standing_pose():
    stand = standing_pose(KIN)
    targets = PoseTargets(np.zeros(1), np.array([[0.0, 0.0, 0.48]]), np.zeros(1),
                          np.array([[[0.0, 0.0726, 0.09], [0.0, -0.0726, 0.09]]]),
                          np.zeros((1, 2)), np.zeros((1, 2, 3)), np.zeros((1, 2)),
                          np.array([False]), np.array([0]))
    q, exact = joint_targets(KIN, targets, stand)
    assert exact
    np.testing.assert_allclose(q[0], stand, atol=1e-12)
    tilted, exact = joint_targets(KIN, targets, stand, (0.05, -0.03))
    assert exact
    R_w = rot_y(-0.03) @ rot_x(0.05)  # the waist tilted, the feet where they were, flat
    for i, leg in enumerate(KIN.legs):
        ankle, R_foot = leg_fk(leg, tilted[0, leg.indices])
        np.testing.assert_allclose(targets.waist[0] + R_w @ ankle, targets.ankles[0, i],
                                   atol=1e-12)
        np.testing.assert_allclose(R_w @ R_foot, np.eye(3), atol=1e-12)


@pytest.mark.parametrize("substeps", [1, 6])
def test_forward_kinematics_of_the_solution_reaches_turned_and_moved_targets(substeps):
    rng = np.random.default_rng(11)
    base = standing_pose(KIN) + rng.normal(0.0, 0.2, KIN.n_joints)  # arms anywhere
    for _ in range(20):
        targets = _targets(rng, substeps, 0.005)
        tilt = tuple(rng.normal(0.0, 0.03, 2))
        q, exact = joint_targets(KIN, targets, base, tilt)
        assert exact and q.shape == (substeps, KIN.n_joints)
        _assert_fk_reaches(q, targets, tilt)
        legs = np.concatenate([leg.indices for leg in KIN.legs])
        others = np.setdiff1d(np.arange(KIN.n_joints), legs)
        np.testing.assert_array_equal(q[:, others], np.tile(base[others], (substeps, 1)))


@pytest.mark.parametrize("substeps", [1, 4])
def test_a_target_out_of_reach_is_reported_and_clipped_to_the_limits(substeps):
    stand = standing_pose(KIN)
    ankles = np.stack([leg_fk(leg, stand[leg.indices])[0] for leg in KIN.legs])
    feet = np.tile(ankles + [0.0, 0.0, 0.48], (substeps, 1, 1))
    feet[-1, 0, 2] -= 0.3  # the left foot of the last substep far below the straight leg
    targets = _pose_targets(np.tile([0.0, 0.0, 0.48], (substeps, 1)), np.zeros(substeps),
                            feet, np.zeros((substeps, 2)))
    q, exact = joint_targets(KIN, targets, stand)
    assert not exact
    for leg in KIN.legs:
        assert np.all(q[:, leg.indices] >= leg.lower) and np.all(q[:, leg.indices] <= leg.upper)
    left = KIN.legs[0]
    assert q[-1, left.indices][3] == pytest.approx(0.0, abs=1e-12)  # the knee straight
    ankle, _ = leg_fk(left, q[-1, left.indices])
    assert np.linalg.norm(targets.waist[-1] + ankle - feet[-1, 0]) > 0.1  # not reached
    _assert_fk_reaches(q[:-1], _pose_targets(targets.waist[:-1], targets.waist_yaw[:-1],
                                             feet[:-1], targets.foot_yaws[:-1]))


def test_a_target_beyond_a_joint_limit_is_reported_as_not_exact():
    stand = standing_pose(KIN)
    wide = np.array([[[0.0, 0.0726, 0.09], [0.0, -0.0726 - 0.25, 0.2]]])  # right hip roll
    targets = _pose_targets([[0.0, 0.0, 0.48]], [0.0], wide, np.zeros((1, 2)))
    q, exact = joint_targets(KIN, targets, stand)
    assert not exact
    right = KIN.legs[1]
    assert np.any(np.isclose(q[0, right.indices], right.lower)
                  | np.isclose(q[0, right.indices], right.upper))
    np.testing.assert_allclose(q[0, KIN.legs[0].indices], stand[KIN.legs[0].indices],
                               atol=1e-12)  # the left leg stands as it did


@pytest.mark.parametrize("substeps", [1, 5])
@pytest.mark.parametrize("spread", [0.01, 0.1])
def test_joint_targets_are_the_per_substep_solutions(spread, substeps):
    rng, base = np.random.default_rng(3), standing_pose(KIN)
    exact_seen = set()
    for _ in range(60):
        targets = _targets(rng, substeps, spread)
        tilt = tuple(rng.normal(0.0, 0.05, 2))
        q, exact = joint_targets(KIN, targets, base, tilt)
        q_loop, exact_loop = _loop_joint_targets(KIN, targets, base, tilt)
        assert q.tobytes() == q_loop.tobytes() and exact == exact_loop
        exact_seen.add(exact)
    assert (False in exact_seen) == (spread > 0.05)  # clipped or out of reach too


def test_roll_pitch_of_a_tilted_frame():
    roll, pitch = roll_pitch(rot_z(1.0) @ rot_y(-0.1) @ rot_x(0.2))
    assert roll == pytest.approx(0.2)
    assert pitch == pytest.approx(-0.1)


def test_roll_pitch_inverts_z_y_x_euler_angles_at_any_heading():
    assert roll_pitch(np.eye(3)) == (0.0, 0.0)
    rng = np.random.default_rng(5)
    for yaw, pitch, roll in rng.uniform([-np.pi, -1.5, -np.pi], [np.pi, 1.5, np.pi], (200, 3)):
        got = roll_pitch(rot_z(yaw) @ rot_y(pitch) @ rot_x(roll))
        np.testing.assert_allclose(got, (roll, pitch), atol=1e-12)
    assert roll_pitch(rot_y(np.pi / 2))[1] == pytest.approx(np.pi / 2)  # no NaN at the pole


def test_joint_targets_of_several_sets_are_each_sets_joint_targets():
    rng, base = np.random.default_rng(8), standing_pose(KIN)
    for sizes in ([1, 1], [3, 1, 2]):
        poses = [(_targets(rng, k, 0.05), tuple(rng.normal(0.0, 0.05, 2))) for k in sizes]
        for (q, exact), (targets, tilt) in zip(joint_targets_of(KIN, poses, base), poses,
                                               strict=True):
            q_one, exact_one = joint_targets(KIN, targets, base, tilt)
            assert q.tobytes() == q_one.tobytes() and exact == exact_one


def test_roll_pitch_is_read_from_the_heading_frame_bit_for_bit():
    """The last row of rot_z(-yaw) @ R is R's: the turned frame's angles, exactly."""
    rng = np.random.default_rng(6)
    for k in range(3000):
        tilt = rng.normal(0.0, 0.1 if k % 2 else 1e-9, 2)
        R = rot_z(rng.uniform(-4.0, 4.0)) @ rot_y(tilt[1]) @ rot_x(tilt[0] if k % 3 else 0.0)
        H = rot_z(-np.arctan2(R[1, 0], R[0, 0])) @ R
        expected = (float(np.arctan2(H[2, 1], H[2, 2])),
                    float(-np.arcsin(np.clip(H[2, 0], -1, 1))))
        assert np.array(roll_pitch(R)).tobytes() == np.array(expected).tobytes()
