"""The humanoid's ground truth for the metrics (``harness.run.sensing``), on known
motions: each model's ZMP for the true motion (``ZmpComparison``), the torso recovered
from the whole-body COM, and the soles' corners on the ground."""

from types import SimpleNamespace

import numpy as np
import pytest

from harness.run.sensing import Sensing, SoleCorners, ZmpComparison
from walking.models import GRAVITY, ThreeMassModel

DT = 0.02
MODEL = ThreeMassModel(m_stance=6.0, m_torso=19.0, m_swing=6.0,
                       z_stance=0.28, z_torso=0.67, z_swing=0.28)
MASSES = MODEL.masses
COM_HEIGHT = 0.51


def comparisons(positions, coms, zmps, t0=1.0):
    """ZmpComparison.add over samples DT apart; its outputs (None for the first two)."""
    comparison = ZmpComparison(MODEL, COM_HEIGHT, DT)
    return [comparison.add(t0 + k * DT, x, c, z)
            for k, (x, c, z) in enumerate(zip(positions, coms, zmps, strict=True))]


def test_masses_at_rest_put_each_models_zmp_at_the_com_one_sample_late():
    x = np.array([[0.03, 0.07], [0.01, 0.0], [-0.05, -0.07]])  # left, torso, right
    com = MASSES @ x / MASSES.sum()
    zmps = [np.array([0.001 * k, 0.0]) for k in range(5)]
    out = comparisons([x] * 5, [com] * 5, zmps)
    assert out[:2] == [None, None]
    for k, result in enumerate(out[2:], start=2):
        assert result["time"] == pytest.approx(1.0 + (k - 1) * DT)  # the middle sample's
        np.testing.assert_allclose(result["zmp_measured"], zmps[k - 1])
        np.testing.assert_allclose(result["zmp_three_mass"], com, atol=1e-12)
        np.testing.assert_allclose(result["zmp_lipm"], com, atol=1e-12)


def test_a_constant_acceleration_moves_each_zmp_by_its_height_over_g():
    """x(t) = x0 + a t^2 / 2: the central difference is exact, and the ZMP of eq. (4)
    is sum m (x - z a / g) / M; the cart-table's c - z_c a_c / g."""
    x0 = np.array([[0.0, 0.07], [0.01, 0.0], [0.1, -0.07]])
    a = np.array([[2.0, 0.0], [0.5, -0.3], [-1.0, 0.4]])
    c0, ac = np.array([0.02, 0.01]), np.array([0.3, -0.2])
    times = DT * np.arange(4)
    positions = [x0 + 0.5 * a * t**2 for t in times]
    coms = [c0 + 0.5 * ac * t**2 for t in times]
    out = comparisons(positions, coms, [np.zeros(2)] * 4)
    for k in (2, 3):
        x1, c1 = positions[k - 1], coms[k - 1]
        three = (MASSES @ x1 - (MASSES * MODEL.heights) @ a / GRAVITY) / MASSES.sum()
        np.testing.assert_allclose(out[k]["zmp_three_mass"], three, rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(out[k]["zmp_lipm"], c1 - COM_HEIGHT * ac / GRAVITY,
                                   rtol=1e-9, atol=1e-12)


def fake_setup():
    """What Sensing and SoleCorners read of a HumanoidSetup."""
    return SimpleNamespace(
        geometry=SimpleNamespace(ankle_height=0.05,
                                 sole_offsets=np.array([[0.03, 0.0], [0.03, 0.0]])),
        summary={"leg_masses": [6.0, 7.0], "torso_mass": 18.0, "foot_length": 0.2,
                 "foot_width": 0.1},
        controller=SimpleNamespace(mass_names=("torso",)))


def test_the_torso_is_what_the_com_leaves_of_the_legs():
    sensing = Sensing(fake_setup(), ground_truth=False)
    legs = np.array([[0.1, 0.07, 0.3], [-0.1, -0.07, 0.25]])
    com = np.array([0.02, 0.0, 0.5])
    parts = sensing.true_parts(SimpleNamespace(true_leg_coms=legs, true_com=com))
    np.testing.assert_allclose(6.0 * legs[0] + 7.0 * legs[1] + 18.0 * parts["torso"],
                               31.0 * com)
    assert parts["com"] is com and parts["legs"] is legs


def test_sole_corners_turn_and_move_with_each_foot():
    corners = SoleCorners(fake_setup())
    quarter = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])  # +90 deg
    obs = SimpleNamespace(true_ft_rotations=np.stack([np.eye(3), quarter]),
                          true_sole_positions=np.array([[1.0, 0.1, 0.0], [0.0, -0.1, 0.0]]))
    got = corners(obs)
    assert got.shape == (2, 4, 2)
    # left foot straight: the sole's centre 3 cm ahead, 0.2 x 0.1 m around it
    np.testing.assert_allclose(got[0], [[1.13, 0.15], [0.93, 0.15], [0.93, 0.05],
                                        [1.13, 0.05]])
    # right foot turned left by 90 deg: its forward is +y
    np.testing.assert_allclose(got[1], [[-0.05, 0.03], [-0.05, -0.17], [0.05, -0.17],
                                        [0.05, 0.03]], atol=1e-12)


@pytest.mark.parametrize("seed", range(10))
def test_sole_corners_are_the_einsum_bit_for_bit(seed):
    rng = np.random.default_rng(seed)
    setup = fake_setup()
    corners = SoleCorners(setup)
    s = setup.summary
    local = (setup.geometry.sole_offsets[:, None, :] + 0.5 * np.array(
        [s["foot_length"], s["foot_width"]]) * np.array([[1, 1], [-1, 1], [-1, -1], [1, -1]]))
    for _ in range(50):
        R = rng.normal(size=(2, 3, 3))
        R[rng.random((2, 3, 3)) < 0.3] = -0.0  # signed zeros: einsum sums onto zero
        obs = SimpleNamespace(true_ft_rotations=R, true_sole_positions=rng.normal(size=(2, 3)))
        expected = (obs.true_sole_positions[:, None, :2]
                    + np.einsum("fij,fcj->fci", R[:, :2, :2], local))
        assert corners(obs).tobytes() == expected.tobytes()


def test_sliding_speed_is_that_of_the_sole_point_under_the_cop():
    from types import SimpleNamespace

    from harness.run.sensing import sliding_speeds

    height = 0.07
    obs = SimpleNamespace(true_ft_rotations=np.stack([np.eye(3)] * 2),
                          true_ft_positions=np.array([[0.0, 0.1, height], [0.0, -0.1, height]]),
                          true_sole_positions=np.array([[0.0, 0.1, 0.0], [0.0, -0.1, 0.0]]),
                          true_sole_velocities=np.array([[0.3, 0.4, 0.0], [0.0, 0.0, 0.0]]),
                          true_sole_angular_velocities=np.array([[0.0, 0.0, 0.0],
                                                                 [0.0, 0.0, 2.0]]))
    cops = np.array([[0.05, 0.0], [0.05, 0.0]])
    # the left foot slides at 0.5 m/s; the right one turns about z through its sole
    # frame, so its CoP 5 cm ahead moves sideways at 2 x 0.05 m/s
    np.testing.assert_allclose(sliding_speeds(obs, cops, height), [0.5, 0.1])
    # a foot rolling about its CoP does not slide there
    obs.true_sole_velocities = np.array([[0.0, 0.0, 0.0], [0.0, 0.02, 0.0]])
    obs.true_sole_angular_velocities = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, -0.4]])
    np.testing.assert_allclose(sliding_speeds(obs, cops, height), [0.0, 0.0], atol=1e-12)
