"""The capture step: the swing foot lands outward by the DCM's predicted overshoot."""

import math

import numpy as np
import pytest

from walking.robot.capture_step import CaptureStep

DT, OMEGA = 0.02, 4.4
HALF_WIDTH = 0.05  # COMAN's sole
LEFT, RIGHT = 0, 1
LANDING = np.array([0.1, 0.0726])  # the left foot's planned sole centre
STANCE = np.array([0.0, -0.0726])  # the right stance foot's ZMP reference


def capture() -> CaptureStep:
    return CaptureStep(OMEGA, HALF_WIDTH, DT)


def still_com_with_dcm(xi: np.ndarray) -> np.ndarray:
    """A COM at rest, so that its DCM is the COM itself."""
    return np.asarray(xi, dtype=float)


def run(c: CaptureStep, coms, foot=LEFT, landing=LANDING, yaw=0.0, t_left=0.2,
        travel_left=0.1, step=3):
    """update() over successive COMs one period apart; the last shift."""
    shift = None
    for k, com in enumerate(coms):
        shift = c.update(step, foot, com, STANCE, landing, yaw, t_left - k * DT,
                         travel_left - k * DT)
    return shift


def test_the_dcm_is_the_com_plus_its_velocity_over_omega_from_the_last_two_periods():
    c = capture()
    v = np.array([0.1, 0.2])
    coms = [np.array([0.0, 0.0]) + v * DT * k for k in range(4)]
    run(c, coms)
    np.testing.assert_allclose(c.dcm(), coms[-1] + v / OMEGA, atol=1e-12)


def test_no_shift_on_the_first_period_or_while_the_dcm_lands_inside_the_sole_centre():
    c = capture()
    inside = STANCE + [0.1, 0.01]  # over the stance foot: it stays there
    np.testing.assert_array_equal(run(c, [inside]), 0.0)  # no velocity yet
    np.testing.assert_array_equal(run(c, [inside, inside, inside]), 0.0)
    assert c.overshoot < 0.0


def test_the_overshoot_is_predicted_to_the_touchdown_under_the_stance_zmp():
    c = capture()
    xi = np.array([0.1, 0.0])  # at rest 7.26 cm from the stance ZMP sideways
    t_left = 0.3
    run(c, [still_com_with_dcm(xi)] * 2, t_left=t_left + DT)
    predicted = STANCE[1] + (xi[1] - STANCE[1]) * math.exp(OMEGA * t_left)
    assert c.overshoot == pytest.approx(predicted - LANDING[1])


@pytest.mark.parametrize("foot, landing, xi_y, wanted_y", [
    (LEFT, LANDING, 0.0726 + 0.02, 0.02),      # 2 cm outward: followed
    (LEFT, LANDING, 0.0726 + 0.09, 0.05),      # no further than half the sole
    (RIGHT, -LANDING, -0.0726 - 0.03, -0.03),  # the right foot's outward is -y
    (RIGHT, -LANDING, 0.0, 0.0),               # inward: nothing
])
def test_the_wanted_shift_is_the_outward_overshoot_on_the_footprint(foot, landing, xi_y,
                                                                    wanted_y):
    c = capture()
    # at the touchdown (t_left 0) the prediction is the DCM itself; one period of
    # travel left: the shift reaches what is wanted
    xi = np.array([landing[0] + 0.3, xi_y])  # along the foot: ignored
    shift = run(c, [xi, xi], foot=foot, landing=landing, t_left=DT, travel_left=2 * DT)
    np.testing.assert_allclose(shift, [0.0, wanted_y], atol=1e-12)


def test_the_shift_closes_on_the_wanted_one_by_the_travel_end_then_holds():
    c = capture()
    xi = np.array([0.1, 0.0726 + 0.03])
    shifts = [run(c, [xi], t_left=0.0, travel_left=left)[1]
              for left in (0.12, 0.1, 0.08, 0.06, 0.04, 0.02)]
    assert shifts[0] == 0.0  # no velocity on the first period
    assert shifts[1] == pytest.approx(0.03 * DT / 0.1)  # the period's share of the travel
    assert np.all(np.diff(shifts[1:]) > 0) and shifts[-1] == pytest.approx(0.03)
    # the travel is over: a DCM back inside does not move the foot
    assert run(c, [np.zeros(2)], t_left=0.0, travel_left=-DT)[1] == pytest.approx(0.03)


def test_the_foot_frame_turns_with_the_heading():
    c = capture()
    # heading +90 degrees: the left foot's outward side is -x in the plan frame
    landing = np.array([0.0, 0.0])
    xi = np.array([-0.02, 0.3])
    shift = run(c, [xi, xi], landing=landing, yaw=math.pi / 2, t_left=DT, travel_left=2 * DT)
    np.testing.assert_allclose(shift, [-0.02, 0.0], atol=1e-12)


def test_landed_gives_a_shift_once_and_a_new_step_starts_from_zero():
    c = capture()
    xi = np.array([0.1, 0.0726 + 0.02])
    run(c, [xi, xi], t_left=DT, travel_left=2 * DT)
    foot, shift = c.landed()
    assert foot == LEFT and shift == pytest.approx([0.0, 0.02])
    assert c.landed() is None
    np.testing.assert_array_equal(run(c, [STANCE] * 2, step=4), 0.0)
    assert c.landed() is None  # a foot that did not move has nothing to land
