"""Tests of the Bezier swing-foot reference (Sect. 4.2)."""

import numpy as np
import pytest

from walking.exceptions import ModelDefinitionError
from walking.planning.swing import swing_height, swing_trajectory

CASES = [
    ((0.0, 0.0), (0.2, 0.1), 0.05),
    ((0.1, -0.05, 0.03), (0.3, 0.05, 0.0), 0.04),
    ((0.1, -0.05, 0.0), (0.3, 0.05, 0.04), 0.04),
]


def _ground(point) -> float:
    return point[2] if len(point) == 3 else 0.0


@pytest.mark.parametrize(("start", "end", "height"), CASES)
def test_end_points_and_zero_velocity_at_lift_off_and_landing(start, end, height):
    h = 1e-5
    p = swing_trajectory(start, end, height, np.array([0.0, h, 1.0 - h, 1.0]))
    np.testing.assert_allclose(p[0], [*start[:2], _ground(start)], atol=1e-15)
    np.testing.assert_allclose(p[-1], [*end[:2], _ground(end)], atol=1e-15)
    np.testing.assert_allclose((p[1] - p[0]) / h, 0.0, atol=1e-3)
    np.testing.assert_allclose((p[3] - p[2]) / h, 0.0, atol=1e-3)


@pytest.mark.parametrize(("start", "end", "height"), CASES)
def test_peak_is_exactly_at_mid_phase(start, end, height):
    peak = max(_ground(start), _ground(end)) + height
    s = np.linspace(0.0, 1.0, 1001)
    z = swing_trajectory(start, end, height, s)[:, 2]
    assert z[500] == pytest.approx(peak, abs=1e-15)
    assert z.max() == z[500]
    assert np.all(np.diff(z[:501]) >= 0) and np.all(np.diff(z[500:]) <= 0)


@pytest.mark.parametrize(("start", "end", "height"), CASES)
def test_horizontal_progress_is_monotone(start, end, height):
    s = np.random.default_rng(5).random(300)
    s.sort()
    p = swing_trajectory(start, end, height, s)
    direction = np.subtract(end[:2], start[:2])
    progress = (p[:, :2] - start[:2]) @ direction / direction.dot(direction)
    assert np.all(np.diff(progress) >= 0)
    offset = p[:, :2] - start[:2]
    np.testing.assert_allclose(offset[:, 0] * direction[1] - offset[:, 1] * direction[0], 0.0,
                               atol=1e-15)


def test_phase_is_clipped_and_shapes():
    start, end = np.array([0.0, 0.0]), np.array([0.2, 0.0])
    p = swing_trajectory(start, end, 0.05, [-0.5, 1.5])
    assert p.shape == (2, 3)
    np.testing.assert_allclose(p, [[0.0, 0.0, 0.0], [0.2, 0.0, 0.0]])
    assert swing_trajectory(start, end, 0.05, 0.5).shape == (3,)


def test_bad_arguments_raise():
    with pytest.raises(ModelDefinitionError):
        swing_trajectory((0.0, 0.0), (0.1, 0.0), -0.01, [0.5])
    with pytest.raises(ModelDefinitionError):
        swing_trajectory((0.0,), (0.1, 0.0), 0.05, [0.5])


def test_the_default_profile_is_the_papers_symmetric_spline_bit_for_bit():
    from walking.planning.swing import smoothstep, swing_progress

    s = np.linspace(0.0, 1.0, 101)
    old_z = np.where(s <= 0.5, 0.0 + smoothstep(np.minimum(2.0 * s, 1.0)) * 0.04,
                     0.04 + smoothstep(np.maximum(2.0 * s - 1.0, 0.0)) * (0.0 - 0.04))
    np.testing.assert_array_equal(swing_height(s, 0.0, 0.0, 0.04), old_z)
    np.testing.assert_array_equal(swing_progress(s), smoothstep(s))


def test_a_shorter_travel_lifts_before_it_moves_and_lands_from_above():
    """rise 0.4, fall 0.4, travel over the first 0.75: the apex is held between 40 and
    60 % of the swing, the travel is done while the foot is still high, and the
    ends are at rest."""
    from walking.planning.swing import swing_progress

    s = np.linspace(0.0, 1.0, 2001)
    z = swing_height(s, 0.0, 0.0, 0.04, rise=0.4, fall=0.4)
    x = swing_progress(s, travel_end=0.75)
    np.testing.assert_allclose(z[(s >= 0.4) & (s <= 0.6)], 0.04)
    assert z.max() <= 0.04 + 1e-15 and z[0] == 0.0 and z[-1] == 0.0
    assert np.all(x[s >= 0.75] == 1.0) and x[0] == 0.0
    assert z[np.argmax(x >= 1.0)] > 0.6 * 0.04  # travelled while 24+ mm up
    dz, dx = np.gradient(z, s), np.gradient(x, s)
    assert abs(dz[0]) < 1e-3 and abs(dz[-1]) < 1e-3 and abs(dx[0]) < 1e-2  # max |dx| is 2
    pts = swing_trajectory(np.array([0.0, 0.0]), np.array([0.2, 0.0]), 0.04, s,
                           rise=0.4, fall=0.4, travel_end=0.75)
    np.testing.assert_allclose(pts[:, 0], 0.2 * x)
    np.testing.assert_allclose(pts[:, 2], z)
