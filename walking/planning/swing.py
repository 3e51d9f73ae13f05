"""Swing-foot reference as Bezier curves (Sect. 4.2).

Horizontally the foot follows the cubic Bezier with control points
``(start, start, end, end)``, which leaves and lands with zero velocity, over the
first ``travel_end`` of the swing (the paper's: all of it). The height is a C1
two-segment Bezier spline: a cubic with control points ``(z0, z0, z_peak,
z_peak)`` rising over the first ``rise`` of the phase and one with ``(z_peak,
z_peak, z1, z1)`` falling over the last ``fall`` (the paper's: half each), so the
height starts at ``z0``, peaks at exactly ``z_peak = max(z0, z1) + height`` (never
above it, and there between the two), ends at ``z1``, and has zero vertical
velocity at lift-off, apex and landing. A shorter travel with a shorter rise and
fall lifts the foot before it moves and lands it from above (``gait.swing_*``).
"""

import numpy as np

from walking.exceptions import ModelDefinitionError


def smoothstep(s: np.ndarray) -> np.ndarray:
    """The cubic Bezier with control points (0, 0, 1, 1) at phase s in [0, 1]."""
    return s * s * (3.0 - 2.0 * s)


def _foot_point(point: np.ndarray, name: str) -> np.ndarray:
    """A (2,) or (3,) foot position as a (3,) array, height 0 when not given."""
    p = np.asarray(point, dtype=float)
    if p.shape not in ((2,), (3,)):
        raise ModelDefinitionError(f"{name} must have shape (2,) or (3,), got {p.shape}")
    return p if p.shape == (3,) else np.append(p, 0.0)


def swing_progress(s, travel_end: float = 1.0) -> np.ndarray:
    """The horizontal swing's progress from lift-off (0) to landing (1) at phase
    ``s`` in [0, 1]: the smoothstep over the first ``travel_end`` of the swing."""
    return smoothstep(np.minimum(np.asarray(s, dtype=float) / travel_end, 1.0))


def swing_trajectory(start: np.ndarray, end: np.ndarray, height: float, s,
                     rise: float = 0.5, fall: float = 0.5, travel_end: float = 1.0
                     ) -> np.ndarray:
    """Swing-foot positions along a step.

    Args:
        start: Lift-off position of shape (2,) (x [m], y [m]; ground at 0 m) or
            (3,) (x, y, z [m]).
        end: Landing position, shape (2,) or (3,) as for ``start``.
        height: Apex clearance [m] above the higher of the two ground heights.
        s: Normalised swing phase, scalar or of shape (n,); clipped to [0, 1].
        rise, fall, travel_end: The profile's fractions of the swing (module
            docstring).

    Returns:
        Positions of shape (n, 3): x [m], y [m], z [m] (shape (3,) for a scalar s).

    Raises:
        ModelDefinitionError: A negative height or badly shaped end points.
    """
    if not height >= 0:
        raise ModelDefinitionError(f"swing height must be non-negative, got {height}")
    p0, p1 = _foot_point(start, "start"), _foot_point(end, "end")
    phase = np.clip(np.asarray(s, dtype=float), 0.0, 1.0)
    horizontal = p0[:2] + swing_progress(phase, travel_end)[..., None] * (p1[:2] - p0[:2])
    z = swing_height(phase, p0[2], p1[2], height, rise, fall)
    return np.concatenate([horizontal, z[..., None]], axis=-1)


def swing_height(s, z0: float, z1: float, height: float, rise: float = 0.5,
                 fall: float = 0.5) -> np.ndarray:
    """The swing foot's height: from ``z0`` up to ``height`` above the higher of
    ``z0`` and ``z1`` over the first ``rise`` of the phase, down to ``z1`` over its
    last ``fall`` (the module's spline).

    Args:
        s: Normalised swing phase, scalar or (n,); clipped to [0, 1].
        z0: Height at lift-off [m].
        z1: Height at landing [m].
        height: Apex clearance [m].
        rise: Fraction of the swing to the apex, in (0, 0.5].
        fall: Fraction of the swing from the apex down, in (0, 0.5].

    Returns:
        Heights [m], the shape of ``s``.
    """
    phase = np.clip(np.asarray(s, dtype=float), 0.0, 1.0)
    peak = max(z0, z1) + height
    rising = z0 + smoothstep(np.minimum(phase / rise, 1.0)) * (peak - z0)
    falling = peak + smoothstep(np.maximum((phase - (1.0 - fall)) / fall, 0.0)) * (z1 - peak)
    return np.where(phase <= rise, rising, falling)
