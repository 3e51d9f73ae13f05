"""The three-mass model with its legs bound to the feet: eq. (4) split into the torso's
part and the legs' known part, checked on random motions by finite differences."""

import numpy as np
import pytest

from walking.models import GRAVITY, BoundThreeMass, LegBinding, zmp_of_masses
from walking.models.bound_legs import second_difference
from walking.planar import rotate

DT = 0.001
COMAN = LegBinding(
    leg_masses=np.array([6.42, 6.42]), leg_heights=np.array([0.276, 0.276]),
    torso_mass=18.62, torso_height=0.670,
    leg_com_offsets=np.array([[0.0345, 0.0011], [0.0345, -0.0011]]),
    hips=np.array([[0.0, 0.0726], [0.0, -0.0726]]), torso_offset=np.array([0.009, -0.0002]),
    sole_offsets=np.array([[0.03, 0.0], [0.03, 0.0]]))


def smooth_random(rng, n: int, shape: tuple, scale: float) -> np.ndarray:
    """A smooth random signal (n, *shape): a sum of a few random sines."""
    t = DT * np.arange(n)[:, None]
    out = np.zeros((n, int(np.prod(shape))))
    for _ in range(4):
        f = rng.uniform(0.2, 2.0, out.shape[1])
        out += rng.uniform(-scale, scale, out.shape[1]) * np.sin(2 * np.pi * f * t
                                                                 + rng.uniform(0, 6.3))
    return out.reshape(n, *shape)


@pytest.mark.parametrize("seed", range(5))
def test_torso_part_plus_legs_offset_is_eq4_on_random_motions(seed):
    rng = np.random.default_rng(seed)
    model = BoundThreeMass(COMAN)
    n = 2000
    torso = smooth_random(rng, n, (2,), 0.2)
    soles = smooth_random(rng, n, (2, 2), 0.3) + [[0.0, 0.1], [0.0, -0.1]]
    yaws = smooth_random(rng, n, (2,), 0.5)
    waist_yaw = smooth_random(rng, n, (), 0.5)
    known = model.known_legs(soles, yaws, waist_yaw)
    legs = model.legs(torso, known)
    # each leg's mass is midway between its ankle and its hip, plus its COM offset
    waist = torso - rotate(waist_yaw, COMAN.torso_offset)
    hips = waist[:, None] + rotate(waist_yaw[:, None], COMAN.hips)
    ankles = soles - rotate(yaws, COMAN.sole_offsets)
    np.testing.assert_allclose(legs, 0.5 * (ankles + hips) + rotate(yaws, COMAN.leg_com_offsets),
                               atol=1e-12)
    a, b = model.zmp_row
    ours = (a * torso[1:-1] - b * second_difference(torso, DT)
            + model.zmp_offset(known[1:-1], second_difference(known, DT)))
    positions = np.stack([legs[:, 0], torso, legs[:, 1]], axis=1)  # (n, 3, 2)
    accelerations = second_difference(positions, DT)
    eq4 = zmp_of_masses(model.masses, positions[1:-1], accelerations, model.heights)
    np.testing.assert_allclose(ours, eq4, atol=1e-9)


def test_second_differences_give_the_acceleration():
    t = DT * np.arange(1000)
    x = np.sin(3 * t) + 0.2 * t**3
    np.testing.assert_allclose(second_difference(x, DT), -9 * np.sin(3 * t[1:-1])
                               + 1.2 * t[1:-1], atol=1e-5)


def test_a_foot_moved_moves_the_zmp_by_its_leg_gain():
    model = BoundThreeMass(COMAN)
    k, k_acc = model.foot_gain(0)
    M = COMAN.total_mass
    assert k == pytest.approx(0.5 * 6.42 / M)
    assert k_acc == pytest.approx(k * 0.276 / GRAVITY)
    soles = np.zeros((3, 2, 2))
    moved = soles.copy()
    moved[:, 0, 0] = [0.0, 0.01, 0.04]  # 1 cm, then 4 cm: an acceleration of 2e4 * 0.02
    base = model.zmp_offset(*_known(model, soles))
    new = model.zmp_offset(*_known(model, moved))
    assert new[0, 0] - base[0, 0] == pytest.approx(k * 0.01 - k_acc * 0.02 / DT**2)


def _known(model, soles):
    known = model.known_legs(soles, np.zeros(soles.shape[:2]), np.zeros(len(soles)))
    return known[1:-1], second_difference(known, DT)


def test_a_light_leg_model_tends_to_the_lipm():
    light = LegBinding(np.array([1e-6, 1e-6]), np.array([0.3, 0.3]), 30.0, 0.5)
    a, b = BoundThreeMass(light).zmp_row
    assert a == pytest.approx(1.0) and b == pytest.approx(0.5 / GRAVITY)
    with pytest.raises(ValueError):
        LegBinding(np.array([6.0]), np.array([0.3]), 30.0, 0.5)


def test_the_legs_known_zmp_part_sums_as_einsum_does():
    """zmp_offset's explicit sums give np.einsum's bits (signed zeros included)."""
    model = BoundThreeMass(COMAN)
    b = COMAN
    w = b.leg_masses / b.total_mass
    rng = np.random.default_rng(7)
    for n in (1, 2, 5, 81, 300):
        for _ in range(50):
            scale = rng.choice([1.0, 0.0, -0.0, 1e-300], size=(n + 2, 2, 2))
            e = rng.normal(size=(n + 2, 2, 2)) * scale
            known, acc = e[1:-1], second_difference(e, 0.02)
            expected = (np.einsum("l,nlp->np", w, known)
                        - np.einsum("l,nlp->np", w * b.leg_heights / b.g, acc))
            assert model.zmp_offset(known, acc).tobytes() == expected.tobytes()
