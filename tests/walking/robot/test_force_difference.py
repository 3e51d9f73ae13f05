"""The foot force difference control (walking.robot.force_difference)."""

import numpy as np
import pytest

from walking.robot.force_difference import (
    ForceDifference,
    ForceDifferenceSettings,
    gain_for,
)

DT = 0.02


def test_a_foot_carrying_more_than_planned_is_raised_and_the_other_lowered():
    dfz = ForceDifference(ForceDifferenceSettings(gain_mpns=1e-4, leak_s=1e9))
    lift = dfz.update([0.5, 0.5], [200.0, 100.0], DT)  # left carries 50 N too much
    assert dfz.error == pytest.approx(100.0)
    assert lift[0] > 0 > lift[1]
    np.testing.assert_allclose(lift, [0.5e-4, -0.5e-4] * np.array([100 * DT, 100 * DT]),
                               rtol=1e-6)
    assert lift.sum() == pytest.approx(0.0)


def test_the_plans_shares_are_what_it_aims_for():
    dfz = ForceDifference(ForceDifferenceSettings(gain_mpns=1e-4))
    np.testing.assert_allclose(dfz.update([0.7, 0.3], [210.0, 90.0], DT), 0.0, atol=1e-15)


def test_single_support_only_leaks_and_the_offset_is_clipped():
    st = ForceDifferenceSettings(gain_mpns=1.0, leak_s=0.1, max_m=0.01)
    dfz = ForceDifference(st)
    dfz.update([0.5, 0.5], [300.0, 0.0 + 40.0], DT)
    assert dfz.dz == pytest.approx(0.01)  # clipped
    before = dfz.dz
    dfz.update([1.0, 0.0], [300.0, 0.0], DT)  # the right foot in the air
    assert dfz.error == 0.0
    assert dfz.dz == pytest.approx(before / (1 + DT / st.leak_s))


def test_the_gain_rule_halves_the_error_every_period():
    k = 53_000.0  # N/m, COMAN's (walking.sim.mujoco.statics)
    K = gain_for(k, DT)
    assert K * k * DT == pytest.approx(0.5)
    # a plant whose force difference answers the height difference with k
    dfz = ForceDifference(ForceDifferenceSettings(gain_mpns=K, leak_s=1e9))
    offset = 0.004  # the left foot's ground 4 mm higher than planned
    errors = []
    for _ in range(6):
        f_diff = k * (offset - dfz.dz)
        dfz.update([0.5, 0.5], [150 + f_diff / 2, 150 - f_diff / 2], DT)
        errors.append(dfz.error)
    np.testing.assert_allclose(np.array(errors[1:]) / np.array(errors[:-1]), 0.5, rtol=1e-9)
