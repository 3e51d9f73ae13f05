"""The landing compliance's schedule, without a simulator (walking.robot.landing_compliance)."""

import numpy as np
import pytest

from walking.planning.gait import GaitPlan, side_index
from walking.robot.description import load_description
from walking.robot.kinematics import kinematics, standing_pose
from walking.robot.landing_compliance import LandingCompliance, LandingSettings, sole_slopes
from walking.robot.rotations import rot_x, rot_y
from walking.state_machine import WalkState

from .test_touchdown import straight_plan

DT, WEIGHT = 0.02, 300.0
SETTINGS = LandingSettings()


def flat_forces(plan: GaitPlan, t: float) -> np.ndarray:
    phase = plan.phase_at(t)
    forces = np.full(2, WEIGHT / 2)
    if phase.state is WalkState.SINGLE_SUPPORT:
        forces[side_index(phase.other.side)] = 0.0
    return forces


def run(plan, slopes=lambda t: np.zeros((2, 2)), edge=lambda t: np.zeros(2, bool),
        t_end=2.4):
    landing = LandingCompliance(plan, SETTINGS)
    rows, t = [], 0.0
    while t < t_end - 1e-9:
        rows.append((t, landing.update(t, DT, flat_forces(plan, t), slopes(t), edge(t))))
        t += DT
    return rows


def test_on_flat_ground_the_ankle_softens_for_the_landing_and_is_stiff_again():
    plan = straight_plan()
    rows = run(plan)
    single = [p for p in plan.phases if p.state is WalkState.SINGLE_SUPPORT]
    first = single[0]
    swing = side_index(first.other.side)
    for t, cmd in rows:
        np.testing.assert_array_equal(cmd.offsets, 0.0)  # level ground: nothing held
        assert not cmd.follow.any()  # the ankle alone (leg=False)
        np.testing.assert_array_equal(cmd.leg_scale, 1.0)
        s = (t - first.t_start) / first.duration
        if first.t_start <= t and s < SETTINGS.soften_at:
            assert cmd.ankle_scale[swing] == 1.0
        if SETTINGS.soften_at <= s < 1.0:  # late in the swing: soft
            assert cmd.ankle_scale[swing] == pytest.approx(SETTINGS.soft_scale)
    # the landing is captured once, hold_s after the touchdown, and the ankle is
    # back to nominal stiffness within stiffen_s
    landed = first.t_start + first.duration
    settled = [t for t, cmd in rows if cmd.settled[swing]]
    assert settled and settled[0] == pytest.approx(landed + SETTINGS.hold_s, abs=DT + 1e-9)
    back = next(t for t, cmd in rows if t > settled[0] and cmd.ankle_scale[swing] == 1.0)
    assert back - settled[0] <= SETTINGS.stiffen_s + 1e-9
    assert all(cmd.ankle_scale[1 - swing] == 1.0 for t, cmd in rows if t < first.t_start
               + first.duration)  # the stance foot stays stiff


def test_the_slope_a_foot_settles_on_is_held_through_its_stance_and_released_in_the_air():
    plan = straight_plan()
    first = next(p for p in plan.phases if p.state is WalkState.SINGLE_SUPPORT)
    foot = side_index(first.other.side)
    landed = first.t_start + first.duration
    slope = np.array([0.02, -0.12])

    def slopes(t):
        out = np.zeros((2, 2))
        if t >= landed:
            out[foot] = slope
        return out

    rows = run(plan, slopes)
    held = [cmd.offsets[foot] for t, cmd in rows if landed + SETTINGS.hold_s < t < landed + 0.3]
    np.testing.assert_allclose(held, np.tile(slope, (len(held), 1)))
    lift = next(p.t_start for p in plan.phases if p.state is WalkState.SINGLE_SUPPORT
                and side_index(p.other.side) == foot and p.t_start > landed)
    late = [cmd.offsets[foot] for t, cmd in rows if lift + 0.1 < t < lift + 0.12]
    assert np.all(np.abs(late) < 0.2 * np.abs(slope).max())


def test_a_foot_on_an_edge_stays_soft_up_to_max_hold():
    plan = straight_plan()
    first = next(p for p in plan.phases if p.state is WalkState.SINGLE_SUPPORT)
    foot = side_index(first.other.side)
    landed = first.t_start + first.duration
    rows = run(plan, edge=lambda t: np.array([True, True]))
    settled = [t for t, cmd in rows if cmd.settled[foot]]
    assert settled[0] == pytest.approx(landed + SETTINGS.max_hold_s, abs=DT + 1e-9)


def test_sole_slopes_from_the_joints_and_the_waist():
    kin = kinematics(load_description())
    q = standing_pose(kin)
    np.testing.assert_allclose(sole_slopes(kin, q, np.eye(3)), 0.0, atol=1e-12)
    # a waist pitched forward turns both soles with it
    np.testing.assert_allclose(sole_slopes(kin, q, rot_y(0.1)), [[0.0, 0.1], [0.0, 0.1]],
                               atol=1e-12)
    np.testing.assert_allclose(sole_slopes(kin, q, rot_x(-0.05))[:, 0], -0.05, atol=1e-12)


def test_a_swing_waits_while_its_stance_foot_is_in_its_hold_up_to_max_lift_wait():
    plan = straight_plan()
    single = [p for p in plan.phases if p.state is WalkState.SINGLE_SUPPORT]
    second = single[1]  # its stance foot landed at the end of the first swing
    landing = LandingCompliance(plan, LandingSettings(hold_s=0.4, max_lift_wait_s=0.06))
    t, asked = 0.0, []
    while t < second.t_start + 0.2:
        landing.update(t, DT, flat_forces(plan, t), np.zeros((2, 2)))
        t += DT
        asked.append((t, landing.lift_wait(t, DT)))
    waits = [(t - second.t_start, d) for t, d in asked if d is not None]
    # held 0.4 s after its touchdown, the stance foot is in its hold at the lift-off:
    # the swing waits 1, 2, 3 periods (0.06 s), then goes, and does not wait again
    assert [d for _, d in waits] == pytest.approx([0.02, 0.04, 0.06])
    assert [s for s, _ in waits] == pytest.approx([0.0, 0.02, 0.04])
    short = LandingCompliance(plan, LandingSettings(max_lift_wait_s=0.06))  # hold 0.08 s
    t = 0.0
    while t < second.t_start - 1e-9:
        short.update(t, DT, flat_forces(plan, t), np.zeros((2, 2)))
        t += DT
    assert short.lift_wait(t, DT) is None  # its hold is over by the lift-off
