"""Footstep planning from a body path or from per-step commands (Sect. 4.1, Fig. 3).

Every footstep list returned here has the same layout: the initial stance pair,
**support foot first, then the foot that swings first**, both side by side,
followed by the footsteps in the order they are stepped, sides alternating.

Frames: yaw is measured from the world x axis; a foot of side ``s`` lies at
``s.value * half_width`` along the left normal ``(-sin yaw, cos yaw)`` of the
body path, so the left foot is on the left of the direction of travel.
"""

import enum
import math
from dataclasses import dataclass

import numpy as np

from walking.exceptions import ModelDefinitionError, check_positive


class Side(enum.Enum):
    """A foot; the value is the sign of its lateral offset from the body path."""

    LEFT = 1
    RIGHT = -1

    @property
    def other(self) -> "Side":
        """The opposite foot."""
        return Side(-self.value)


@dataclass(frozen=True)
class Footstep:
    """A planned foot placement: x [m], y [m], yaw [rad] (sigma) and side."""

    x: float
    y: float
    yaw: float
    side: Side

    @property
    def position(self) -> np.ndarray:
        """Foot centre of shape (2,): x [m], y [m]."""
        return np.array([self.x, self.y])


def start_point(footsteps: list[Footstep]) -> np.ndarray:
    """Where the body starts: midway between the initial pair, shape (2,) [m]."""
    return 0.5 * (footsteps[0].position + footsteps[1].position)


def _foot(point: np.ndarray, yaw: float, side: Side, half_width: float) -> Footstep:
    """The footstep of ``side`` beside body point ``point`` (shape (2,)) heading ``yaw``."""
    x, y = point + side.value * half_width * np.array([-math.sin(yaw), math.cos(yaw)])
    return Footstep(float(x), float(y), float(yaw), side)


def plan_footsteps_along_path(
    waypoints: np.ndarray, step_length: float, half_width: float, first_swing: Side = Side.RIGHT
) -> list[Footstep]:
    """Places footsteps on the two lines at ``+-half_width`` from a path (Fig. 3).

    The polyline is resampled by arc length every ``step_length`` (the constant
    R); the last sample is the goal, so the last step may be shorter. Step k
    (k = 1, 2, ...) puts the next foot, sides alternating from ``first_swing``, on
    its line beside sample k; consecutive same-side footsteps are therefore a
    stride of ``2 * step_length`` apart. Each yaw (sigma) is the ``atan2`` of the
    direction between the neighbouring samples (forward/backward at the ends).
    The trailing foot finally steps beside the leading one at the goal.

    Args:
        waypoints: Body path of shape (n, 2), n >= 2: x [m], y [m].
        step_length: R [m], the arc length between consecutive footsteps.
        half_width: d [m], half the lateral distance between the feet.
        first_swing: The foot that takes the first step.

    Returns:
        Initial pair at the start (support, then ``first_swing``), the steps, and
        the closing step; the last two footsteps stand side by side at the goal.

    Raises:
        ModelDefinitionError: Non-positive sizes, fewer than 2 waypoints, or a
            path of zero length.
    """
    check_positive(step_length=step_length, half_width=half_width)
    path = np.asarray(waypoints, dtype=float)
    if path.ndim != 2 or path.shape[1] != 2 or len(path) < 2:
        raise ModelDefinitionError(f"waypoints must have shape (n >= 2, 2), got {path.shape}")
    segments = np.linalg.norm(np.diff(path, axis=0), axis=1)
    keep = np.concatenate([[True], segments > 0])
    path, arc = path[keep], np.concatenate([[0.0], np.cumsum(segments[segments > 0])])
    if arc[-1] == 0:
        raise ModelDefinitionError("the path has zero length: no walking direction")
    n_steps = math.ceil(arc[-1] / step_length - 1e-9)
    s = np.append(step_length * np.arange(n_steps), arc[-1])
    samples = np.column_stack([np.interp(s, arc, path[:, 0]), np.interp(s, arc, path[:, 1])])
    ahead = np.vstack([samples[1:], samples[-1]])
    behind = np.vstack([samples[0], samples[:-1]])
    yaws = np.arctan2(ahead[:, 1] - behind[:, 1], ahead[:, 0] - behind[:, 0])

    side = first_swing
    footsteps = [_foot(samples[0], yaws[0], side.other, half_width),
                 _foot(samples[0], yaws[0], side, half_width)]
    for k in range(1, n_steps + 1):
        footsteps.append(_foot(samples[k], yaws[k], side, half_width))
        side = side.other
    footsteps.append(_foot(samples[-1], yaws[-1], side, half_width))
    return footsteps


def plan_straight_footsteps(
    n_steps: int,
    step_length: float,
    half_width: float,
    start_xy: tuple[float, float] = (0.0, 0.0),
    yaw: float = 0.0,
    first_swing: Side = Side.RIGHT,
) -> list[Footstep]:
    """Footsteps of a straight walk along a fixed heading.

    The step length is the distance along the heading between consecutive
    footsteps (whatever their side): step k lands ``k * step_length`` ahead of
    the start, k = 1..n_steps, then the trailing foot closes beside the last one.

    Args:
        n_steps: Number of steps before the closing step (0: just the stance pair).
        step_length: Step length [m] along the heading (0 walks in place).
        half_width: d [m], half the lateral distance between the feet.
        start_xy: Body start point (x [m], y [m]), midway between the initial feet.
        yaw: Heading [rad].
        first_swing: The foot that takes the first step.

    Returns:
        Initial pair (support, then ``first_swing``), n_steps steps, closing step.

    Raises:
        ModelDefinitionError: A negative ``n_steps`` or ``step_length``, or a
            non-positive ``half_width``.
    """
    check_positive(half_width=half_width)
    if n_steps < 0 or step_length < 0:
        raise ModelDefinitionError(f"n_steps and step_length must be >= 0, got {n_steps}, "
                                   f"{step_length}")
    heading = np.array([math.cos(yaw), math.sin(yaw)])
    start = np.asarray(start_xy, dtype=float)
    side = first_swing
    footsteps = [_foot(start, yaw, side.other, half_width), _foot(start, yaw, side, half_width)]
    for k in range(1, n_steps + 1):
        footsteps.append(_foot(start + k * step_length * heading, yaw, side, half_width))
        side = side.other
    if n_steps:
        footsteps.append(_foot(start + n_steps * step_length * heading, yaw, side, half_width))
    return footsteps


class CommandFilter:
    """First-order lag applied to every step action (Sect. 4.1).

    ``y_k = y_{k-1} + gain * (u_k - y_{k-1})`` with ``y_0 = 0``, so a constant
    command is approached geometrically, the error shrinking by ``1 - gain``
    per step.

    Args:
        gain: In (0, 1]; 1 passes commands through unchanged.
    """

    def __init__(self, gain: float) -> None:
        if not 0 < gain <= 1:
            raise ModelDefinitionError(f"gain must be in (0, 1], got {gain}")
        self.gain = float(gain)
        self._value = np.zeros(3)

    def update(self, command: np.ndarray) -> np.ndarray:
        """Filters one command of shape (3,): X [m], Y [m], alpha [rad]; returns shape (3,)."""
        u = np.asarray(command, dtype=float)
        if u.shape != (3,):
            raise ModelDefinitionError(f"a step command has shape (3,), got {u.shape}")
        self._value = self._value + self.gain * (u - self._value)
        return self._value.copy()

    def reset(self) -> None:
        """Returns the filter to the zero command."""
        self._value = np.zeros(3)


def step_from_command(support: Footstep, command: np.ndarray, half_width: float) -> Footstep:
    """The next footstep (the other foot) for one step command.

    In the support foot's heading frame the new foot lands at
    ``(X, Y + 2 * half_width * s)``, with ``s`` the new foot's ``Side.value``, and
    turns to ``support.yaw + alpha``. Every step applies the whole command, to
    either foot: a zero command steps beside the support foot, a constant command
    moves the body by (X, Y) and turns it by alpha each step; Y > 0 moves left.

    Args:
        support: The current support foot.
        command: Step action of shape (3,): X [m] forward, Y [m] left, alpha [rad].
        half_width: d [m], half the nominal lateral distance between the feet.

    Raises:
        ModelDefinitionError: A non-positive ``half_width``, or a lateral command
            that would put the new foot on or across the support foot's line.
    """
    check_positive(half_width=half_width)
    x, y, alpha = np.asarray(command, dtype=float).reshape(3)
    side = support.side.other
    lateral = y + 2 * half_width * side.value
    if lateral * side.value <= 0:
        raise ModelDefinitionError(f"lateral command {y} m makes the {side.name} foot cross "
                                   "the support foot")
    c, s = math.cos(support.yaw), math.sin(support.yaw)
    return Footstep(support.x + c * x - s * lateral, support.y + s * x + c * lateral,
                    support.yaw + alpha, side)


def plan_footsteps_from_commands(
    left: Footstep,
    right: Footstep,
    commands: np.ndarray,
    half_width: float,
    first_swing: Side = Side.RIGHT,
    gain: float = 1.0,
) -> list[Footstep]:
    """Footsteps of command-driven (tele-operated, omnidirectional) walking.

    Each command passes through a :class:`CommandFilter` of ``gain`` and then
    :func:`step_from_command` places the next foot from the current support.

    Args:
        left: Initial left footstep.
        right: Initial right footstep.
        commands: Array of shape (n, 3), one per step: X [m], Y [m], alpha [rad].
        half_width: d [m], half the nominal lateral distance between the feet.
        first_swing: The foot that takes the first step.
        gain: Gain of the first-order lag, in (0, 1].

    Returns:
        The initial pair (support, then ``first_swing``) followed by n footsteps.

    Raises:
        ModelDefinitionError: Feet of the wrong sides, a bad command array, or
            the errors of :func:`step_from_command`.
    """
    if left.side is not Side.LEFT or right.side is not Side.RIGHT:
        raise ModelDefinitionError("left and right must be a LEFT and a RIGHT footstep")
    u = np.asarray(commands, dtype=float)
    if u.ndim != 2 or u.shape[1] != 3:
        raise ModelDefinitionError(f"commands must have shape (n, 3), got {u.shape}")
    feet = {Side.LEFT: left, Side.RIGHT: right}
    footsteps = [feet[first_swing.other], feet[first_swing]]
    command_filter = CommandFilter(gain)
    support = footsteps[0]
    for command in u:
        support = step_from_command(support, command_filter.update(command), half_width)
        footsteps.append(support)
    return footsteps


def commands_from_schedule(
    starts: np.ndarray, commands: np.ndarray, step_time: float, duration: float
) -> np.ndarray:
    """Per-step commands of a time schedule (omnidirectional walking, Sect. 7.2.2).

    Step k starts ``k * step_time`` after the first step and takes the command of
    the segment in force then; stepping stops at ``duration``.

    Args:
        starts: Segment start times, increasing, shape (m,) [s after the first step].
        commands: Each segment's command, shape (m, 3): X [m] and Y [m] per step,
            yaw rate [rad/s] (it becomes a turn of ``rate * step_time`` per step).
        step_time: Duration of one step, single plus double support [s].
        duration: When stepping stops [s after the first step].

    Returns:
        Array of shape (n, 3), n = floor(duration / step_time): X, Y, alpha [rad].

    Raises:
        ModelDefinitionError: A non-positive step time, shapes that do not match,
            or starts that do not increase.
    """
    check_positive(step_time=step_time)
    t0, u = np.asarray(starts, dtype=float), np.asarray(commands, dtype=float)
    if u.shape != (t0.size, 3) or t0.size == 0:
        raise ModelDefinitionError(f"need starts (m,) and commands (m, 3), got {t0.shape}, "
                                   f"{u.shape}")
    if np.any(np.diff(t0) <= 0):
        raise ModelDefinitionError(f"segment starts must increase, got {t0.tolist()}")
    n = int(math.floor(duration / step_time + 1e-9))
    times = step_time * np.arange(n)
    segment = np.clip(np.searchsorted(t0, times + 1e-9, side="right") - 1, 0, None)
    out = u[segment].copy()
    out[:, 2] *= step_time
    return out
