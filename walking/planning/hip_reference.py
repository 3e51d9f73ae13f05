"""Hip reference from the analytic LIPM solution, eq. (3) (Sect. 4.2).

With the ZMP held at ``p_st`` over a step ``[t0, tf]``, the LIPM
``p_h'' = w^2 (p_h - p_st)`` has the two-point boundary solution

    p_h(t) = p_st + ((p_st - p_hf) sinh((t - t0) w) + (p_h0 - p_st) sinh((t - tf) w))
                    / sinh((t0 - tf) w),

which is eq. (3) as printed (``p_hf`` is the paper's ``p_{h_r}``). The printed
arrangement already satisfies ``p_h(t0) = p_h0`` and ``p_h(tf) = p_hf``: at
``t0`` only the second sinh survives and cancels the denominator; at ``tf``
the first term is ``-(p_st - p_hf)``.
"""

import math

import numpy as np

from walking.exceptions import ModelDefinitionError


def omega_of(height: float, g: float = 9.81) -> float:
    """Natural frequency ``w = sqrt(g / l_h)`` [1/s] of the LIPM.

    Args:
        height: Pendulum length l_h [m] (hip height above the ZMP).
        g: Gravitational acceleration [m/s^2].

    Raises:
        ModelDefinitionError: A non-positive height or g.
    """
    if not (height > 0 and g > 0):
        raise ModelDefinitionError(f"height and g must be positive, got {height}, {g}")
    return math.sqrt(g / height)


def _prepare(t, t0, tf, p_st, p_h0, p_hf, omega):
    """Checks the arguments and broadcasts times against positions."""
    if not tf > t0:
        raise ModelDefinitionError(f"the step must end after it starts, got t0={t0}, tf={tf}")
    if not omega > 0:
        raise ModelDefinitionError(f"omega must be positive, got {omega}")
    p_st, p_h0, p_hf = np.broadcast_arrays(
        *(np.asarray(p, dtype=float) for p in (p_st, p_h0, p_hf)))
    if p_st.ndim > 1:
        raise ModelDefinitionError(f"positions must be scalars or of shape (k,), got shape "
                                   f"{p_st.shape}")
    t = np.asarray(t, dtype=float)
    if p_st.ndim == 1:
        t = t[..., None]
    return t, p_st, p_h0, p_hf


def lipm_hip_segment(t, t0: float, tf: float, p_st, p_h0, p_hf, omega: float) -> np.ndarray:
    """Hip position on one step, eq. (3).

    Args:
        t: Times [s], scalar or of shape (n,); may lie outside [t0, tf].
        t0: Start of the step [s].
        tf: End of the step [s], > t0.
        p_st: ZMP (support) position [m], scalar or of shape (2,): x, y.
        p_h0: Hip position at t0 [m], same shape as p_st.
        p_hf: Hip position at tf [m], same shape as p_st.
        omega: LIPM natural frequency [1/s], see :func:`omega_of`.

    Returns:
        Hip positions [m] of shape (n,) for scalar positions, (n, 2) for (2,) ones
        (no leading axis for a scalar t).

    Raises:
        ModelDefinitionError: ``tf <= t0``, a non-positive omega, or positions of
            more than one dimension.
    """
    t, p_st, p_h0, p_hf = _prepare(t, t0, tf, p_st, p_h0, p_hf, omega)
    numerator = ((p_st - p_hf) * np.sinh((t - t0) * omega)
                 + (p_h0 - p_st) * np.sinh((t - tf) * omega))
    return p_st + numerator / np.sinh((t0 - tf) * omega)


def lipm_hip_velocity(t, t0: float, tf: float, p_st, p_h0, p_hf, omega: float) -> np.ndarray:
    """Hip velocity on one step: the time derivative of eq. (3).

    Takes the arguments of :func:`lipm_hip_segment`; returns velocities [m/s]
    of the same shape as its positions.
    """
    t, p_st, p_h0, p_hf = _prepare(t, t0, tf, p_st, p_h0, p_hf, omega)
    numerator = ((p_st - p_hf) * np.cosh((t - t0) * omega)
                 + (p_h0 - p_st) * np.cosh((t - tf) * omega))
    return omega * numerator / np.sinh((t0 - tf) * omega)
