"""Tests of the walking state machine of Fig. 2."""

import itertools
import math

import pytest

from walking.exceptions import ModelDefinitionError
from walking.state_machine import PhaseTimings, WalkingStateMachine, WalkState, next_state

T = PhaseTimings(initialize_s=0.4, single_support_s=0.6, double_support_s=0.4)
S = WalkState


def test_idle_waits_for_a_request_and_for_steps():
    assert next_state(S.IDLE, 10.0, T, walk_requested=False, steps_remaining=3) is S.IDLE
    assert next_state(S.IDLE, 10.0, T, walk_requested=True, steps_remaining=0) is S.IDLE
    assert next_state(S.IDLE, 0.0, T, walk_requested=True, steps_remaining=1) is S.INITIALIZE


@pytest.mark.parametrize(("state", "after", "steps"), [
    (S.INITIALIZE, S.SINGLE_SUPPORT, 2),
    (S.SINGLE_SUPPORT, S.DOUBLE_SUPPORT, 2),
    (S.SINGLE_SUPPORT, S.DOUBLE_SUPPORT, 0),
    (S.DOUBLE_SUPPORT, S.SINGLE_SUPPORT, 1),
    (S.DOUBLE_SUPPORT, S.IDLE, 0),
])
def test_timed_transitions(state, after, steps):
    duration = T.duration(state)
    for request in (True, False):
        assert next_state(state, 0.5 * duration, T, request, steps) is state
        assert next_state(state, duration - 1e-3, T, request, steps) is state
        assert next_state(state, duration - 1e-12, T, request, steps) is after  # within TIME_EPS
        assert next_state(state, duration, T, request, steps) is after
        assert next_state(state, duration + 1.0, T, request, steps) is after


def test_durations():
    assert T.duration(S.IDLE) == math.inf
    assert T.duration(S.INITIALIZE) == 0.4
    assert T.duration(S.SINGLE_SUPPORT) == 0.6
    assert T.duration(S.DOUBLE_SUPPORT) == 0.4
    assert T.step_s == pytest.approx(1.0)


@pytest.mark.parametrize("n_steps", [1, 3])
def test_full_walk_visits_expected_sequence(n_steps):
    dt = 0.02
    machine = WalkingStateMachine(T, n_steps)
    assert machine.state is S.IDLE
    states = [machine.state]
    for _ in range(20):  # no request yet: stays idle
        states.append(machine.advance(dt, walk_requested=False))
    singles_seen = 0
    for _ in range(int(round((0.4 + n_steps + 1.0) / dt))):
        new = machine.advance(dt, walk_requested=True)
        if new is S.SINGLE_SUPPORT and states[-1] is not S.SINGLE_SUPPORT:
            singles_seen += 1
            assert machine.steps_remaining == n_steps - singles_seen
        states.append(new)
    runs = [(s, len(list(g))) for s, g in itertools.groupby(states)]
    expected = [S.IDLE, S.INITIALIZE] + [S.SINGLE_SUPPORT, S.DOUBLE_SUPPORT] * n_steps + [S.IDLE]
    assert [s for s, _ in runs] == expected
    lengths = [n for _, n in runs[1:-1]]
    assert lengths == [20] + [30, 20] * n_steps  # cycles of 0.4 s, 0.6 s, 0.4 s
    assert machine.steps_remaining == 0
    assert singles_seen == n_steps


def test_machine_without_steps_never_leaves_idle():
    machine = WalkingStateMachine(T, 0)
    assert all(machine.advance(0.02, True) is S.IDLE for _ in range(100))


@pytest.mark.parametrize("field", ["initialize_s", "single_support_s", "double_support_s"])
@pytest.mark.parametrize("value", [0.0, -0.1, math.nan])
def test_phase_timings_reject_non_positive_durations(field, value):
    with pytest.raises(ModelDefinitionError, match=field):
        PhaseTimings(**{field: value})


@pytest.mark.parametrize("when", ["before", "during"])
def test_a_late_lift_off_lengthens_the_single_support(when):
    """Told before the single support starts (at its first cycle, before the
    advance that enters it) or during it, the phase lasts that much longer."""
    dt = 0.02
    machine = WalkingStateMachine(T, 2)
    states = []
    for _ in range(int(round((0.4 + 2 + 1.0) / dt))):
        if when == "before" and len(states) == 20:  # the next advance enters it
            machine.delay_lift_off(0.06)
        if when == "during" and len(states) == 25:  # 0.1 s into the first one
            machine.delay_lift_off(0.04)
            machine.delay_lift_off(0.02)
        states.append(machine.advance(dt, walk_requested=True))
    runs = [(s, len(list(g))) for s, g in itertools.groupby(states)]
    assert runs[:4] == [(S.INITIALIZE, 20), (S.SINGLE_SUPPORT, 33),  # 0.6 + 0.06 s
                        (S.DOUBLE_SUPPORT, 20), (S.SINGLE_SUPPORT, 30)]
