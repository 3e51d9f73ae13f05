"""The walking MPC of Sect. 6: condensed QP over eqs. (7)-(12), one per plane.

The decision vector of a plane is the ``N_c`` jerk moves ``z``. The ZMP bounds of
eq. (12) are soft rows, one per horizon sample, each with its own violation
``eps_j >= 0`` (eq. 10) penalised in the objective; a single slack shared by the
whole horizon would let one unavoidable violation (right after a push) relax the
support polygon everywhere else too. The swing-landing box of eq. (11) is hard.
The Hessian and the constraint rows depend only on the model and the settings, so
they are built once; each cycle only the linear term (from the estimated state and
the references) and the row bounds (the time-varying support polygon and landing
box) change.

A plane may also decide where its swing foot lands (the three-mass model on a
robot whose legs are bound to the feet, ``walking.control.landing``): one more
decision ``D``, bounded by eq. (11)'s box, whose effect on the ZMP and on the
swing mass depends only on how many samples remain to the landing. One QP per
such count is built on first use and kept (a few per count: the first step's and
the feet's differ), so the landing costs no more per cycle than the rest. Two
decisions pose the same QP when their gains agree within :data:`SAME_LANDING_ATOL`,
and the QP is then solved with the gains it was built from: from one step to the
next the control clock's float noise moves them by 1e-15 to 1e-9 (on the model
plant and on the humanoid), so an exact match never happened and every landing
built (and factorised) a QP of its own.
"""

import time
from dataclasses import dataclass, field

import numpy as np

from walking.control.condensed import condense
from walking.control.landing import LandingDecision
from walking.control.qp import QpStructure, make_backend
from walking.exceptions import SolverError, StateError
from walking.models.linear_model import LinearModel


@dataclass(frozen=True)
class MpcWeights:
    """The six gains of eq. (9): alpha_1..3 on the outputs, alpha_4..6 on the jerks.

    The LIPM's single jerk takes the torso's weight.
    """

    zmp: float = 20.0  # alpha_1 [1/m^2]
    stance: float = 20.0  # alpha_2 [1/m^2]
    swing: float = 20.0  # alpha_3 [1/m^2]
    stance_jerk: float = 0.1  # alpha_4 [s^6/m^2]
    torso_jerk: float = 0.1  # alpha_5 [s^6/m^2]
    swing_jerk: float = 0.1  # alpha_6 [s^6/m^2]

    def output_weight(self, name: str) -> float:
        """Weight of a model output by name ("zmp", "stance", "swing")."""
        return float(getattr(self, name))

    def jerk_weight(self, mass_name: str) -> float:
        """Weight of a mass's jerk by mass name ("stance", "torso", "swing", "com")."""
        return float(getattr(self, "torso_jerk" if mass_name == "com" else f"{mass_name}_jerk"))


@dataclass(frozen=True)
class MpcSettings:
    """Horizon, weights, softness and solver of the walking MPC (Table 1 defaults).

    Attributes:
        horizon: N_p, predicted samples.
        control_moves: N_c, free jerk moves spread over the horizon.
        weights: The gains of eq. (9).
        soft_zmp: Whether the ZMP constraint has a slack (eq. 10, ``eps >= 0``).
        slack_weight: Quadratic penalty on each slack in the QP objective [1/m^2].
        slack_linear_weight: Linear penalty on each slack [1/m]. The slacks are
            zero whenever the hard problem is feasible with constraint multipliers
            below this weight (an exact penalty); beyond it the QP trades a small
            violation for a large saving in the objective.
        solver: Name of the QP solver (``walking.control.qp.available_solvers``).
    """

    horizon: int = 80
    control_moves: int = 20
    weights: MpcWeights = field(default_factory=MpcWeights)
    soft_zmp: bool = True
    slack_weight: float = 1e6
    slack_linear_weight: float = 1e4
    solver: str = "daqp"


@dataclass(frozen=True)
class PlaneReferences:
    """References and time-varying bounds of one plane over the horizon.

    Attributes:
        outputs: Reference of each model output, of shape (N_p, p) [m], columns in
            the model's ``output_names`` order.
        zmp_lower: Lower ZMP bound per sample, of shape (N_p,) [m] (eq. 12).
        zmp_upper: Upper ZMP bound per sample, of shape (N_p,) [m].
        swing_lower: Lower bound on the swing-leg output per sample, of shape
            (N_p,) [m], ``-inf`` where it does not apply (eq. 11).
        swing_upper: Upper bound on the swing-leg output, likewise.
    """

    outputs: np.ndarray
    zmp_lower: np.ndarray
    zmp_upper: np.ndarray
    swing_lower: np.ndarray
    swing_upper: np.ndarray


@dataclass(frozen=True)
class MpcSolution:
    """The interpreted solution of one plane's QP.

    Attributes:
        jerks: The N_c jerk moves, of shape (N_c, m) [m/s^3].
        first_input: The move applied now, of shape (m,) [m/s^3].
        predicted_outputs: Outputs over the horizon, of shape (N_p, p) [m].
        predicted_states: States over the horizon, of shape (N_p, n); None when
            the MPC does not predict them (``WalkingMpc.predict_states``).
        slack: The largest ZMP-constraint slack over the horizon [m] (0 for hard
            constraints).
        found: Whether the solver reported an optimal solution.
        iterations: Solver iterations (-1 when unknown).
        solve_time_s: Wall time of building the vectors and solving [s].
        landing: The swing foot's landing correction ``D`` chosen [m], or None
            when the plane decided none.
    """

    jerks: np.ndarray
    first_input: np.ndarray
    predicted_outputs: np.ndarray
    predicted_states: np.ndarray | None
    slack: float
    found: bool
    iterations: int
    solve_time_s: float
    landing: float | None = None


def _appended(a: np.ndarray, value: float) -> np.ndarray:
    """``np.append(a, value)`` for a 1-D ``a`` and a number."""
    out = np.empty(a.size + 1)
    out[:-1] = a
    out[-1] = value
    return out


#: Two landing decisions pose the same QP when their gains (of order one, [m/m])
#: agree within this: far below any physical effect (a nanometre per centimetre of
#: landing correction), far above the float noise of the control clock.
SAME_LANDING_ATOL = 1e-8

#: At most this many landing QPs are kept per plane and sample count.
LANDING_QPS_PER_COUNT = 4


def _close(a: np.ndarray, b: np.ndarray) -> bool:
    """Same shape and every element within :data:`SAME_LANDING_ATOL`."""
    return a.shape == b.shape and float(np.abs(a - b).max()) <= SAME_LANDING_ATOL


def _same_landing(a: LandingDecision, b: LandingDecision) -> bool:
    """Whether two landing decisions pose the same QP (its Hessian and rows)."""
    return _close(a.zmp_gain, b.zmp_gain) and _close(a.leg_basis, b.leg_basis)


class WalkingMpc:
    """Condensed MPC of a jerk-driven linear model, both planes, one QP each.

    Attributes:
        predict_states: Whether solutions carry the predicted states (a caller
            that reads only the inputs and outputs may turn it off: the states
            are then not computed).
    """

    predict_states: bool = True

    def __init__(self, model: LinearModel, dt: float, settings: MpcSettings):
        """Condense the model and set up one persistent QP per plane.

        Args:
            model: The three-mass model or the LIPM.
            dt: Control period T_s [s].
            settings: Horizon, weights, softness, solver.
        """
        self.model = model
        self.settings = settings
        self.discrete = model.discretize(dt)
        s = settings
        self.prediction = pred = condense(self.discrete, s.horizon, s.control_moves)
        p = len(model.output_names)
        self._p = p
        self._zmp = model.output_names.index("zmp")
        self._swing = (
            model.output_names.index("swing") if "swing" in model.output_names else None
        )
        w_y = np.tile([s.weights.output_weight(o) for o in model.output_names], s.horizon)
        block_len = np.bincount(pred.blocks, minlength=s.control_moves)
        w_u = np.kron(block_len, [s.weights.jerk_weight(n) for n in model.mass_names])
        Theta_w = pred.Theta.T * w_y  # (N_c m, N_p p)
        H_z = Theta_w @ pred.Theta + np.diag(w_u)
        self._F_x = Theta_w @ pred.Psi  # f = F_x x0 - F_r r
        self._F_r = Theta_w
        self._unconstrained_gain = np.linalg.solve(H_z, Theta_w)  # z* = -K (Psi x0 - r)

        Theta_zmp = pred.Theta[pred.output_rows(self._zmp, p)]  # (N_p, N_c m)
        rows, soft = [Theta_zmp], [np.full(s.horizon, s.soft_zmp)]
        if self._swing is not None:
            rows.append(pred.Theta[pred.output_rows(self._swing, p)])
            soft.append(np.zeros(s.horizon, dtype=bool))
        self._n_zmp_rows = s.horizon
        self._rows = np.vstack(rows)  # (n_rows, N_c m)
        self._H = H_z
        qp = QpStructure(H=H_z, A=self._rows, soft=np.concatenate(soft),
                         slack_weight=s.slack_weight,
                         slack_linear_weight=s.slack_linear_weight)
        self._backends = [make_backend(s.solver, qp) for _ in range(2)]
        # (plane, samples to the landing) -> (decision, backend, QP structure)
        # per (plane, samples): the decisions whose QPs were built, with them
        self._landing_qps: dict[tuple[int, int],
                                list[tuple[LandingDecision, object, QpStructure]]] = {}
        self._landing_template: tuple[np.ndarray, ...] | None = None
        # With the ZMP the only output, its rows are Theta itself: the forced outputs
        # are the forced ZMP (the same product of the same matrix).
        self._outputs_are_zmp = p == 1 and np.array_equal(self._rows, pred.Theta)
        self._zmp_weight = s.weights.zmp
        self._leg_weights = np.array([s.weights.stance, s.weights.swing])

    def _check_state(self, x0: np.ndarray) -> np.ndarray:
        x0 = np.asarray(x0, dtype=float)
        if x0.shape != (self.model.state_dim,) or not np.isfinite(x0).all():
            raise StateError(
                f"state must be finite of shape ({self.model.state_dim},), "
                f"got shape {x0.shape}"
            )
        return x0

    def unconstrained(self, x0: np.ndarray, references: PlaneReferences) -> np.ndarray:
        """The closed-form minimiser without constraints: the jerk moves (N_c, m)."""
        x0 = self._check_state(x0)
        error = self.prediction.Psi @ x0 - references.outputs.ravel()
        return -(self._unconstrained_gain @ error).reshape(-1, self.model.input_dim)

    def solve(self, plane: int, x0: np.ndarray, references: PlaneReferences,
              landing: LandingDecision | None = None) -> MpcSolution:
        """Solve one plane's QP from its estimated state.

        Args:
            plane: 0 for sagittal (x), 1 for frontal (y).
            x0: Estimated state, of shape (n,).
            references: References and bounds over the horizon.
            landing: The swing foot's landing as one more decision (models whose
                only output is the ZMP), or None.

        Raises:
            StateError: If ``x0`` has the wrong shape or is not finite.
            SolverError: If the solver reports no solution.
        """
        start = time.perf_counter()
        x0 = self._check_state(x0)
        pred, p = self.prediction, self._p
        f = self._F_x @ x0 - self._F_r @ references.outputs.ravel()
        free = pred.Psi @ x0  # (N_p p,)
        zmp_free = free[self._zmp :: p]
        lower = references.zmp_lower - zmp_free
        upper = references.zmp_upper - zmp_free
        if self._swing is not None:
            swing_free = free[self._swing :: p]
            lower = np.concatenate([lower, references.swing_lower - swing_free])
            upper = np.concatenate([upper, references.swing_upper - swing_free])
        if landing is None:
            backend = self._backends[plane]
        else:
            backend, posed = self._landing_backend(plane, landing)
            gain = posed.zmp_gain  # the gains the QP was built from
            # the QP's rows and linear term with D's appended (np.append, preallocated)
            f = _appended(f, self._zmp_weight * gain @ (zmp_free - references.outputs[:, 0])
                          + self._leg_weights @ np.sum(posed.leg_basis * landing.leg_free,
                                                       axis=1))
            lower = _appended(lower, landing.lower)
            upper = _appended(upper, landing.upper)
        result = backend.solve(f, lower, upper)
        if not result.found:
            raise SolverError(f"{backend.name} found no solution for plane {plane}")
        n = self._rows.shape[1]
        z, chosen = result.x[:n], (float(result.x[n]) if landing is not None else None)
        forced = self._rows[: self._n_zmp_rows] @ z
        outputs = (free + (forced if self._outputs_are_zmp else pred.Theta @ z)).reshape(-1, p)
        if landing is not None:
            moved = gain * chosen
            forced = forced + moved
            outputs[:, self._zmp] += moved
        violation = np.maximum(forced - upper[: self._n_zmp_rows],
                               lower[: self._n_zmp_rows] - forced)
        states = ((pred.Phi @ x0 + pred.Gamma @ z).reshape(-1, self.model.state_dim)
                  if self.predict_states else None)
        jerks = z.reshape(-1, self.model.input_dim)
        return MpcSolution(
            jerks=jerks,
            first_input=jerks[0].copy(),
            predicted_outputs=outputs,
            predicted_states=states,
            slack=(float(np.maximum.reduce(violation, initial=0.0))  # np.max(.., initial=0)
                   if self.settings.soft_zmp else 0.0),
            found=True,
            iterations=result.iterations,
            solve_time_s=time.perf_counter() - start,
            landing=chosen,
        )

    def _landing_backend(self, plane: int, landing: LandingDecision
                         ) -> tuple[object, LandingDecision]:
        """The QP with the landing decision for this many samples to go (built once
        per gains, :func:`_same_landing`), and the decision it was built from.

        The decision vector is the jerk moves and ``D``. ``D`` adds its column to
        the ZMP rows, the legs' weighted deviations from their references, and one
        hard row for eq. (11)'s box.
        """
        if self.model.output_names != ("zmp",):
            raise SolverError("a landing decision needs a model whose only output is the ZMP")
        kept = self._landing_qps.setdefault((plane, landing.samples), [])
        for posed, backend, _ in kept:
            if _same_landing(posed, landing):
                return backend, posed
        s, w = self.settings, self.settings.weights
        for posed, _, qp in self._landing_qps.get((1 - plane, landing.samples), ()):
            if _same_landing(posed, landing):  # the other plane's QP, built from the
                backend = make_backend(s.solver, qp)  # same gains (both planes share them)
                self._keep(kept, (posed, backend, qp))
                return backend, posed
        g, b = landing.zmp_gain, landing.leg_basis
        theta = self._rows[: self._n_zmp_rows]  # the ZMP rows, (N_p, N_c m)
        n = theta.shape[1]
        if self._landing_template is None:  # what every landing QP has in common
            H = np.zeros((n + 1, n + 1))
            H[:n, :n] = self._H
            rows = np.zeros((self._rows.shape[0] + 1, n + 1))
            rows[:-1, :n] = self._rows
            rows[-1, n] = 1.0
            soft = np.zeros(rows.shape[0], dtype=bool)
            soft[: self._n_zmp_rows] = s.soft_zmp
            soft.setflags(write=False)
            self._landing_template = H, rows, soft
        H, rows = (a.copy() for a in self._landing_template[:2])
        soft = self._landing_template[2]
        H[:n, n] = H[n, :n] = w.zmp * theta.T @ g
        H[n, n] = w.zmp * g @ g + w.stance * b[0] @ b[0] + w.swing * b[1] @ b[1]
        rows[: self._n_zmp_rows, n] = g
        qp = QpStructure(H=H, A=rows, soft=soft, slack_weight=s.slack_weight,
                         slack_linear_weight=s.slack_linear_weight)
        backend = make_backend(s.solver, qp)
        self._keep(kept, (landing, backend, qp))
        return backend, landing

    @staticmethod
    def _keep(kept: list, entry: tuple) -> None:
        """Keep a built landing QP, the oldest dropped past the limit."""
        kept.append(entry)
        del kept[:-LANDING_QPS_PER_COUNT]
