"""The landing quintic (:func:`walking.control.landing.min_jerk`) as one compiled loop
(numba), bit for bit.

:func:`~walking.control.landing.min_jerk` runs one to three times a control cycle
of a swing (the horizon's legs, the period's foot targets, the correction's step)
as about thirty numpy calls around a few dozen flops. The kernel does the same
operations in the same order on each sample:

- the normalised time ``s`` clipped to [0, 1], its powers through ``pow`` (libm's,
  as NumPy's power calls it when its SIMD paths are off, as the harness pins them;
  the exponents are an argument so the compiler cannot turn ``pow(s, 2)`` into
  ``s * s``, which rounds otherwise for about one ``s`` in 1200);
- the derivatives' rows as the numpy path scales them (``k s^(k-1) / T``, and
  ``k (k - 1) s^(k-2) / T^2``; zero once landed);
- each row times the coefficients ``(6, 2)`` as NumPy's matmul rounds it here: for
  several samples (OpenBLAS's dgemm) the six products added in order with fused
  multiply-adds (:mod:`walking.robot.kernel_ops`' recipe, ``fma`` from there); for
  a single sample (a vector times a matrix: OpenBLAS's dgemv of two outputs) in
  pairs, then one by one, none fused;
- each row times the basis ``(0, 0, 0, 10, -15, 6)``: for a single sample a dot
  product (OpenBLAS's ddot) in order, none fused; for more, OpenBLAS's dgemv, whose four-wide part
  gives the fourth column's product and whose tail of two fuses the last two
  (``fma(s4 b4, s5 b5) + s3 b3``).

Those orders are NumPy's and OpenBLAS's choices on this host class, not a promise:
:mod:`walking.control.landing` checks the kernel against its numpy path on random
quintics before it uses it (:data:`walking.control.landing.QUINTIC_STAGE`).
"""

import numpy as np
from numba import njit

from walking.robot.kernel_ops import fma


@njit(cache=True)
def _row_times(p, c, j, single):
    """Row ``p`` (6,) times column ``j`` of ``c`` (6, 2) as NumPy's matmul rounds it
    here: of several rows (OpenBLAS's dgemm) the products added in order with fused
    multiply-adds; of a single row (OpenBLAS's dgemv of two outputs) in pairs, then
    one by one, none fused."""
    if single:
        return (((p[0] * c[0, j] + p[1] * c[1, j]) + (p[2] * c[2, j] + p[3] * c[3, j]))
                + p[4] * c[4, j]) + p[5] * c[5, j]
    acc = p[0] * c[0, j]
    for k in range(1, 6):
        acc = fma(p[k], c[k, j], acc)
    return acc


@njit(cache=True)
def min_jerk_kernel(state, T, t, derivatives, exponents):
    """:func:`walking.control.landing.numpy_min_jerk` of ``state`` (2, 3), ``T`` [s]
    and ``t`` (n,) [s]; ``exponents`` is ``0.0 ... 5.0`` (6,). Returns ``free``
    (n, 2, 3) and ``basis`` (n, 3), or (n, 2, 1) and (n, 1) without ``derivatives``."""
    n = t.size
    T2 = T ** exponents[2]  # libm's pow, as Python's T**2 (not T * T: they differ)
    c = np.empty((6, 2))
    for i in range(2):
        p0, v0, a0 = state[i, 0], state[i, 1], state[i, 2]
        c[0, i] = p0
        c[1, i] = v0 * T
        c[2, i] = 0.5 * a0 * T2
        c[3, i] = -10 * p0 - 6 * v0 * T - 1.5 * a0 * T2
        c[4, i] = 15 * p0 + 8 * v0 * T + 1.5 * a0 * T2
        c[5, i] = -6 * p0 - 3 * v0 * T - 0.5 * a0 * T2
    m = 3 if derivatives else 1
    free = np.empty((n, 2, m))
    basis = np.empty((n, m))
    rows = np.zeros((3, 6))  # powers, first and second derivatives of one sample
    for r in range(n):
        s = min(max(t[r] / T, 0.0), 1.0)
        for k in range(6):
            rows[0, k] = s ** exponents[k]
        landed = t[r] > T
        for k in range(1, 6):
            rows[1, k] = 0.0 if landed else k * rows[0, k - 1] / T
        for k in range(2, 6):
            rows[2, k] = 0.0 if landed else (k * (k - 1)) * rows[0, k - 2] / T2
        for j in range(m):
            p = rows[j]
            free[r, 0, j] = _row_times(p, c, 0, n == 1)
            free[r, 1, j] = _row_times(p, c, 1, n == 1)
            if n == 1:
                basis[r, j] = (p[3] * 10.0 + p[4] * -15.0) + p[5] * 6.0
            else:
                basis[r, j] = fma(p[4], -15.0, p[5] * 6.0) + p[3] * 10.0
    return free, basis
