"""A straight walk steered back to its heading.

On the tiles a stance foot turns about its vertical as it rocks on an edge, and
the next footstep, placed relative to it, takes the turn on: the heading drifts
step by step (median 0.1-0.2 rad over a crossing of the 4 m square, up to 0.9
rad). :func:`keep_heading` replans the footsteps of a straight walk beyond the
MPC's preview so that each step turns back towards the walk's heading by at
most ``max_turn``, from where the robot really is (a :class:`PlanToWorld`
measured at its support foot), with the same step length, the same number of
steps and a closing step beside the last. Only the heading is steered, not the
lateral position. The footsteps stay in the plan frame (a step command is
relative to its support foot, so it means the same in both frames), as in
:mod:`walking.planning.circuit`.
"""

import math

import numpy as np

from walking.exceptions import ModelDefinitionError, check_positive
from walking.planning.circuit import PlanToWorld
from walking.planning.footsteps import Footstep, step_from_command


def keep_heading(footsteps: list[Footstep], first: int, to_world: PlanToWorld,
                 heading: float, step_length: float, half_width: float,
                 max_turn: float) -> list[Footstep]:
    """``footsteps`` with those from index ``first`` on replaced by steps that
    turn back to ``heading``.

    Args:
        footsteps: The plan's footsteps (plan frame): the initial pair, the
            steps and the closing step.
        first: Index of the first footstep to replace (at least 2, and before
            the closing step).
        to_world: Where the plan frame is in the world.
        heading: The walk's heading in the world [rad].
        step_length: X of every step's command [m].
        half_width: d [m], half the lateral distance between the feet.
        max_turn: Largest turn of one step [rad].

    Returns:
        A new list as long as ``footsteps``: ``footsteps[:first]``, then steps of
        ``(step_length, 0, turn)`` with ``turn`` the world heading's error
        clipped to ``max_turn``, then a closing step beside the last.

    Raises:
        ModelDefinitionError: ``first`` out of that range, or non-positive
            ``half_width`` or ``max_turn``.
    """
    check_positive(half_width=half_width, max_turn=max_turn)
    if not 2 <= first < len(footsteps) - 1:
        raise ModelDefinitionError(f"first must be in [2, {len(footsteps) - 1}), got {first}")
    feet = list(footsteps[:first])
    for _ in range(first, len(footsteps) - 1):
        support = feet[-1]
        error = math.remainder(heading - to_world.heading(support.yaw), 2 * math.pi)
        turn = float(np.clip(error, -max_turn, max_turn))
        feet.append(step_from_command(support, np.array([step_length, 0.0, turn]), half_width))
    feet.append(step_from_command(feet[-1], np.zeros(3), half_width))
    return feet
