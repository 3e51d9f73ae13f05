"""Where the swing foot lands: the three-mass MPC's choice inside eq. (11)'s box.

In the paper's realization (Fig. 2) the swing-leg mass the MPC plans sets the swing
ankle. With the legs bound to the feet (``walking.models.bound_legs``) the swing
mass moves by half of what its foot moves, so the MPC's decision is the swing
foot's **landing correction** ``D`` (per plane) from its planned landing, and the
foot leaves the plan's swing by ``d(t)``: a minimum-jerk quintic from its present
correction ``(d, d', d'')`` to ``(D, 0, 0)`` at the planned landing time, so it
always lands at rest. ``d`` is linear in ``D``:

    d(t) = d_free(t) + D beta(t),

where ``d_free`` lands the foot on the plan (``D = 0``) from the present state and
``beta`` is the quintic ``10 s^3 - 15 s^4 + 6 s^5`` of the normalised time ``s``
(1 from the landing on: the foot stays where it landed). As in the paper's cost
(eq. 9), the legs' masses track their planned references over the whole
horizon: ``d / 2`` is the swing mass's deviation (``alpha_3``), and the stance
leg's, once the replan from the landing has moved its next footstep too, is
``alpha_2``'s. ``D`` is bounded by the box of eq. (11); :class:`SwingCorrection`
carries the commanded correction from cycle to cycle.
"""

from dataclasses import dataclass

import numpy as np

from walking.exceptions import ModelDefinitionError
from walking.robot.compiled import CompiledStage, same_bits

_EXPONENTS = np.arange(6)
_D1 = _EXPONENTS[1:]  # d/ds of s^k: k s^(k-1)
_D2 = _EXPONENTS[2:] * (_EXPONENTS[2:] - 1)
_BASIS = np.array([0.0, 0.0, 0.0, 10.0, -15.0, 6.0])  # 10 s^3 - 15 s^4 + 6 s^5
_POWERS = _EXPONENTS.astype(float)  # the kernel's exponents


def min_jerk(state: np.ndarray, duration: float, times: np.ndarray, derivatives: bool = True
             ) -> tuple[np.ndarray, np.ndarray]:
    """The quintic from ``state`` to ``(D, 0, 0)`` after ``duration``, split in ``D``.

    Args:
        state: Present ``(d, d', d'')`` per plane, (2, 3) [m, m/s, m/s^2].
        duration: Time left to the landing [s], positive.
        times: Sample times from now, (n,) [s]; beyond ``duration`` the foot rests.
        derivatives: With the velocity and acceleration (else the position alone,
            computed as with them).

    Returns:
        ``free`` (n, 2, 3): position, velocity and acceleration per plane when
        landing on ``D = 0``; ``basis`` (n, 3): what one metre of ``D`` adds to them.
        Without ``derivatives``, (n, 2, 1) and (n, 1).
    """
    if not duration > 0:
        raise ModelDefinitionError(f"the landing must lie ahead, got {duration} s")
    compiled = QUINTIC_STAGE()
    if compiled is None:
        return numpy_min_jerk(state, duration, times, derivatives)
    state = np.ascontiguousarray(np.asarray(state, dtype=float)[:, :3])
    times = np.ascontiguousarray(times, dtype=float)
    return compiled[0](state, float(duration), times, derivatives, _POWERS)


def numpy_min_jerk(state: np.ndarray, duration: float, times: np.ndarray,
                   derivatives: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """:func:`min_jerk` in numpy (the reference of its kernel), ``duration`` > 0."""
    T = float(duration)
    t = np.asarray(times, dtype=float)
    s = np.clip(t / T, 0.0, 1.0)
    # d(s) = sum_k c_k s^k; the first three fit the present state, the last three
    # land at rest on 0 (the free part) or rise from rest to 1 (the basis). The
    # coefficients per plane, on floats (the same operations as on arrays).
    T2 = T**2
    columns = [(p0, v0 * T, 0.5 * a0 * T2,
                -10 * p0 - 6 * v0 * T - 1.5 * a0 * T2,
                15 * p0 + 8 * v0 * T + 1.5 * a0 * T2,
                -6 * p0 - 3 * v0 * T - 0.5 * a0 * T2)
               for p0, v0, a0 in np.asarray(state, dtype=float)[:, :3].tolist()]
    c = np.array(columns).T.copy()  # (6, 2), C order like np.stack's
    powers = s[:, None] ** _EXPONENTS  # (n, 6)
    if not derivatives:
        return (powers @ c)[:, :, None], (powers @ _BASIS)[:, None]
    d1 = np.zeros_like(powers)
    d1[:, 1:] = _D1 * powers[:, :-1] / T
    d2 = np.zeros_like(powers)
    d2[:, 2:] = _D2 * powers[:, :-2] / T2
    rest = t > T  # landed: no more motion
    if rest.any():
        d1[rest], d2[rest] = 0.0, 0.0
    # np.stack's (C order, the same values), filled in place
    free = np.empty((t.size, 2, 3))
    basis = np.empty((t.size, 3))
    for j, derivative in enumerate((powers, d1, d2)):
        free[:, :, j] = derivative @ c
        basis[:, j] = derivative @ _BASIS
    return free, basis


def _load_kernel() -> tuple:
    """The compiled quintic (importing it compiles it); no tables."""
    from walking.control.landing_kernel import min_jerk_kernel
    return (min_jerk_kernel,)


def _same_as_numpy(compiled: tuple) -> bool:
    """Whether the kernel gives :func:`numpy_min_jerk`'s arrays to the last bit on
    400 random quintics: one to 80 samples (on the control grid and scattered,
    some past the landing), with and without the derivatives."""
    rng = np.random.default_rng(37)
    for n in range(400):
        size = 1 + n % 80
        state = rng.normal(0.0, 1.0, (2, 3)) * (0.05, 0.5, 5.0)
        duration = float(rng.uniform(0.02, 0.8))
        times = (np.sort(rng.uniform(0.0, 1.0, size)) if n % 2
                 else 0.02 * np.arange(size) + rng.uniform(0.0, 0.02))
        for derivatives in (True, False):
            expected = numpy_min_jerk(state, duration, times, derivatives)
            got = compiled[0](state, duration, times, derivatives, _POWERS)
            if not same_bits(expected, got):
                return False
    return True


#: The landing quintic's choice of path (:mod:`walking.robot.compiled`).
QUINTIC_STAGE = CompiledStage("landing quintic", _load_kernel, _same_as_numpy)


@dataclass(frozen=True)
class LandingDecision:
    """The landing correction as one more decision of a plane's QP.

    Attributes:
        samples: Horizon samples up to the planned landing, ``r`` (>= 1).
        zmp_gain: What one metre of ``D`` adds to the ZMP, less what it adds to the
            ZMP reference and its box, at each horizon sample, (N_p,) [m/m].
        leg_basis: What one metre of ``D`` adds to the (stance, swing) leg masses'
            deviations from their references, (2, N_p) [m/m].
        leg_free: Those deviations with ``D = 0``, (2, N_p) [m].
        lower: Lower bound of ``D`` (eq. 11) [m].
        upper: Upper bound of ``D`` [m].
    """

    samples: int
    zmp_gain: np.ndarray
    leg_basis: np.ndarray
    leg_free: np.ndarray
    lower: float
    upper: float


class SwingCorrection:
    """The commanded landing correction of the swing foot, both planes.

    ``state`` is ``(d, d', d'')`` per plane; :meth:`lift_off` zeroes it when a swing
    begins, :meth:`advance` moves it along the quintic to the chosen ``target``.
    """

    def __init__(self) -> None:
        self.state = np.zeros((2, 3))
        self.target = np.zeros(2)
        self.step: int | None = None  # the step whose swing this is

    def lift_off(self, step: int) -> None:
        """A new swing: the foot leaves from where the plan has it."""
        self.state[:] = 0.0
        self.target[:] = 0.0
        self.step = step

    def trajectory(self, remaining: float, times: np.ndarray, derivatives: bool = True
                   ) -> np.ndarray:
        """Correction, velocity and acceleration at ``times`` from now, (n, 2, 3)
        (without ``derivatives``: the correction alone, (n, 2, 1)), landing
        ``remaining`` seconds from now on the present target."""
        n = np.size(times)
        if remaining <= 0:
            out = np.zeros((n, 2, 3 if derivatives else 1))
            out[:, :, 0] = self.state[:, 0]
            return out
        free, basis = min_jerk(self.state, remaining, times, derivatives)
        return free + basis[:, None, :] * self.target[None, :, None]

    def advance(self, remaining: float, dt: float) -> None:
        """Move ``dt`` along the quintic to the target (the foot rests once landed)."""
        self.state = self.trajectory(remaining, np.array([dt]))[0]
