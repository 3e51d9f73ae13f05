"""Footsteps around a disk and back to the start (Sect. 7.2.1).

The robot walks with a fixed step length; each step's turn is chosen from the
robot's current position so as to keep a distance from the disk's centre: the
body (midway between the feet) heads for a look-ahead point ``lookahead``
further along the circle of that radius, counter-clockwise (the circle blends
from and back to the start's own distance over a quarter lap at either end, so
the robot leaves and rejoins its start tangentially). Once round, it stops when
the start is less than a step ahead, with a shorter last step (sideways by at
most half of ``half_width``) and a closing step beside it.

The footsteps live in the plan frame. Where the robot really is can differ (its
feet slip): :meth:`Circuit.continue_from` takes a :class:`PlanToWorld` transform
measured on the robot, steers by the robot's real position, and returns
footsteps that are still in the plan frame (a step command is relative to the
support foot, so it means the same in both frames).
"""

import math
from dataclasses import dataclass

import numpy as np

from walking.exceptions import ModelDefinitionError, check_positive
from walking.planning.footsteps import Footstep, Side, start_point, step_from_command


def _wrap(angle: float) -> float:
    """An angle in (-pi, pi]."""
    return math.remainder(angle, 2 * math.pi)


@dataclass(frozen=True)
class PlanToWorld:
    """A planar rigid transform from the plan frame to the world.

    ``world = R(yaw) (p - plan_anchor) + world_anchor``: the planned pose of a
    foot (``plan_anchor``) and where that foot really is (``world_anchor``, turned
    by ``yaw`` from its plan).
    """

    plan_anchor: np.ndarray
    world_anchor: np.ndarray
    yaw: float = 0.0

    @classmethod
    def identity(cls) -> "PlanToWorld":
        """The transform of a robot exactly on its plan."""
        return cls(np.zeros(2), np.zeros(2), 0.0)

    def point(self, p: np.ndarray) -> np.ndarray:
        """Plan-frame points (..., 2) [m] in the world."""
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        d = np.asarray(p, dtype=float) - self.plan_anchor
        return np.stack([c * d[..., 0] - s * d[..., 1], s * d[..., 0] + c * d[..., 1]],
                        axis=-1) + self.world_anchor

    def heading(self, yaw: float) -> float:
        """A plan-frame heading [rad] in the world."""
        return yaw + self.yaw


def track_radius(swept: float, radius: float, start_radius: float,
                 ramp: float = 0.5 * math.pi) -> float:
    """The distance from the centre to keep after sweeping ``swept`` [rad] of the lap.

    ``radius`` along the lap, blended on a half cosine over ``ramp`` [rad] from
    and back to ``start_radius`` (where the robot starts) at either end.
    """
    def blend(s: float) -> float:
        return 0.5 * (1 + math.cos(math.pi * s / ramp)) if 0 <= s < ramp else 0.0

    w = blend(swept) + blend(2 * math.pi - swept) + (1.0 if swept > 2 * math.pi else 0.0)
    return radius + (start_radius - radius) * min(w, 1.0)


@dataclass(frozen=True)
class Circuit:
    """One counter-clockwise lap around ``center`` at ``radius``, from ``start`` back.

    Attributes:
        center: The disk's centre, world frame, shape (2,) [m]; it must be to the
            robot's left at the start.
        start: Where the body starts (and must come back to), world, (2,) [m].
        radius: Distance to keep from the centre [m].
        step_length: X of every step's command [m] (the last one may be shorter).
        half_width: d [m], half the lateral distance between the feet.
        lookahead: Arc length ahead on the circle the body heads for [m].
        max_turn: Largest turn of one step [rad].
    """

    center: np.ndarray
    start: np.ndarray
    radius: float
    step_length: float
    half_width: float
    lookahead: float = 0.5
    max_turn: float = 0.3

    def __post_init__(self) -> None:
        check_positive(radius=self.radius, step_length=self.step_length,
                       half_width=self.half_width, lookahead=self.lookahead,
                       max_turn=self.max_turn)

    def continue_from(self, footsteps: list[Footstep],
                      to_world: PlanToWorld | None = None) -> list[Footstep]:
        """The footsteps so far followed by the rest of the lap and a closing step.

        Args:
            footsteps: The initial pair and the steps fixed so far (plan frame),
                at least two.
            to_world: Where the plan frame is in the world (default: identity).

        Returns:
            ``footsteps`` continued (a new list; plan frame).

        Raises:
            ModelDefinitionError: Fewer than two footsteps, or a lap that does
                not close within twice the circle's length in steps.
        """
        if len(footsteps) < 2:
            raise ModelDefinitionError("a circuit continues from at least two footsteps")
        to_world = to_world or PlanToWorld.identity()
        c = np.asarray(self.center, dtype=float)
        feet = list(footsteps)
        positions = np.array([f.position for f in feet])
        bodies = to_world.point(0.5 * (positions[1:] + positions[:-1]))
        path = np.vstack([self.start, bodies]) - c
        angles = np.unwrap(np.arctan2(path[:, 1], path[:, 0]))
        swept, angle = float(angles[-1] - angles[0]), float(angles[-1])
        start_radius = float(np.linalg.norm(self.start - c))
        homing = False
        reach = self.lookahead / self.radius
        for _ in range(int(4 * math.pi * self.radius / self.step_length) + 10):
            body = to_world.point(0.5 * (feet[-1].position + feet[-2].position))
            now = math.atan2(*(body - c)[::-1])
            swept += _wrap(now - angle)
            angle = now
            homing = homing or swept >= 2 * math.pi - reach
            r = track_radius(swept + reach, self.radius, start_radius)
            target = c + r * np.array([math.cos(now + reach), math.sin(now + reach)])
            # the initial pair's second foot is the first to swing, not a support
            support = feet[0] if len(feet) == 2 else feet[-1]
            heading = to_world.heading(support.yaw)
            offset = target - body
            turn = float(np.clip(_wrap(math.atan2(offset[1], offset[0]) - heading),
                                 -self.max_turn, self.max_turn))
            # the start in the frame of the heading the step takes off in
            offset = self.start - body
            forward = offset[0] * math.cos(heading) + offset[1] * math.sin(heading)
            lateral = -offset[0] * math.sin(heading) + offset[1] * math.cos(heading)
            last = homing and forward <= self.step_length
            d = self.half_width
            command = (np.array([max(forward, 0.0), np.clip(lateral, -0.5 * d, 0.5 * d), turn])
                       if last else np.array([self.step_length, 0.0, turn]))
            feet.append(step_from_command(support, command, d))
            if last:
                feet.append(step_from_command(feet[-1], np.zeros(3), d))
                return feet
        raise ModelDefinitionError(
            f"the circuit around {c.tolist()} at radius {self.radius} m did not close: "
            f"is the centre to the robot's left, and max_turn ({self.max_turn} rad) enough "
            f"for steps of {self.step_length} m?")


def plan_footsteps_around(
    left: Footstep,
    right: Footstep,
    center: np.ndarray,
    radius: float,
    step_length: float,
    half_width: float,
    lookahead: float = 0.5,
    max_turn: float = 0.3,
    first_swing: Side = Side.RIGHT,
) -> list[Footstep]:
    """The whole lap planned from the start (the robot assumed on its plan).

    Args:
        left: Initial left footstep.
        right: Initial right footstep.
        center: The disk's centre, shape (2,) [m], to the robot's left.
        radius, step_length, half_width, lookahead, max_turn: As in :class:`Circuit`.
        first_swing: The foot that takes the first step.

    Returns:
        The initial pair (support, then ``first_swing``), the steps, and a closing
        step beside the last foot.

    Raises:
        ModelDefinitionError: Feet of the wrong sides, non-positive lengths, or a
            lap that does not close.
    """
    if left.side is not Side.LEFT or right.side is not Side.RIGHT:
        raise ModelDefinitionError("left and right must be a LEFT and a RIGHT footstep")
    feet = {Side.LEFT: left, Side.RIGHT: right}
    start = start_point([left, right])
    circuit = Circuit(np.asarray(center, dtype=float), start, radius, step_length, half_width,
                      lookahead, max_turn)
    return circuit.continue_from([feet[first_swing.other], feet[first_swing]])
