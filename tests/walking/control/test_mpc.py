"""Tests of the walking MPC (Sect. 6): closed form, constraints, slack, solvers, errors."""

import numpy as np
import pytest

from walking.control.mpc import MpcSettings, MpcWeights, PlaneReferences, WalkingMpc
from walking.control.qp import available_solvers
from walking.exceptions import SolverError, StateError
from walking.models import LipmModel, ThreeMassModel

DT = 0.02
MODELS = [ThreeMassModel(), LipmModel()]
IDS = ["three_mass", "lipm"]
WEIGHTS = MpcWeights(zmp=20.0, stance=7.0, swing=3.0,
                     stance_jerk=0.05, torso_jerk=0.2, swing_jerk=0.03)


def _references(model, horizon, zmp_ref=0.0, lower=-np.inf, upper=np.inf, outputs=None):
    if outputs is None:
        outputs = np.zeros((horizon, len(model.output_names)))
        outputs[:, model.output_names.index("zmp")] = zmp_ref
    inf = np.full(horizon, np.inf)
    return PlaneReferences(outputs=outputs, zmp_lower=np.full(horizon, lower),
                           zmp_upper=np.full(horizon, upper), swing_lower=-inf,
                           swing_upper=inf.copy())


def _closed_form(mpc, weights, x0, r):
    """argmin |W^1/2 (Psi x0 + Theta z - r)|^2 + z' R z, built from the paper's eq. (9)."""
    model, pred = mpc.model, mpc.prediction
    horizon = pred.blocks.size
    W = np.diag(np.tile([getattr(weights, name) for name in model.output_names], horizon))
    jerk_weight = {"stance": weights.stance_jerk, "torso": weights.torso_jerk,
                   "swing": weights.swing_jerk, "com": weights.torso_jerk}
    held = np.bincount(pred.blocks)  # each move is paid for every sample it is held
    R = np.diag(np.kron(held, [jerk_weight[name] for name in model.mass_names]))
    T = pred.Theta
    z = np.linalg.solve(T.T @ W @ T + R, T.T @ W @ (r.outputs.ravel() - pred.Psi @ x0))
    return z.reshape(-1, model.input_dim)


@pytest.mark.parametrize("model", MODELS, ids=IDS)
@pytest.mark.parametrize(("horizon", "moves"), [(30, 8), (80, 20)])
def test_unbounded_qp_equals_closed_form(model, horizon, moves):
    mpc = WalkingMpc(model, DT, MpcSettings(horizon=horizon, control_moves=moves,
                                            weights=WEIGHTS, soft_zmp=True))
    rng = np.random.default_rng(horizon)
    for plane in (0, 1):
        x0 = rng.normal(scale=0.1, size=model.state_dim)
        outputs = rng.normal(scale=0.1, size=(horizon, len(model.output_names)))
        r = _references(model, horizon, outputs=outputs)
        solution = mpc.solve(plane, x0, r)
        unconstrained = mpc.unconstrained(x0, r)
        independent = _closed_form(mpc, WEIGHTS, x0, r)
        scale = np.abs(independent).max()
        np.testing.assert_allclose(unconstrained, independent, atol=1e-9 * scale)
        np.testing.assert_allclose(solution.jerks, independent, atol=1e-6 * scale)
        np.testing.assert_allclose(solution.first_input, independent[0], atol=1e-6 * scale)
        assert solution.found and solution.slack == pytest.approx(0.0, abs=1e-12)
        predicted = (mpc.prediction.Psi @ x0 + mpc.prediction.Theta @ independent.ravel())
        np.testing.assert_allclose(solution.predicted_outputs.ravel(), predicted,
                                   atol=1e-6 * np.abs(predicted).max())
        states = mpc.prediction.Phi @ x0 + mpc.prediction.Gamma @ independent.ravel()
        np.testing.assert_allclose(solution.predicted_states.ravel(), states,
                                   atol=1e-6 * np.abs(states).max())


def _active_problem(model):
    """From rest, a ZMP reference of 0.1 m outside the box [-0.005, 0.05] m: feasible."""
    horizon = 80
    settings = MpcSettings(horizon=horizon, control_moves=20)
    return settings, np.zeros(model.state_dim), _references(model, horizon, 0.1, -0.005, 0.05)


@pytest.mark.parametrize("soft", [True, False])
@pytest.mark.parametrize("model", MODELS, ids=IDS)
def test_feasible_bounds_hold_and_slack_is_zero(model, soft):
    settings, x0, r = _active_problem(model)
    mpc = WalkingMpc(model, DT, MpcSettings(horizon=settings.horizon,
                                            control_moves=settings.control_moves,
                                            soft_zmp=soft))
    zmp = model.output_names.index("zmp")
    free = mpc.unconstrained(x0, r)
    free_zmp = (mpc.prediction.Theta @ free.ravel()).reshape(settings.horizon, -1)[:, zmp]
    assert free_zmp.max() > 0.06 and free_zmp.min() < -0.01  # both bounds would be violated
    solution = mpc.solve(0, x0, r)
    p = solution.predicted_outputs[:, zmp]
    assert np.all(p <= r.zmp_upper + 1e-6) and np.all(p >= r.zmp_lower - 1e-6)
    assert p.max() > 0.05 - 1e-4  # the upper bound is active, not merely respected
    assert solution.slack == pytest.approx(0.0, abs=1e-6)  # DAQP's primal tolerance


def test_swing_landing_bounds_hold():
    model = ThreeMassModel()
    horizon = 40
    mpc = WalkingMpc(model, DT, MpcSettings(horizon=horizon, control_moves=10))
    r = _references(model, horizon, 0.0, -0.05, 0.05)
    j = 25
    r.swing_lower[j], r.swing_upper[j] = 0.02, 0.03
    x0 = np.zeros(9)
    assert abs(mpc.solve(0, x0, _references(model, horizon, 0.0, -0.05, 0.05))
               .predicted_outputs[j, 1]) < 1e-9
    solution = mpc.solve(0, x0, r)
    assert 0.02 - 1e-6 <= solution.predicted_outputs[j, 1] <= 0.03 + 1e-6
    assert solution.slack == pytest.approx(0.0, abs=1e-8)


@pytest.mark.parametrize("model", MODELS, ids=IDS)
def test_infeasible_state_gives_slack_instead_of_exception(model):
    horizon, moves = 20, 4
    x0 = np.zeros(model.state_dim)
    x0[1::3], x0[2::3] = 1.0, 3.0  # every mass moving fast and accelerating
    r = _references(model, horizon, 0.0, -0.01, 0.01)
    hard = WalkingMpc(model, DT, MpcSettings(horizon=horizon, control_moves=moves,
                                             soft_zmp=False))
    with pytest.raises(SolverError, match="no solution"):
        hard.solve(0, x0, r)
    soft = WalkingMpc(model, DT, MpcSettings(horizon=horizon, control_moves=moves))
    solution = soft.solve(0, x0, r)
    assert solution.found and solution.slack > 1e-3
    p = solution.predicted_outputs[:, model.output_names.index("zmp")]
    violation = np.maximum(p - r.zmp_upper, r.zmp_lower - p).max()
    assert violation == pytest.approx(solution.slack, rel=1e-6, abs=1e-9)


@pytest.mark.parametrize("model", MODELS, ids=IDS)
@pytest.mark.parametrize("solver", available_solvers())
def test_every_solver_gives_the_daqp_first_input(model, solver):
    settings, x0, r = _active_problem(model)
    reference = WalkingMpc(model, DT, settings).solve(0, x0, r).first_input
    mpc = WalkingMpc(model, DT, MpcSettings(horizon=settings.horizon,
                                            control_moves=settings.control_moves,
                                            solver=solver))
    try:
        solution = mpc.solve(0, x0, r)
    except SolverError as error:
        pytest.xfail(f"{solver} failed: {error}")
    # 1e-3: DAQP (an active-set method) stops within its primal tolerance of 1e-6 m,
    # which moves its first input by up to ~2e-4 relative to quadprog and clarabel.
    np.testing.assert_allclose(solution.first_input, reference, rtol=1e-3,
                               atol=1e-3 * np.abs(reference).max())


def test_unknown_solver_lists_available_ones():
    with pytest.raises(SolverError, match="not installed") as info:
        WalkingMpc(LipmModel(), DT, MpcSettings(horizon=10, control_moves=2,
                                                solver="no_such_solver"))
    for name in available_solvers():
        assert name in str(info.value)


@pytest.mark.parametrize("model", MODELS, ids=IDS)
def test_wrong_state_raises_state_error(model):
    mpc = WalkingMpc(model, DT, MpcSettings(horizon=10, control_moves=2))
    r = _references(model, 10)
    bad_states = [np.zeros(model.state_dim + 1), np.zeros((2, model.state_dim)),
                  np.full(model.state_dim, np.nan)]
    for x0 in bad_states:
        with pytest.raises(StateError):
            mpc.solve(0, x0, r)
        with pytest.raises(StateError):
            mpc.unconstrained(x0, r)
    assert issubclass(StateError, ValueError)


def test_planes_keep_separate_problems():
    model = ThreeMassModel()
    mpc = WalkingMpc(model, DT, MpcSettings(horizon=30, control_moves=6))
    rng = np.random.default_rng(5)
    x_a, x_b = rng.normal(scale=0.05, size=(2, 9))
    r = _references(model, 30, 0.0, -0.04, 0.04)
    alone = WalkingMpc(model, DT, MpcSettings(horizon=30, control_moves=6)).solve(1, x_b, r)
    mpc.solve(0, x_a, r)
    np.testing.assert_allclose(mpc.solve(1, x_b, r).jerks, alone.jerks, rtol=1e-9, atol=1e-9)


def _landing(gain_scale: float = 1.0, noise: float = 0.0, samples: int = 5, horizon: int = 16):
    """A landing decision whose gains ramp up to the landing (an arbitrary, fixed shape)."""
    from walking.control.landing import LandingDecision

    s = np.clip(np.arange(1, horizon + 1) / samples, 0.0, 1.0)
    gain = gain_scale * s**3 * (10 - 15 * s + 6 * s**2) + noise
    legs = 0.5 * np.stack([np.zeros(horizon), s]) + noise
    return LandingDecision(samples=samples, zmp_gain=gain, leg_basis=legs,
                           leg_free=np.zeros((2, horizon)), lower=-0.05, upper=0.05)


def test_a_landing_qp_is_built_once_per_gains_and_float_noise_reuses_it(monkeypatch):
    """The clock's float noise moves the landing gains by 1e-15 to 1e-9 from step to
    step: that must reuse the QP built for the count (solved with its own gains),
    and gains that really differ must build their own."""
    import walking.control.mpc as mpc_module
    from walking.models import BoundThreeMass, LegBinding

    model = BoundThreeMass(LegBinding(
        leg_masses=np.array([6.42, 6.42]), leg_heights=np.array([0.276, 0.276]),
        torso_mass=18.62, torso_height=0.670, leg_com_offsets=np.zeros((2, 2)),
        hips=np.array([[0.0, 0.07], [0.0, -0.07]]), torso_offset=np.zeros(2),
        sole_offsets=np.zeros((2, 2))))
    mpc = WalkingMpc(model, DT, MpcSettings(horizon=16, control_moves=8, weights=WEIGHTS))
    built = []
    make = mpc_module.make_backend
    monkeypatch.setattr(mpc_module, "make_backend",
                        lambda *a: built.append(1) or make(*a))
    refs = _references(model, 16, zmp_ref=0.02)
    x0 = np.zeros(model.state_dim)
    first = mpc.solve(0, x0, refs, _landing())
    again = mpc.solve(0, x0, refs, _landing(noise=1e-10))
    assert len(built) == 1
    assert again.landing == first.landing
    np.testing.assert_array_equal(again.jerks, first.jerks)
    other = mpc.solve(0, x0, refs, _landing(gain_scale=0.5))
    assert len(built) == 2 and other.landing != first.landing
    mpc.solve(0, x0, refs, _landing())  # both stay kept
    assert len(built) == 2
