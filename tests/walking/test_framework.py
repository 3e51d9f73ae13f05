"""Closed-loop test of one control cycle of Fig. 2: WalkingFramework on the model plant."""

import numpy as np
import pytest

from walking.framework import FrameworkSettings, Telemetry, WalkingFramework
from walking.models import LipmModel, ThreeMassModel
from walking.planning.footsteps import plan_straight_footsteps
from walking.planning.gait import FootGeometry, GaitPlan
from walking.planning.support import distance_outside
from walking.sim.model_plant import ModelPlant
from walking.state_machine import PhaseTimings, WalkState

DT = 0.02


def _plan():
    footsteps = plan_straight_footsteps(2, 0.2, 0.1)
    return footsteps, GaitPlan(footsteps, PhaseTimings(0.4, 0.6, 0.4), FootGeometry(),
                               0.9375, t_start=0.2)


@pytest.fixture(scope="module")
def walk():
    """The three-mass closed loop, noise-free, until half a second after the plan ends."""
    footsteps, plan = _plan()
    fw = WalkingFramework(ThreeMassModel(), plan, FrameworkSettings())
    plant = ModelPlant(ThreeMassModel())
    obs = plant.reset(fw.initial_plant_positions())
    observations, telemetry = [obs], []
    while obs.time < plan.end_time + 0.5:
        jerks, tel = fw.step(obs.time, obs.measured)
        assert jerks.shape == (2, 3)
        obs = plant.step(jerks.T, DT)
        observations.append(obs)
        telemetry.append(tel)
    return footsteps, plan, observations, telemetry


def test_true_zmp_stays_inside_the_support_polygon(walk):
    _, plan, observations, _ = walk
    worst = max(distance_outside(o.true_zmp, plan.support_polygon(o.time)) for o in observations)
    assert worst < 1e-3


def test_torso_ends_between_the_final_feet(walk):
    footsteps, _, observations, _ = walk
    middle = 0.5 * (footsteps[-1].position + footsteps[-2].position)
    np.testing.assert_allclose(observations[-1].true_positions[1], middle, atol=0.05)
    assert observations[-1].true_positions[1][0] > 0.35  # it walked: 0.4 m forward


def test_walk_visits_the_planned_phases(walk):
    _, plan, _, telemetry = walk
    states = [t.state for t in telemetry]
    runs = [s for k, s in enumerate(states) if k == 0 or s is not states[k - 1]]
    assert runs == [p.state for p in plan.phases]
    assert [t.step for t in telemetry][-1] == plan.n_steps - 1
    assert {t.stance_side for t in telemetry if t.state is WalkState.SINGLE_SUPPORT} == {0, 1}


def test_mpc_never_needs_the_slack_and_the_estimate_tracks_the_truth(walk):
    _, _, observations, telemetry = walk
    assert max(t.slack.max() for t in telemetry) < 1e-6
    for obs, tel in zip(observations, telemetry, strict=False):
        torso = tel.estimated_masses[1]
        np.testing.assert_allclose(torso, obs.true_positions[1], atol=5e-3)


def test_telemetry_shapes_three_mass(walk):
    _, _, _, telemetry = walk
    tel = telemetry[-1]
    assert isinstance(tel, Telemetry)
    n_p = FrameworkSettings().mpc.horizon
    shapes = dict(measured=(2, 4), estimate=(2, 9), references=(2, n_p, 3),
                  zmp_lower=(2, n_p), zmp_upper=(2, n_p), predicted_outputs=(2, n_p, 3),
                  first_input=(2, 3), mass_jerks=(2, 3), slack=(2,), iterations=(2,),
                  solve_time_s=(2,), zmp_reference=(2,), hip_reference=(2,),
                  estimated_zmp=(2,), estimated_masses=(3, 2))
    for name, shape in shapes.items():
        assert np.shape(getattr(tel, name)) == shape, name


def test_lipm_framework_telemetry_shapes():
    _, plan = _plan()
    fw = WalkingFramework(LipmModel.matching(ThreeMassModel().masses, ThreeMassModel().heights),
                          plan, FrameworkSettings())
    assert fw.measurement_matrix().shape == (2, 3)
    plant = ModelPlant(ThreeMassModel())
    start = fw.initial_plant_positions()
    assert start.shape == (3, 2)
    obs = plant.reset(start)
    for _ in range(15):
        jerks, tel = fw.step(obs.time, obs.measured)
        obs = plant.step(jerks.T, DT)
    n_p = FrameworkSettings().mpc.horizon
    assert tel.measured.shape == (2, 2) and tel.estimate.shape == (2, 3)
    assert tel.references.shape == (2, n_p, 1) and tel.predicted_outputs.shape == (2, n_p, 1)
    assert tel.first_input.shape == (2, 1) and tel.mass_jerks.shape == (2, 3)
    assert tel.estimated_masses.shape == (1, 2) and tel.slack.shape == (2,)


def test_initial_positions_and_measurement_matrix_three_mass():
    footsteps, plan = _plan()
    fw = WalkingFramework(ThreeMassModel(), plan, FrameworkSettings())
    start = fw.initial_plant_positions()
    hip = 0.5 * (footsteps[0].position + footsteps[1].position)
    left = footsteps[0] if footsteps[0].side.name == "LEFT" else footsteps[1]
    right = footsteps[1] if left is footsteps[0] else footsteps[0]
    np.testing.assert_allclose(start, [0.5 * (left.position + hip), hip,
                                       0.5 * (right.position + hip)])
    C = fw.measurement_matrix()
    assert C.shape == (4, 9)
    x = np.arange(9.0)
    np.testing.assert_allclose(C[:3] @ x, x[0::3])
    np.testing.assert_allclose(C[3], ThreeMassModel().C[2], rtol=1e-12)
