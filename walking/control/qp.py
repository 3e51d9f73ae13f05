"""QP backends for the walking MPC: one persistent problem per plane.

Every backend solves

    minimize    1/2 x' H x + f' x
    subject to  row_lower <= A x <= row_upper,   var_lower <= x <= var_upper

where ``H``, ``A`` and the variable bounds are fixed for a walk and only ``f`` and
the row bounds change each cycle (rows that do not apply get infinite bounds).
DAQP is called through its own persistent ``daqp.Model``, which keeps the
factorisation of ``H`` between cycles; any other solver that ``qpsolvers`` knows is
called through ``qpsolvers`` (the common interface), with infinite rows dropped.
"""

import warnings
from dataclasses import dataclass

import numpy as np
import qpsolvers

from walking.exceptions import SolverError

#: Bounds beyond this magnitude are "no bound" (DAQP's own convention is 1e30).
INFINITY = 1e30


def available_solvers() -> list[str]:
    """Names of the QP solvers usable here: every dense backend of qpsolvers."""
    return sorted(set(qpsolvers.available_solvers))


@dataclass(frozen=True)
class QpResult:
    """Outcome of one QP solve.

    Attributes:
        x: Primal solution, of shape (n_var,); NaN when not found.
        found: Whether the solver reported an optimal solution.
        iterations: Solver iterations, or -1 when the backend does not say.
    """

    x: np.ndarray
    found: bool
    iterations: int


class DaqpBackend:
    """A persistent DAQP workspace: ``H`` and ``A`` set up once, vectors updated."""

    name = "daqp"

    def __init__(self, H: np.ndarray, A: np.ndarray, var_lower: np.ndarray, var_upper: np.ndarray):
        import daqp

        self._n_bounds = var_lower.size
        self._model = daqp.Model()
        self._upper = np.concatenate([var_upper, np.zeros(A.shape[0])])
        self._lower = np.concatenate([var_lower, np.zeros(A.shape[0])])
        self._A = np.ascontiguousarray(A)
        self._H = np.ascontiguousarray(H)
        self._ready = False

    def solve(self, f: np.ndarray, row_lower: np.ndarray, row_upper: np.ndarray) -> QpResult:
        """Solve with a new linear term and new row bounds."""
        self._lower[self._n_bounds :] = np.maximum(row_lower, -INFINITY)
        self._upper[self._n_bounds :] = np.minimum(row_upper, INFINITY)
        if self._ready:
            self._model.update(f=f, bupper=self._upper, blower=self._lower)
        else:
            flag, _ = self._model.setup(self._H, f, self._A, self._upper, self._lower)
            if flag < 0:
                raise SolverError(f"DAQP setup failed with exit flag {flag}")
            self._ready = True
        x, _, exitflag, info = self._model.solve()
        return QpResult(x=np.asarray(x), found=exitflag > 0, iterations=int(info["iterations"]))


class QpsolversBackend:
    """Any solver that ``qpsolvers`` knows, called through ``qpsolvers.solve_problem``."""

    def __init__(
        self,
        name: str,
        H: np.ndarray,
        A: np.ndarray,
        var_lower: np.ndarray,
        var_upper: np.ndarray,
    ):
        if name not in qpsolvers.available_solvers:
            raise SolverError(
                f"QP solver {name!r} is not installed; available: {available_solvers()}"
            )
        self.name = name
        self._H, self._A = H, A
        self._lb = np.where(var_lower > -INFINITY, var_lower, -np.inf)
        self._ub = np.where(var_upper < INFINITY, var_upper, np.inf)

    def solve(self, f: np.ndarray, row_lower: np.ndarray, row_upper: np.ndarray) -> QpResult:
        """Solve with a new linear term and new row bounds (infinite rows dropped)."""
        upper = row_upper < INFINITY
        lower = row_lower > -INFINITY
        G = np.vstack([self._A[upper], -self._A[lower]])
        h = np.concatenate([row_upper[upper], -row_lower[lower]])
        problem = qpsolvers.Problem(self._H, f, G, h, lb=self._lb, ub=self._ub)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # dense-to-sparse conversion notices
            solution = qpsolvers.solve_problem(problem, solver=self.name)
        found = bool(solution.found) and solution.x is not None
        x = np.asarray(solution.x) if found else np.full(f.shape, np.nan)
        return QpResult(x=x, found=found, iterations=-1)


def make_backend(
    name: str, H: np.ndarray, A: np.ndarray, var_lower: np.ndarray, var_upper: np.ndarray
) -> DaqpBackend | QpsolversBackend:
    """The backend for a solver name: DAQP's persistent model, else qpsolvers."""
    if name == "daqp":
        return DaqpBackend(H, A, var_lower, var_upper)
    return QpsolversBackend(name, H, A, var_lower, var_upper)
