"""The walking state machine of Fig. 2: IDLE -> INITIALIZE -> SINGLE <-> DOUBLE support.

Transitions are a pure function of the state, the time spent in it and whether
steps remain, so the planner can run the same function ahead of time to lay out
the phases over the MPC horizon, and tests can drive it without a simulator.
"""

import enum
from dataclasses import dataclass

from walking.exceptions import ModelDefinitionError

#: Tolerance on phase durations [s]: phases end on control-cycle boundaries.
TIME_EPS = 1e-9


class WalkState(enum.IntEnum):
    """The four states of the paper's walking state machine (Sect. 3)."""

    IDLE = 0
    INITIALIZE = 1
    SINGLE_SUPPORT = 2
    DOUBLE_SUPPORT = 3


@dataclass(frozen=True)
class PhaseTimings:
    """Durations of the walking phases.

    Attributes:
        initialize_s: Time to shift the ZMP onto the first support foot [s].
        single_support_s: T_ss [s].
        double_support_s: T_ds [s]; the last double support brings the ZMP back
            between the feet.
    """

    initialize_s: float = 1.0
    single_support_s: float = 0.8
    double_support_s: float = 0.2

    def __post_init__(self) -> None:
        for name in ("initialize_s", "single_support_s", "double_support_s"):
            if not getattr(self, name) > 0:
                raise ModelDefinitionError(f"{name} must be positive, got {getattr(self, name)}")

    @property
    def step_s(self) -> float:
        """Duration of one step, T_ss + T_ds [s]."""
        return self.single_support_s + self.double_support_s

    def duration(self, state: WalkState) -> float:
        """How long a state lasts once entered [s] (IDLE lasts until a command)."""
        return {
            WalkState.IDLE: float("inf"),
            WalkState.INITIALIZE: self.initialize_s,
            WalkState.SINGLE_SUPPORT: self.single_support_s,
            WalkState.DOUBLE_SUPPORT: self.double_support_s,
        }[state]


def next_state(
    state: WalkState,
    time_in_state: float,
    timings: PhaseTimings,
    walk_requested: bool,
    steps_remaining: int,
) -> WalkState:
    """The state after this control cycle.

    Args:
        state: Current state.
        time_in_state: Time already spent in it, this cycle included [s].
        timings: Phase durations.
        walk_requested: Whether a walking command is pending.
        steps_remaining: Steps not yet begun (0 after the last one has started).
    """
    if state is WalkState.IDLE:
        walking = walk_requested and steps_remaining > 0
        return WalkState.INITIALIZE if walking else WalkState.IDLE
    if time_in_state + TIME_EPS < timings.duration(state):
        return state
    if state is WalkState.DOUBLE_SUPPORT:
        return WalkState.SINGLE_SUPPORT if steps_remaining > 0 else WalkState.IDLE
    return WalkState.SINGLE_SUPPORT if state is WalkState.INITIALIZE else WalkState.DOUBLE_SUPPORT


class WalkingStateMachine:
    """Runs :func:`next_state` on a timer, one call per control cycle."""

    def __init__(self, timings: PhaseTimings, n_steps: int):
        """Start in IDLE with ``n_steps`` steps to walk once asked to."""
        self.timings = timings
        self.state = WalkState.IDLE
        self.time_in_state = 0.0
        self.steps_remaining = n_steps
        self._late = 0.0  # how much longer the present or next single support lasts [s]

    def delay_lift_off(self, extra: float) -> None:
        """The single support in force, or the one that starts at the next
        :meth:`advance`, lasts ``extra`` [s] longer (the plan's late lift-off,
        ``GaitPlan.delay_lift_off``)."""
        self._late += extra

    def advance(self, dt: float, walk_requested: bool) -> WalkState:
        """Advance by one control period ``dt`` [s] and return the new state."""
        self.time_in_state += dt
        if self._late and self.state is WalkState.SINGLE_SUPPORT:
            self.time_in_state, self._late = self.time_in_state - self._late, 0.0
        new = next_state(
            self.state, self.time_in_state, self.timings, walk_requested, self.steps_remaining
        )
        if new is not self.state:
            if new is WalkState.SINGLE_SUPPORT:
                self.steps_remaining -= 1
            self.state, self.time_in_state = new, 0.0
            if self._late and new is WalkState.SINGLE_SUPPORT:
                self.time_in_state, self._late = -self._late, 0.0
        return new
