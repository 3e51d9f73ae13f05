"""The DCM feedback: its shift on known errors, and the LIPM error law it is built on."""

import numpy as np
import pytest

from walking.robot.balance import DcmFeedback

OMEGA, DT = 4.4, 0.02


def test_no_error_no_shift_and_nothing_before_two_periods():
    fb = DcmFeedback(OMEGA, 1.0, DT)
    np.testing.assert_array_equal(fb.update([0.3, 0.1], [0.31, 0.1]), 0.0)  # nothing yet
    np.testing.assert_array_equal(fb.update([0.5, 0.0], [0.32, 0.1]), 0.0)  # one error
    commanded = [0.32, 0.1]
    for k in range(5):  # from now on the waist is where it was commanded
        nxt = [0.33 + 0.01 * k, 0.1]
        shift = fb.update(commanded, nxt)
        commanded = nxt
    np.testing.assert_allclose(shift, 0.0, atol=1e-12)


@pytest.mark.parametrize("gain", [0.5, 1.0, 2.0])
def test_constant_and_growing_errors_shift_the_zmp_by_the_dcm_error(gain):
    fb = DcmFeedback(OMEGA, gain, DT)
    commanded = np.array([0.2, -0.05])
    fb.update(commanded, commanded)
    fb.update(commanded + [0.01, -0.02], commanded)  # a constant offset from now on
    np.testing.assert_allclose(fb.update(commanded + [0.01, -0.02], commanded),
                               gain * np.array([0.01, -0.02]))
    # an error growing by 1 mm a period: xi's error adds its rate over omega
    fb.update(commanded + [0.011, -0.02], commanded)
    np.testing.assert_allclose(fb.shift, gain * np.array([0.011 + 0.001 / DT / OMEGA, -0.02]))


def test_gain_one_stops_a_lipm_dcm_error_from_diverging_and_more_makes_it_converge():
    """On the LIPM (xi_dot = omega (xi - zmp)) with the ZMP at the reference plus the
    shift, a DCM error stays put at gain 1, decays above it and grows without it."""
    def final_error(gain: float) -> float:
        fb = DcmFeedback(OMEGA, gain, DT)
        c, v = 0.01, 0.0  # the COM's error from a commanded motion at rest
        dt = 1e-3
        shift = 0.0
        for k in range(1000):  # 1 s
            if k % 20 == 0:
                shift = fb.update([c, 0.0], [0.0, 0.0])[0]
            a = OMEGA**2 * (c - shift)
            c, v = c + dt * v + 0.5 * dt * dt * a, v + dt * a
        return c + v / OMEGA

    assert abs(final_error(0.0)) > 0.5  # e^(omega t): ~81 times 1 cm
    assert 0.005 < abs(final_error(1.0)) < 0.03
    assert abs(final_error(2.0)) < 0.005
