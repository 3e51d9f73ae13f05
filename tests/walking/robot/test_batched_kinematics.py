"""The batched leg kinematics give bit for bit what the per-target functions give."""

import numpy as np
import pytest

from walking.robot.description import load_description
from walking.robot.kinematics import (
    kinematics,
    leg_fk,
    rotations,
    solve_leg,
    solve_legs,
    standing_pose,
)
from walking.robot.rotations import rot_x, rot_y, rot_z

KIN = kinematics(load_description())


def test_rotations_are_the_single_rotations_entry_for_entry():
    angles = np.random.default_rng(0).uniform(-4.0, 4.0, 500)
    for axis, single in enumerate((rot_x, rot_y, rot_z)):
        assert rotations(axis, angles).tobytes() == np.stack(
            [single(a) for a in angles]).tobytes()


@pytest.mark.parametrize("side", [0, 1])
def test_solve_legs_is_solve_leg_for_every_target(side):
    leg, rng = KIN.legs[side], np.random.default_rng(side)
    n = 1500  # near and beyond reach, some past the joint limits
    ankles = leg.hip + np.array([0.0, 0.0, -0.42]) + rng.normal(0.0, 0.08, (n, 3))
    feet = np.stack([rot_z(a) @ rot_y(b) @ rot_x(c)
                     for a, b, c in rng.uniform(-0.4, 0.4, (n, 3))])
    q, clipped, reachable = solve_legs(leg, ankles, feet)
    assert 0.1 < reachable.mean() < 0.9 and clipped.any()
    for k in range(n):
        sol = solve_leg(leg, ankles[k], foot_rotation=feet[k])
        assert sol.q.tobytes() == q[k].tobytes()
        assert (sol.clipped, sol.reachable) == (clipped[k], reachable[k])


def test_leg_fk_builds_the_rotations_of_rotations_py():
    """leg_fk's own rotation builders give rot_x/rot_y/rot_z's matrices."""
    rng = np.random.default_rng(4)
    for _ in range(200):
        q = standing_pose(KIN) + rng.normal(0.0, 0.3, KIN.n_joints)
        for leg in KIN.legs:
            q1, q2, q3, q4, q5, q6 = q[leg.indices] * leg.signs
            R_hip = rot_y(q1) @ rot_x(q2) @ rot_z(q3)
            R_shank = R_hip @ rot_y(q4)
            ankle = leg.hip + R_hip @ np.array([0.0, 0.0, -leg.thigh]) + R_shank @ np.array(
                [0.0, 0.0, -leg.shank])
            got_ankle, got_foot = leg_fk(leg, q[leg.indices])
            assert got_ankle.tobytes() == ankle.tobytes()
            assert got_foot.tobytes() == (R_shank @ rot_x(q5) @ rot_y(q6)).tobytes()


def _plain_leg_fk(g, q):
    q1, q2, q3, q4, q5, q6 = np.asarray(q, dtype=float) * g.signs
    R_hip = rot_y(q1) @ rot_x(q2) @ rot_z(q3)
    R_shank = R_hip @ rot_y(q4)
    ankle = g.hip + R_hip @ np.array([0.0, 0.0, -g.thigh]) + R_shank @ np.array(
        [0.0, 0.0, -g.shank])
    return ankle, R_shank @ rot_x(q5) @ rot_y(q6)


def _plain_measure(kin, mass_map, q, Rw, forces, torques, stance, planned_ankle, planned_yaw):
    """frames.measure as it was (a rotation built per use, numpy scalars)."""
    def yaw_of(R):
        return float(np.arctan2(R[1, 0], R[0, 0]))

    def cop(force, torque, height):
        fx, fy, fz = force
        tx, ty, _ = torque
        return np.array([-(ty + height * fx) / fz, (tx - height * fy) / fz, -height])

    ankles, feet, fts = np.zeros((2, 3)), np.zeros((2, 3, 3)), np.zeros((2, 3))
    for i, leg in enumerate(kin.legs):
        ankle, R_foot = _plain_leg_fk(leg, q[leg.indices])
        ankles[i], feet[i] = Rw @ ankle, Rw @ R_foot
        fts[i] = ankles[i] - feet[i][:, 2] * leg.ankle_to_ft
    yaw = planned_yaw - yaw_of(feet[stance])

    def point(x):
        return planned_ankle + (np.asarray(x, dtype=float) - ankles[stance]) @ rot_z(yaw).T

    waist = point(np.zeros(3))
    waist_rotation = rot_z(yaw) @ Rw
    waist_yaw = yaw_of(waist_rotation)
    plan_ankles, plan_feet = point(ankles), rot_z(yaw) @ feet
    foot_yaws = np.array([yaw_of(R) for R in plan_feet])
    hips = point(mass_map.geometry.hips @ Rw.T)
    legs = mass_map.leg_masses(plan_ankles, hips, foot_yaws)
    c, s = np.cos(waist_yaw), np.sin(waist_yaw)
    o = mass_map.torso_offset
    torso = waist[:2] + np.stack([c * o[0] - s * o[1], s * o[0] + c * o[1]], -1)
    total, weighted = 0.0, np.zeros(3)
    for f, t, p, R in zip(forces, torques, point(fts), plan_feet, strict=True):
        normal = -(R @ f)[2]
        if normal < kin.contact_threshold:
            continue
        weighted += normal * (p + R @ cop(f, t, kin.ft_height))
        total += normal
    zmp = weighted / total if total > 0 else np.full(3, np.nan)
    return waist, waist_rotation, waist_yaw, plan_ankles, foot_yaws, legs, torso, zmp


def test_measure_is_the_plain_computation():
    from walking.robot.frames import measure
    from walking.robot.mass_map import BodyGeometry, MassMap

    rng = np.random.default_rng(5)
    geometry = BodyGeometry(
        sole_offsets=np.array([[0.02, 0.0], [0.02, 0.0]]), ankle_height=0.08,
        waist_height=0.5, hips=np.array([[0.0, 0.07, -0.1], [0.0, -0.07, -0.1]]),
        leg_com_offsets=np.array([[0.03, 0.0], [0.03, 0.0]]),
        torso_com_offset=np.array([0.01, 0.0]), leg_masses=np.array([6.0, 6.0]),
        torso_mass=18.0)
    mass_map = MassMap.three_mass(geometry)
    for _ in range(300):
        q = standing_pose(KIN) + rng.normal(0.0, 0.2, KIN.n_joints)
        Rw = rot_z(rng.uniform(-3, 3)) @ rot_y(rng.normal(0, 0.1)) @ rot_x(rng.normal(0, 0.1))
        forces = rng.normal(0.0, 5.0, (2, 3)) - np.array([0.0, 0.0, 1.0]) * rng.uniform(
            -20.0, 300.0, (2, 1))
        torques = rng.normal(0.0, 3.0, (2, 3))
        stance, yaw = int(rng.integers(2)), rng.uniform(-3, 3)
        ankle = rng.normal(0.0, 1.0, 3)
        m = measure(KIN, mass_map, q, Rw, forces, torques, stance, ankle, yaw)
        plain = _plain_measure(KIN, mass_map, q, Rw, forces, torques, stance, ankle, yaw)
        got = (m.waist, m.waist_rotation, m.waist_yaw, m.ankles, m.foot_yaws,
               m.masses[[0, 2]], m.masses[1], np.r_[m.zmp, 0.0])
        for a, b in zip(got[:-1], plain[:-1], strict=True):
            assert np.asarray(a).tobytes() == np.asarray(b).tobytes()
        assert np.asarray(got[-1][:2]).tobytes() == plain[-1][:2].tobytes()
