"""Rotation matrices, quaternions and URDF roll-pitch-yaw (``walking.robot.rotations``)."""

import numpy as np
import pytest

from walking.robot.rotations import (
    matrix_to_quat,
    quat_to_matrix,
    rot_x,
    rot_y,
    rot_z,
    rpy_to_matrix,
)

ANGLES = np.linspace(-2 * np.pi, 2 * np.pi, 37)


def _random_quats(n: int, seed: int) -> np.ndarray:
    q = np.random.default_rng(seed).normal(size=(n, 4))
    return q / np.linalg.norm(q, axis=1, keepdims=True)


@pytest.mark.parametrize("rot", [rot_x, rot_y, rot_z])
def test_elementary_rotations_are_orthonormal_with_determinant_one(rot):
    for a in ANGLES:
        R = rot(a)
        np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-15)
        assert np.linalg.det(R) == pytest.approx(1.0, abs=1e-14)


@pytest.mark.parametrize(("rot", "axis"), [(rot_x, 0), (rot_y, 1), (rot_z, 2)])
def test_elementary_rotations_keep_their_axis_and_compose_by_adding_angles(rot, axis):
    e = np.eye(3)[axis]
    for a in ANGLES:
        np.testing.assert_allclose(rot(a) @ e, e, atol=1e-15)
        np.testing.assert_allclose(rot(a) @ rot(0.3), rot(a + 0.3), atol=1e-14)
        np.testing.assert_allclose(rot(-a), rot(a).T, atol=1e-15)


def test_quarter_turns_take_each_axis_to_the_next_right_handed():
    x, y, z = np.eye(3)
    np.testing.assert_allclose(rot_x(np.pi / 2) @ y, z, atol=1e-15)
    np.testing.assert_allclose(rot_y(np.pi / 2) @ z, x, atol=1e-15)
    np.testing.assert_allclose(rot_z(np.pi / 2) @ x, y, atol=1e-15)
    np.testing.assert_allclose(rot_z(np.pi / 2) @ y, -x, atol=1e-15)


def test_rotation_helpers_round_trip():
    rng = np.random.default_rng(1)
    for _ in range(50):
        R = rpy_to_matrix(rng.uniform(-np.pi, np.pi, 3))
        np.testing.assert_allclose(quat_to_matrix(matrix_to_quat(R)), R, atol=1e-12)


def test_matrix_to_quat_gives_back_the_quaternion_with_w_non_negative():
    for q in _random_quats(200, 2):
        got = matrix_to_quat(quat_to_matrix(q))
        assert got[0] >= 0
        assert np.linalg.norm(got) == pytest.approx(1.0, abs=1e-15)
        np.testing.assert_allclose(got, q * np.sign(q[0]), atol=1e-12)


@pytest.mark.parametrize("axis", [0, 1, 2])
def test_half_turns_take_the_branch_without_a_positive_trace(axis):
    R = (rot_x, rot_y, rot_z)[axis](np.pi)
    q = matrix_to_quat(R)
    np.testing.assert_allclose(np.abs(q), np.eye(4)[1 + axis], atol=1e-15)
    np.testing.assert_allclose(quat_to_matrix(q), R, atol=1e-15)
    near = R @ rot_x(1e-3) @ rot_y(2e-3) @ rot_z(3e-3)  # trace close to -1
    np.testing.assert_allclose(quat_to_matrix(matrix_to_quat(near)), near, atol=1e-12)


def test_known_quaternions():
    h = np.sqrt(0.5)
    np.testing.assert_allclose(quat_to_matrix([1.0, 0.0, 0.0, 0.0]), np.eye(3))
    np.testing.assert_allclose(quat_to_matrix([h, h, 0.0, 0.0]), rot_x(np.pi / 2), atol=1e-15)
    np.testing.assert_allclose(quat_to_matrix([h, 0.0, h, 0.0]), rot_y(np.pi / 2), atol=1e-15)
    np.testing.assert_allclose(quat_to_matrix([h, 0.0, 0.0, h]), rot_z(np.pi / 2), atol=1e-15)
    np.testing.assert_allclose(matrix_to_quat(rot_z(np.pi / 2)), [h, 0.0, 0.0, h], atol=1e-15)
    # quat_to_matrix normalizes its argument; q and -q are the same rotation.
    np.testing.assert_allclose(quat_to_matrix([0.0, 0.0, 0.0, 3.0]), rot_z(np.pi), atol=1e-15)
    q = _random_quats(1, 3)[0]
    np.testing.assert_allclose(quat_to_matrix(-q), quat_to_matrix(q), atol=1e-15)


def test_quaternion_product_is_matrix_product():
    def hamilton(a, b):
        w1, v1, w2, v2 = a[0], a[1:], b[0], b[1:]
        return np.r_[w1 * w2 - v1 @ v2, w1 * v2 + w2 * v1 + np.cross(v1, v2)]

    a, b = _random_quats(2, 4)
    np.testing.assert_allclose(quat_to_matrix(hamilton(a, b)),
                               quat_to_matrix(a) @ quat_to_matrix(b), atol=1e-14)


def test_rpy_is_extrinsic_xyz():
    r, p, y = 0.3, -0.2, 1.1
    np.testing.assert_allclose(rpy_to_matrix((r, p, y)), rot_z(y) @ rot_y(p) @ rot_x(r),
                               atol=1e-15)
    np.testing.assert_allclose(rpy_to_matrix(np.array([r, 0.0, 0.0])), rot_x(r), atol=1e-15)
    # The IMU mounting of COMAN's joints.csv: rpy (pi/2, 0, pi/2) makes x -> y, y -> z, z -> x.
    np.testing.assert_allclose(rpy_to_matrix((np.pi / 2, 0.0, np.pi / 2)),
                               [[0, 0, 1], [1, 0, 0], [0, 1, 0]], atol=1e-15)


def _numpy_matrix_to_quat(R):
    """matrix_to_quat as it was, on numpy's scalars."""
    t = np.trace(R)
    if t > 0:
        s = 2.0 * np.sqrt(1.0 + t)
        q = np.array([0.25 * s, (R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s,
                      (R[1, 0] - R[0, 1]) / s])
    else:
        i = int(np.argmax(np.diag(R)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * np.sqrt(1.0 + R[i, i] - R[j, j] - R[k, k])
        q = np.empty(4)
        q[0] = (R[k, j] - R[j, k]) / s
        q[1 + i] = 0.25 * s
        q[1 + j] = (R[j, i] + R[i, j]) / s
        q[1 + k] = (R[k, i] + R[i, k]) / s
    q /= np.linalg.norm(q)
    return q if q[0] >= 0 else -q


def test_the_conversions_on_floats_round_as_on_numpys_scalars():
    rng = np.random.default_rng(9)
    for k in range(2000):
        q = rng.normal(size=4)
        w, x, y, z = q / np.linalg.norm(q)
        expected = np.array([
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])
        R = quat_to_matrix(q)
        assert R.tobytes() == expected.tobytes()
        if k % 2:  # a half turn: the trace is negative
            R = R @ rot_x(np.pi + rng.normal(0.0, 1e-3))
        assert matrix_to_quat(R).tobytes() == _numpy_matrix_to_quat(R).tobytes()
