"""The fall diagnosis (walking.robot.failure)."""

import numpy as np
import pytest

from walking.robot.failure import FailureMonitor, lean_direction

DT, W = 0.02, 300.0
LOWER, UPPER = np.array([-0.07, -0.05]), np.array([0.13, 0.05])
BACK = np.array([-0.1, 0.02])  # leaning backward, a little to the left


def monitor():
    return FailureMonitor(LOWER, UPPER, W, 50.0, DT)


def test_a_fall_on_an_edge_under_the_left_foot():
    m = monitor()
    for k in range(100):
        t = k * DT
        tilt = 0.0 if t < 1.5 else 0.3 * (t - 1.5)
        on_edge = t > 1.2
        cop = np.array([[0.125 if on_edge else 0.03, 0.0], [np.nan, np.nan]])
        m.add(t, tilt, BACK, [W, 0.0], cop, [0.0, 0.0], np.zeros(23))
    d = m.diagnose(99 * DT)
    assert d["foot"] == "left" and d["direction"] == "backward"
    assert d["edge_contact"] and not d["slip"] and not d["torque_saturation"]
    assert 1.5 < d["onset_s"] < 2.1


def test_slip_and_saturation_and_both_feet():
    m = monitor()
    for k in range(50):
        torques = np.zeros(23)
        torques[3] = 49.5 if k == 40 else 10.0
        loads = [W, 0.0] if k % 20 < 10 else [0.0, W]  # stepping: left, right, ...
        m.add(k * DT, 0.0, BACK, loads, np.zeros((2, 2)), [0.1 if k == 45 else 0.0, 0.0], torques)
    d = m.diagnose(49 * DT)
    assert d["foot"] == "both" and d["slip"] and d["torque_saturation"]
    assert not d["edge_contact"]


def test_a_single_period_on_the_border_is_no_edge():
    m = monitor()
    for k in range(20):
        cop = np.array([[0.125 if k == 10 else 0.0, 0.0], [0.0, 0.0]])
        m.add(k * DT, 0.0, BACK, [W, 0.0], cop, [0.0, 0.0], np.zeros(23))
    assert not m.diagnose(19 * DT)["edge_contact"]


def test_sliding_speeds_given_as_functions_are_called_for_the_window_only():
    eager, lazy, calls = monitor(), monitor(), []

    def speeds(k):
        calls.append(k)
        return np.array([0.1 if k == 45 else 0.0, 0.0])

    for k in range(50):
        eager.add(k * DT, 0.0, BACK, [W, 0.0], np.zeros((2, 2)), speeds(k), np.zeros(23))
        lazy.add(k * DT, 0.0, BACK, [W, 0.0], np.zeros((2, 2)), lambda k=k: speeds(k), np.zeros(23))
    calls.clear()
    assert lazy.diagnose(49 * DT) == eager.diagnose(49 * DT)
    assert calls == list(range(24, 50))  # the half second before the fall


def test_the_direction_is_the_lean_at_the_onset():
    m = monitor()
    for k in range(60):
        t = k * DT
        tilt = 0.0 if t < 0.6 else 0.5 * (t - 0.6)
        # leaning forward while upright, then falling to the right
        lean = np.array([0.05, 0.0]) if t < 0.6 else np.array([0.02, -np.sin(tilt)])
        m.add(t, tilt, lean, [W, 0.0], np.zeros((2, 2)), [0.0, 0.0], np.zeros(23))
    assert m.diagnose(59 * DT)["direction"] == "right"


@pytest.mark.parametrize("lean, direction", [((0.1, 0.05), "forward"), ((-0.1, 0.05), "backward"),
                                             ((0.05, 0.1), "left"), ((0.05, -0.1), "right")])
def test_lean_direction(lean, direction):
    assert lean_direction(np.array(lean)) == direction
