"""Zero moment point of a set of point masses, eq. (4) of the paper."""

import numpy as np

GRAVITY = 9.81  # [m/s^2]


def zmp_of_masses(
    masses: np.ndarray,
    positions: np.ndarray,
    accelerations: np.ndarray,
    heights: np.ndarray,
    vertical_accelerations: np.ndarray | float = 0.0,
    g: float = GRAVITY,
) -> np.ndarray:
    """ZMP of n point masses on flat ground, eq. (4).

    ``p = (sum m c (z'' + g) - sum m z c'') / sum m (z'' + g)``

    Args:
        masses: Masses, of shape (n,) [kg].
        positions: Ground projections of the masses, of shape (..., n, d) [m]
            (d = 2 for x, y; d = 1 for one plane).
        accelerations: Horizontal accelerations, same shape as ``positions``
            [m/s^2].
        heights: Heights of the masses above the ground, of shape (n,) or
            (..., n) [m].
        vertical_accelerations: Vertical accelerations, broadcastable to
            (..., n) [m/s^2]; zero for the paper's constant-height masses.
        g: Gravity [m/s^2].

    Returns:
        The ZMP, of shape (..., d) [m].
    """
    m = np.asarray(masses, dtype=float)
    c = np.asarray(positions, dtype=float)
    c_ddot = np.asarray(accelerations, dtype=float)
    z = np.broadcast_to(np.asarray(heights, dtype=float), c.shape[:-1])
    vertical = np.broadcast_to(vertical_accelerations, c.shape[:-1])
    weight = m * (vertical + g)  # (..., n)
    numerator = np.sum(weight[..., None] * c, axis=-2) - np.sum(
        (m * z)[..., None] * c_ddot, axis=-2
    )
    return numerator / np.sum(weight, axis=-1)[..., None]
