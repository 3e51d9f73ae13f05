"""Tests of the gait plan: phases in time and the ZMP, hip, feet and leg references."""

import numpy as np
import pytest

from walking.exceptions import ModelDefinitionError
from walking.planning.footsteps import (
    Footstep,
    Side,
    plan_footsteps_from_commands,
    plan_straight_footsteps,
)
from walking.planning.gait import FootGeometry, GaitPlan
from walking.planning.support import convex_hull, distance_outside, foot_corners
from walking.state_machine import PhaseTimings, WalkState

TIMINGS = PhaseTimings(initialize_s=0.4, single_support_s=0.6, double_support_s=0.4)
FOOT = FootGeometry()
T_START = 0.2
S = WalkState


def _plan(yaw=0.0, n_steps=3, step_length=0.2):
    footsteps = plan_straight_footsteps(n_steps, step_length, 0.1, yaw=yaw)
    return footsteps, GaitPlan(footsteps, TIMINGS, FOOT, 0.9375, t_start=T_START)


def _inside(phase, fraction):
    return phase.t_start + fraction * phase.duration


def test_phases_alternate_with_the_right_durations():
    footsteps, plan = _plan()
    n = plan.n_steps
    assert n == len(footsteps) - 2 == 4  # three steps and the closing step
    states = [p.state for p in plan.phases]
    assert states == [S.IDLE, S.INITIALIZE] + [S.SINGLE_SUPPORT, S.DOUBLE_SUPPORT] * n + [S.IDLE]
    durations = {S.INITIALIZE: 0.4, S.SINGLE_SUPPORT: 0.6, S.DOUBLE_SUPPORT: 0.4}
    for phase, following in zip(plan.phases[1:-1], plan.phases[2:], strict=True):
        assert phase.duration == pytest.approx(durations[phase.state])
        assert following.t_start == pytest.approx(phase.t_start + phase.duration)
    assert plan.phases[0].t_start == 0.0 and plan.phases[1].t_start == pytest.approx(T_START)
    assert plan.end_time == pytest.approx(T_START + 0.4 + n * 1.0)
    assert plan.phases[-1].duration == np.inf
    singles = [p for p in plan.phases if p.state is S.SINGLE_SUPPORT]
    assert [p.step for p in singles] == list(range(n))
    assert [p.stance.side for p in singles] == [Side.LEFT, Side.RIGHT] * (n // 2)
    for k, p in enumerate(singles):  # stance: first support foot, then the one that landed
        assert p.stance == (footsteps[0] if k == 0 else footsteps[k + 1])
        assert p.landing == footsteps[k + 2]
    for t, phase in ((0.1, S.IDLE), (0.3, S.INITIALIZE), (0.7, S.SINGLE_SUPPORT),
                     (1.3, S.DOUBLE_SUPPORT), (plan.end_time + 1.0, S.IDLE)):
        assert plan.phase_at(t).state is phase
        assert plan.sample(np.array([t])).state[0] == phase


def test_zmp_reference_follows_eq2():
    footsteps, plan = _plan()
    fractions = np.linspace(0.0, 0.999, 9)
    for phase in plan.phases[:-1]:
        zmp = plan.sample(_inside(phase, fractions)).zmp
        if phase.state is S.SINGLE_SUPPORT:  # at the stance foot centre
            np.testing.assert_allclose(zmp, np.broadcast_to(phase.stance.position, zmp.shape),
                                       atol=1e-15)
            continue
        if phase.state is S.IDLE:  # standing between the initial feet
            start = end = 0.5 * (footsteps[0].position + footsteps[1].position)
        elif phase.state is S.INITIALIZE:
            start = 0.5 * (footsteps[0].position + footsteps[1].position)
            end = footsteps[0].position
        else:  # double support: to the next support foot, or between the feet at the end
            last = phase is plan.phases[-2]
            start = phase.stance.position
            landing = footsteps[phase.step + 2].position
            end = 0.5 * (start + landing) if last else landing
        expected = start + fractions[:, None] * (end - start)
        np.testing.assert_allclose(zmp, expected, atol=1e-12)
    final = plan.sample(np.array([plan.end_time + 2.0])).zmp[0]
    np.testing.assert_allclose(final, 0.5 * (footsteps[-1].position + footsteps[-2].position))


def test_hip_reference_is_continuous_and_ends_between_the_feet():
    footsteps, plan = _plan()
    eps = 1e-7
    for phase in plan.phases[1:]:
        t = phase.t_start
        before, after = plan.sample(np.array([t - eps, t + eps])).hip
        np.testing.assert_allclose(after, before, atol=1e-5)
    # inside the phases too: no jumps between fine samples
    times = np.arange(0.0, plan.end_time + 0.5, 1e-3)
    hip = plan.sample(times).hip
    assert np.max(np.linalg.norm(np.diff(hip, axis=0), axis=1)) < 2e-3
    np.testing.assert_allclose(hip[0], 0.5 * (footsteps[0].position + footsteps[1].position))
    np.testing.assert_allclose(hip[-1], 0.5 * (footsteps[-1].position + footsteps[-2].position),
                               atol=1e-12)
    for phase in plan.phases:
        if phase.state is S.SINGLE_SUPPORT:  # lift-off: the hip between stance and swing foot
            np.testing.assert_allclose(
                plan.sample(np.array([phase.t_start])).hip[0],
                0.5 * (phase.stance.position + phase.other.position), atol=1e-12)


def _box_corners(lower, upper):
    return [lower, upper, np.array([lower[0], upper[1]]), np.array([upper[0], lower[1]])]


YAWS = [0.0, 0.3, np.pi / 2]


@pytest.mark.parametrize("yaw", YAWS)
def test_zmp_box_holds_the_reference_and_lies_inside_the_support_polygon(yaw):
    _, plan = _plan(yaw=yaw)
    times = np.arange(0.0, plan.end_time + 0.5, 0.01)
    sample = plan.sample(times)
    assert np.all(sample.zmp_lower <= sample.zmp + 1e-12)
    assert np.all(sample.zmp <= sample.zmp_upper + 1e-12)
    assert np.all(sample.zmp_lower < sample.zmp_upper)
    for k, t in enumerate(times):
        polygon = plan.support_polygon(t)
        assert distance_outside(sample.zmp[k], polygon) == 0.0
        for corner in _box_corners(sample.zmp_lower[k], sample.zmp_upper[k]):
            assert distance_outside(corner, polygon) == 0.0, (t, sample.state[k])


def test_support_polygon_is_one_foot_in_single_support_and_two_otherwise():
    _, plan = _plan()
    for phase in plan.phases[1:-1]:
        polygon = plan.support_polygon(_inside(phase, 0.5))
        x, y = polygon[:, 0], polygon[:, 1]
        area = 0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)
        if phase.state is S.SINGLE_SUPPORT:
            assert area == pytest.approx(FOOT.length * FOOT.width)
            assert distance_outside(phase.other.position, polygon) > 0.1
        else:
            assert area > 2 * FOOT.length * FOOT.width
            assert distance_outside(phase.other.position, polygon) == 0.0


def test_reach_polygon_joins_the_feet_and_the_next_single_supports_landing():
    _, plan = _plan(yaw=0.3, n_steps=5)
    for phase in plan.phases:
        for t in (phase.t_start, _inside(phase, 0.5) if np.isfinite(phase.duration)
                  else phase.t_start + 1.0):
            later = [p for p in plan.phases if p.t_start > phase.t_start
                     and p.state is S.SINGLE_SUPPORT][:1]
            expected = {phase.stance, phase.other, phase.landing, *(p.landing for p in later)}
            corners = np.vstack([foot_corners(f, FOOT.length, FOOT.width) for f in expected])
            assert plan.reach_polygon(t).tobytes() == convex_hull(corners).tobytes()


def test_leg_masses_are_midpoints_of_feet_and_hip():
    _, plan = _plan()
    times = np.arange(0.0, plan.end_time + 0.5, 0.013)
    sample = plan.sample(times)
    np.testing.assert_allclose(sample.leg_masses,
                               0.5 * (sample.feet[:, :, :2] + sample.hip[:, None, :]),
                               atol=1e-15)
    for k, t in enumerate(times):
        phase = plan.phase_at(t)
        stance = 0 if phase.stance.side is Side.LEFT else 1
        assert sample.stance_side[k] == stance
        np.testing.assert_allclose(sample.leg_masses[k, stance],
                                   0.5 * (phase.stance.position + sample.hip[k]), atol=1e-15)


def test_swing_foot_lifts_off_and_lands_at_the_planned_footholds():
    _, plan = _plan()
    for phase in plan.phases:
        if phase.state is not S.SINGLE_SUPPORT:
            continue
        swing = 1 if phase.stance.side is Side.LEFT else 0
        t0, t1 = phase.t_start, phase.t_start + phase.duration
        feet = plan.sample(np.array([t0, t0 + 0.5 * phase.duration, t1 - 1e-9, t1 + 0.01])).feet
        np.testing.assert_allclose(feet[0, swing], [*phase.other.position, 0.0], atol=1e-12)
        assert feet[1, swing, 2] == pytest.approx(FOOT.swing_height)
        np.testing.assert_allclose(feet[2, swing], [*phase.landing.position, 0.0], atol=1e-8)
        np.testing.assert_allclose(feet[3, swing], [*phase.landing.position, 0.0], atol=1e-15)
        for f in feet:  # the stance foot does not move
            np.testing.assert_allclose(f[1 - swing], [*phase.stance.position, 0.0], atol=1e-15)


def test_polygons_are_kept_per_phase_and_laid_out_again_after_a_replan(monkeypatch):
    import walking.planning.gait as gait

    footsteps, plan = _plan(n_steps=6)
    times = np.arange(0.0, plan.end_time + 0.5, 0.02)
    hulls = []
    hull = gait.convex_hull
    monkeypatch.setattr(gait, "convex_hull", lambda corners: hulls.append(1) or hull(corners))

    def fresh(steps, t):  # a new plan of the same footsteps: nothing kept
        new = GaitPlan(steps, TIMINGS, FOOT, 0.9375, t_start=T_START)
        return new.support_polygon(t), new.reach_polygon(t)

    for t in times:
        want = fresh(footsteps, t)
        hulls.clear()
        got = plan.support_polygon(t), plan.reach_polygon(t)
        assert [g.tobytes() for g in got] == [w.tobytes() for w in want]
    hulls.clear()
    assert [plan.support_polygon(t) is plan.support_polygon(t) for t in times[:3]] == [True] * 3
    assert not hulls  # kept: no hull computed again
    with pytest.raises(ValueError):
        plan.support_polygon(1.0)[0, 0] = 0.0  # read-only, as it is shared
    # a replan from footstep 4 moves the later landings: the polygons follow it
    turned = plan_straight_footsteps(6, 0.2, 0.1, yaw=0.4)
    steps = footsteps[:4] + turned[4:]
    plan.replace_footsteps(4, turned[4:])
    for t in times:
        want = fresh(steps, t)
        assert [g.tobytes() for g in (plan.support_polygon(t), plan.reach_polygon(t))] == [
            w.tobytes() for w in want]


def test_replacing_footsteps_keeps_the_phases_before_them():
    timings, foot = PhaseTimings(1.0, 0.6, 0.4), FootGeometry(0.2, 0.1, 0.9, 0.05)
    plan = GaitPlan(plan_straight_footsteps(6, 0.1, 0.1), timings, foot, 0.8, t_start=0.5)
    before = list(plan.phases)
    longer = plan_straight_footsteps(9, 0.1, 0.1)
    plan.replace_footsteps(5, longer[5:])
    assert plan.n_steps == 10 and plan.end_time > before[-1].t_start  # 9 + closing step

    def key(p):
        return (p.state, p.t_start, p.step, p.stance, p.other, p.landing)

    kept = [key(p) for p in before if p.step < 3]  # steps whose landings stayed (index <= 4)
    assert [key(p) for p in plan.phases[:len(kept)]] == kept
    with pytest.raises(ModelDefinitionError):
        plan.replace_footsteps(1, longer[1:])


def test_samples_on_the_control_grid_equal_computed_ones():
    timings, foot = PhaseTimings(1.0, 0.6, 0.4), FootGeometry(0.2, 0.1, 0.9, 0.05)
    cached = GaitPlan(plan_straight_footsteps(6, 0.1, 0.1), timings, foot, 0.8, t_start=0.5)
    cached.cache_on_grid(0.02)
    plain = GaitPlan(plan_straight_footsteps(6, 0.1, 0.1), timings, foot, 0.8, t_start=0.5)
    for start in (0.0, 1.3, 4.02, 11.0):  # on the grid, growing the cache past the end
        times = start + 0.02 * np.arange(81)
        a, b = cached.sample(times), plain.sample(times)
        for name in a.__dataclass_fields__:
            assert np.allclose(getattr(a, name), getattr(b, name), atol=1e-12), name
    off = cached.sample(np.array([1.301]))  # off the grid: computed
    assert np.allclose(off.hip, plain.sample(np.array([1.301])).hip)
    cached.replace_footsteps(4, plan_straight_footsteps(8, 0.1, 0.1)[4:])  # the cache resets
    times = 0.02 * np.arange(900)
    longer = GaitPlan(plan_straight_footsteps(8, 0.1, 0.1), timings, foot, 0.8, t_start=0.5)
    assert np.allclose(cached.sample(times).feet, longer.sample(times).feet)


def test_foot_yaws_hold_the_stance_and_turn_the_swing_foot():
    left = Footstep(0.03, 0.0726, 0.0, Side.LEFT)
    right = Footstep(0.03, -0.0726, 0.0, Side.RIGHT)
    steps = plan_footsteps_from_commands(left, right, np.array([[0.05, 0.0, 0.1]] * 3), 0.0726)
    plan = GaitPlan(steps, PhaseTimings(0.4, 0.24, 0.16), FootGeometry(0.2, 0.1, 0.9, 0.04),
                    0.509, t_start=0.2)
    single = next(p for p in plan.phases if p.state is WalkState.SINGLE_SUPPORT)
    moving = 0 if single.other.side is Side.LEFT else 1
    times = single.t_start + np.array([0.0, 0.5, 1.0]) * single.duration
    yaws = plan.sample(times).foot_yaws
    np.testing.assert_allclose(yaws[:, 1 - moving], single.stance.yaw)
    np.testing.assert_allclose(yaws[[0, 2], moving], [single.other.yaw, single.landing.yaw],
                               atol=1e-12)
    assert yaws[1, moving] == pytest.approx(0.5 * (single.other.yaw + single.landing.yaw))
    final = plan.sample(np.array([plan.end_time + 1.0])).foot_yaws[0]
    by_side = {f.side: f.yaw for f in plan.footsteps[-2:]}
    np.testing.assert_allclose(final, [by_side[Side.LEFT], by_side[Side.RIGHT]])


def test_the_shift_response_moves_the_feet_and_the_zmp_with_one_footstep():
    left = Footstep(0.0, 0.1, 0.0, Side.LEFT)
    right = Footstep(0.0, -0.1, 0.0, Side.RIGHT)
    steps = plan_footsteps_from_commands(left, right, np.array([[0.1, 0.0, 0.0]] * 4), 0.1)
    plan = GaitPlan(steps, PhaseTimings(0.4, 0.24, 0.16), FootGeometry(0.2, 0.1, 0.9, 0.04),
                    0.509, t_start=0.2)
    index = 3  # the landing of step 1
    f = steps[index]
    moved = [*steps[:index], Footstep(f.x + 1e-3, f.y, f.yaw, f.side), *steps[index + 1:]]
    shifted = GaitPlan(moved, plan.timings, plan.foot, 0.509, t_start=0.2)
    times = np.linspace(0.0, plan.end_time + 0.5, 400)
    feet, zmp = plan.shift_response(times, index)
    a, b = plan.sample(times), shifted.sample(times)
    np.testing.assert_allclose(1e3 * (b.feet[:, :, 0] - a.feet[:, :, 0]), feet, atol=1e-9)
    np.testing.assert_allclose(1e3 * (b.zmp[:, 0] - a.zmp[:, 0]), zmp, atol=1e-9)
    np.testing.assert_allclose(1e3 * (b.zmp_lower[:, 0] - a.zmp_lower[:, 0]), zmp, atol=1e-6)
    assert zmp[0] == 0.0 and zmp.max() == 1.0 and zmp[-1] == 0.0


def test_a_late_lift_off_lengthens_its_single_support_and_moves_the_later_phases():
    timings, foot = PhaseTimings(1.0, 0.6, 0.4), FootGeometry(0.2, 0.1, 0.9, 0.05)

    def plan():
        return GaitPlan(plan_straight_footsteps(6, 0.1, 0.1), timings, foot, 0.8, t_start=0.5)

    late, plain = plan(), plan()
    late.cache_on_grid(0.02)
    grid = 0.02 * np.arange(500)
    late.sample(grid)  # a cache to be cut
    k, single = next((k, p) for k, p in enumerate(late.phases)
                     if p.state is S.SINGLE_SUPPORT and p.step == 2)
    t0, end = single.t_start, plain.end_time
    assert late.delay_lift_off(t0, 0.02) == pytest.approx(0.02)  # one period, then another
    assert late.delay_lift_off(t0 + 0.02, 0.04) == pytest.approx(0.02)
    assert late.phases[k].duration == pytest.approx(0.64)
    assert late.swing_window(late.phases[k]) == pytest.approx((t0 + 0.04, 0.6))
    for before, after in zip(plain.phases[k + 1:-1], late.phases[k + 1:-1], strict=True):
        assert after.t_start == pytest.approx(before.t_start + 0.04)
        assert after.duration == pytest.approx(before.duration)
    assert late.end_time == pytest.approx(end + 0.04)
    swing = 1 - late.sample(np.array([t0])).stance_side[0]
    # the swing foot waits on the ground, then swings as planned, 0.04 s later
    waiting = late.sample(t0 + np.array([0.0, 0.02, 0.04]))
    np.testing.assert_allclose(waiting.feet[:, swing], np.tile(
        plain.sample(np.array([t0])).feet[0, swing], (3, 1)), atol=1e-12)
    shifted = t0 + 0.04 + np.linspace(0.0, 0.6, 7)
    np.testing.assert_allclose(late.sample(shifted).feet,
                               plain.sample(shifted - 0.04).feet, atol=1e-12)
    # the cut cache gives what the plan computes afresh, and re-laying the
    # phases out (a replan of later footsteps) keeps the delay
    fresh = plan()
    fresh.delay_lift_off(t0, 0.04)
    for name in ("feet", "zmp", "hip", "state", "leg_masses"):
        np.testing.assert_allclose(getattr(late.sample(grid), name),
                                   getattr(fresh.sample(grid), name), atol=1e-12)
    late.replace_footsteps(6, plan_straight_footsteps(6, 0.1, 0.1)[6:])
    assert late.end_time == pytest.approx(end + 0.04)
    with pytest.raises(ModelDefinitionError, match="no swing"):
        late.delay_lift_off(t0 - 0.1, 0.02)  # a double support
    with pytest.raises(ModelDefinitionError, match="from 0.04"):
        late.delay_lift_off(t0, 0.02)  # earlier than already asked
