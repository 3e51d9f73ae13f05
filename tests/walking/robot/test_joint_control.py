"""The planned motion's finite differences (walking.robot.joint_control)."""

import numpy as np
import pytest

from walking.robot.joint_control import PlannedMotion, rotation_vector
from walking.robot.rotations import quat_to_matrix, rot_x, rot_y, rot_z

DT = 0.02


@pytest.mark.parametrize("axis, rot", [((1, 0, 0), rot_x), ((0, 1, 0), rot_y),
                                       ((0, 0, 1), rot_z)])
@pytest.mark.parametrize("angle", [1e-12, 0.01, 0.7, 3.0])
def test_rotation_vector_is_axis_times_angle(axis, rot, angle):
    np.testing.assert_allclose(rotation_vector(rot(angle)), np.array(axis) * angle,
                               atol=1e-12)


def test_a_ramp_of_constant_velocity_and_one_of_constant_acceleration():
    motion = PlannedMotion(DT)
    n = 3
    v, a = np.array([0.1, -0.2, 0.3]), np.array([1.0, 0.0, -2.0])
    for k in range(6):
        t = k * DT
        q = v * t + 0.5 * a * t * t
        waist = np.array([0.25 * t, 0.0, 0.48])
        sample = motion.update(waist, rot_z(0.5 * t), q)
        if k == 0:  # no previous period: at rest
            np.testing.assert_array_equal(sample.qd, np.zeros(n))
            np.testing.assert_array_equal(sample.qdd, np.zeros(n))
            continue
        # the ramp's slope over the period is the velocity at its middle
        np.testing.assert_allclose(sample.qd, v + a * (t - DT / 2), atol=1e-12)
        np.testing.assert_allclose(sample.q, v * (t - DT / 2) + 0.5 * a * (t * t - t * DT)
                                   + 0.5 * a * DT * DT / 2, atol=1e-12)
        np.testing.assert_allclose(sample.base_velocity[:3], [0.25, 0.0, 0.0], atol=1e-12)
        np.testing.assert_allclose(sample.base_velocity[3:], [0.0, 0.0, 0.5], atol=1e-9)
        if k >= 2:
            np.testing.assert_allclose(sample.qdd, a, atol=1e-9)
            np.testing.assert_allclose(sample.base_acceleration, 0.0, atol=1e-9)
        np.testing.assert_allclose(quat_to_matrix(sample.waist_quat), rot_z(0.5 * t),
                                   atol=1e-12)


def test_rotation_vector_on_floats_rounds_as_on_numpys_scalars():
    rng = np.random.default_rng(10)
    for k in range(2000):
        R = quat_to_matrix(rng.normal(size=4)) if k % 2 else rot_z(rng.normal(0.0, 1e-6))
        cos = np.clip((np.trace(R) - 1.0) / 2.0, -1.0, 1.0)
        angle = float(np.arccos(cos))
        w = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
        expected = 0.5 * w if angle < 1e-9 else angle / (2.0 * np.sin(angle)) * w
        assert rotation_vector(R).tobytes() == expected.tobytes()
