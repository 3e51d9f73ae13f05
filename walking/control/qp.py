"""QP backends for the walking MPC: one persistent problem per plane.

Every backend solves the same soft-constrained QP

    minimize    1/2 x' H x + f' x + sum_soft (rho/2 s_i^2 + w s_i)
    subject to  lower_i - s_i <= a_i x <= upper_i + s_i,  s_i >= 0   (soft rows)
                lower_i <= a_i x <= upper_i                          (hard rows)

where ``H`` and the rows ``a_i`` are fixed for a walk and only ``f`` and the row
bounds change each cycle (rows that do not apply get infinite bounds). DAQP is
called through its own persistent ``daqp.Model``, which keeps the factorisation of
``H`` and handles soft rows natively (its penalty ``1/(2 rho_daqp) s^2 + w s`` is the
one above with ``rho_daqp = 1 / rho``); every other solver goes through
``qpsolvers`` (the common interface) with explicit slack variables and infinite
rows dropped. Both give the same minimiser.
"""

import warnings
from dataclasses import dataclass

import numpy as np
import qpsolvers

from walking.exceptions import SolverError

#: Bounds beyond this magnitude are "no bound" (DAQP's own convention is 1e30).
INFINITY = 1e30
#: Prefix that forces a solver through qpsolvers even where a faster path exists.
QPSOLVERS_PREFIX = "qpsolvers:"
_SOFT, _HARD = 8, 0  # DAQP constraint senses


def available_solvers() -> list[str]:
    """Names of the QP solvers usable here: every backend qpsolvers finds."""
    return sorted(set(qpsolvers.available_solvers))


def is_known_solver(name: str) -> bool:
    """Whether ``name`` selects an installed solver (``daqp`` or ``qpsolvers:daqp``)."""
    return name.removeprefix(QPSOLVERS_PREFIX) in available_solvers()


@dataclass(frozen=True)
class QpStructure:
    """The fixed part of the QP.

    Attributes:
        H: Hessian, of shape (n, n), positive definite.
        A: Constraint rows, of shape (m, n).
        soft: Which rows are soft, of shape (m,) bool.
        slack_weight: rho, quadratic penalty on a soft row's violation.
        slack_linear_weight: w, linear penalty on a soft row's violation.
    """

    H: np.ndarray
    A: np.ndarray
    soft: np.ndarray
    slack_weight: float
    slack_linear_weight: float


@dataclass(frozen=True)
class QpResult:
    """Outcome of one QP solve.

    Attributes:
        x: Primal solution, of shape (n,); NaN when not found.
        found: Whether the solver reported an optimal solution.
        iterations: Solver iterations, or -1 when the backend does not say.
    """

    x: np.ndarray
    found: bool
    iterations: int


class DaqpBackend:
    """A persistent DAQP workspace: ``H`` and ``A`` set up once, vectors updated.

    DAQP starts each solve from the last one's working set, so the workspace has a
    history. ``copy.deepcopy`` gives a workspace with the same history (a fresh
    DAQP model that solves the same problems in the same order), whose every
    later solution is bit for bit the original's: the C workspace itself cannot
    be copied. The problems solved are kept for that (a few MB over a trial).
    """

    name = "daqp"

    def __init__(self, qp: QpStructure):
        import daqp

        self._qp = qp
        self._model = daqp.Model()
        self._sense = np.where(qp.soft, _SOFT, _HARD).astype(np.int32)
        self._ready = False
        self._solved: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []

    def __deepcopy__(self, memo: dict) -> "DaqpBackend":
        twin = DaqpBackend(self._qp)
        for problem in self._solved:
            twin.solve(*problem)
        memo[id(self)] = twin
        return twin

    def solve(self, f: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> QpResult:
        """Solve with a new linear term and new row bounds."""
        self._solved.append((np.array(f, dtype=float), np.array(lower, dtype=float),
                             np.array(upper, dtype=float)))
        upper = np.minimum(upper, INFINITY)
        lower = np.maximum(lower, -INFINITY)
        if self._ready:
            self._model.update(f=f, bupper=upper, blower=lower)
        else:
            qp = self._qp
            flag, _ = self._model.setup(np.ascontiguousarray(qp.H), f,
                                        np.ascontiguousarray(qp.A), upper, lower,
                                        self._sense)
            if flag < 0:
                raise SolverError(f"DAQP setup failed with exit flag {flag}")
            if qp.soft.any():
                m = qp.soft.size
                rho = np.full(m, 1.0 / qp.slack_weight)
                w = np.full(m, qp.slack_linear_weight)
                self._model.soft_weights(rho_l=rho, rho_u=rho, w_l=w, w_u=w)
            self._ready = True
        x, _, exitflag, info = self._model.solve()
        found = exitflag > 0  # DAQP returns its last iterate even when it found none
        x = np.asarray(x) if found else np.full(self._qp.H.shape[0], np.nan)
        return QpResult(x=x, found=found, iterations=int(info["iterations"]))


class QpsolversBackend:
    """Any solver that ``qpsolvers`` knows, with explicit slacks for the soft rows."""

    def __init__(self, name: str, qp: QpStructure):
        if name not in qpsolvers.available_solvers:
            raise SolverError(
                f"QP solver {name!r} is not installed; available: {available_solvers()}"
            )
        self.name = name
        n, soft = qp.H.shape[0], np.flatnonzero(qp.soft)
        k = soft.size
        self._n, self._soft = n, soft
        self._H = np.block([[qp.H, np.zeros((n, k))],
                            [np.zeros((k, n)), qp.slack_weight * np.eye(k)]])
        self._f_slack = np.full(k, qp.slack_linear_weight)
        E = np.zeros((qp.A.shape[0], k))
        E[soft, np.arange(k)] = 1.0
        self._upper_rows = np.hstack([qp.A, -E])  # a x - s <= upper
        self._lower_rows = np.hstack([qp.A, E])  # a x + s >= lower
        self._lb = np.concatenate([np.full(n, -np.inf), np.zeros(k)])

    def solve(self, f: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> QpResult:
        """Solve with a new linear term and new row bounds (infinite rows dropped)."""
        has_upper, has_lower = upper < INFINITY, lower > -INFINITY
        G = np.vstack([self._upper_rows[has_upper], -self._lower_rows[has_lower]])
        h = np.concatenate([upper[has_upper], -lower[has_lower]])
        problem = qpsolvers.Problem(self._H, np.concatenate([f, self._f_slack]), G, h,
                                    lb=self._lb)
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")  # dense-to-sparse conversion notices
                solution = qpsolvers.solve_problem(problem, solver=self.name)
        except Exception as error:  # a backend's own exception: keep it behind ours
            raise SolverError(f"{self.name} raised {type(error).__name__}: {error}") from error
        found = bool(solution.found) and solution.x is not None
        x = np.asarray(solution.x)[: self._n] if found else np.full(self._n, np.nan)
        return QpResult(x=x, found=found, iterations=-1)


def make_backend(name: str, qp: QpStructure) -> DaqpBackend | QpsolversBackend:
    """The backend for a solver name.

    ``"daqp"`` is DAQP's persistent model; any other name, or any name prefixed with
    ``"qpsolvers:"``, goes through qpsolvers.
    """
    if name == "daqp":
        return DaqpBackend(qp)
    return QpsolversBackend(name.removeprefix(QPSOLVERS_PREFIX), qp)
