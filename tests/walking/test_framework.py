"""Closed-loop tests of one control cycle of Fig. 2: WalkingFramework on the model plant,
for every model."""

import numpy as np
import pytest

from walking.control.follower import ReferenceFollower
from walking.exceptions import PlanningError
from walking.framework import (
    LANDING_MIN_SAMPLES,
    FrameworkSettings,
    PlantCommand,
    Telemetry,
    WalkingFramework,
)
from walking.models import BoundThreeMass, LegBinding, LipmModel, ThreeMassModel
from walking.planning.footsteps import plan_straight_footsteps
from walking.planning.gait import FootGeometry, GaitPlan
from walking.planning.support import distance_outside, inner_box
from walking.sim.model_plant import ModelPlant
from walking.state_machine import PhaseTimings, WalkState

DT = 0.02
PLANT = ThreeMassModel()
BINDING = LegBinding(np.array([15.0, 15.0]), np.array([0.5, 0.5]), 50.0, 1.2)
MODELS = {
    "lipm": (LipmModel.matching(PLANT.masses, PLANT.heights), False),
    "three_mass": (BoundThreeMass(BINDING), True),
    "three_mass_prescribed": (BoundThreeMass(BINDING), False),
    "three_mass_free_legs": (ThreeMassModel(), False),
}


def _plan(steps: int = 2, length: float = 0.1):
    footsteps = plan_straight_footsteps(steps, length, 0.1)
    return footsteps, GaitPlan(footsteps, PhaseTimings(0.4, 0.6, 0.4), FootGeometry(),
                               0.9375, t_start=0.2)


def _walk(name: str, steps: int = 2, length: float = 0.1, spy=None):
    """A noise-free closed loop until half a second after the plan ends."""
    model, decide = MODELS[name]
    footsteps, plan = _plan(steps, length)
    fw = WalkingFramework(model, plan, FrameworkSettings(), decide_landing=decide)
    if spy is not None:
        spy(fw)
    plant = ModelPlant(PLANT)
    obs = plant.reset(fw.initial_plant_positions())
    observations, telemetry = [obs], []
    while obs.time < plan.end_time + 0.5:
        jerks, tel = fw.step(obs.time, obs.measured)
        assert jerks.shape == (2, 3)
        obs = plant.step(jerks.T, DT)
        observations.append(obs)
        telemetry.append(tel)
    return footsteps, fw, observations, telemetry


@pytest.fixture(scope="module", params=list(MODELS))
def walk(request):
    return request.param, *_walk(request.param)


def test_true_zmp_stays_inside_the_support_polygon(walk):
    name, _, fw, observations, _ = walk
    worst = max(distance_outside(o.true_zmp, fw.plan.support_polygon(o.time))
                for o in observations)
    assert worst < (0.015 if name == "lipm" else 1e-3)  # the LIPM misses the legs


def test_torso_ends_between_the_final_feet(walk):
    _, footsteps, _, observations, _ = walk
    middle = 0.5 * (footsteps[-1].position + footsteps[-2].position)
    np.testing.assert_allclose(observations[-1].true_positions[1], middle, atol=0.05)
    assert observations[-1].true_positions[1][0] > 0.15  # it walked: 0.2 m forward


def test_walk_visits_the_planned_phases(walk):
    _, _, fw, _, telemetry = walk
    states = [t.state for t in telemetry]
    runs = [s for k, s in enumerate(states) if k == 0 or s is not states[k - 1]]
    assert runs == [p.state for p in fw.plan.phases]
    assert [t.step for t in telemetry][-1] == fw.plan.n_steps - 1
    assert {t.stance_side for t in telemetry if t.state is WalkState.SINGLE_SUPPORT} == {0, 1}


def test_the_estimate_tracks_the_truth(walk):
    name, _, _, observations, telemetry = walk
    for obs, tel in zip(observations, telemetry, strict=False):
        if name == "lipm":  # its one mass is the COM
            truth = PLANT.masses @ obs.true_positions / PLANT.total_mass
            np.testing.assert_allclose(tel.estimated_masses[0], truth, atol=0.02)
        else:
            np.testing.assert_allclose(tel.estimated_masses, obs.true_positions, atol=5e-3)


def test_telemetry_shapes(walk):
    name, _, fw, _, telemetry = walk
    tel = telemetry[-1]
    assert isinstance(tel, Telemetry)
    n_p, n = FrameworkSettings().mpc.horizon, fw.model.state_dim
    p, m = len(fw.model.output_names), fw.model.input_dim
    shapes = dict(estimate=(2, n), references=(2, n_p, p), zmp_lower=(2, n_p),
                  predicted_outputs=(2, n_p, p), first_input=(2, m), mass_jerks=(2, 3),
                  slack=(2,), zmp_reference=(2,), estimated_zmp=(2,), zmp_offset=(2,),
                  landing_correction=(2,),
                  estimated_masses=(1, 2) if name == "lipm" else (3, 2))
    for key, shape in shapes.items():
        assert np.shape(getattr(tel, key)) == shape, key


@pytest.mark.parametrize("name", ["lipm", "three_mass", "three_mass_prescribed"])
def test_every_models_legs_take_the_same_kinematic_actuation(name):
    """Unless the plant's legs are free, every model's legs follow one rule: each
    mass midway between its commanded foot and the torso the MPC predicts, through
    the same follower; only the torso's jerk is the model's."""
    seen = []

    def spy(fw):
        original = fw.command.command
        follower = ReferenceFollower(DT)
        legs = fw.command._legs.copy()

        def command(cycle):
            nonlocal legs
            jerks, sent = original(cycle)
            t = fw.model.torso_index
            torso = np.stack([s.predicted_states[:, 3 * t] for s in cycle.solutions])
            expected = follower.jerk(legs, 0.5 * (np.moveaxis(cycle.feet, 0, -1) + torso))
            legs = follower.step(legs, expected)
            seen.append((jerks, expected, cycle.first_input[:, t]))
            return jerks, sent

        fw.command.command = command

    _walk(name, steps=1, spy=spy)
    assert len(seen) > 50
    for jerks, expected, torso in seen:
        np.testing.assert_allclose(jerks[:, [0, 2]], expected.T, atol=1e-12)
        np.testing.assert_allclose(jerks[:, 1], torso, atol=1e-12)


def test_free_legs_take_the_free_models_own_jerks():
    model = ThreeMassModel()
    _, plan = _plan()
    command = PlantCommand(model, plan, DT)
    assert command.free_legs
    fw = WalkingFramework(model, plan, FrameworkSettings())
    plant = ModelPlant(PLANT)
    obs = plant.reset(fw.initial_plant_positions())
    for _ in range(60):
        jerks, tel = fw.step(obs.time, obs.measured)
        order = [0, 1, 2] if tel.stance_side == 0 else [2, 1, 0]
        np.testing.assert_allclose(jerks, tel.first_input[:, order])
        obs = plant.step(jerks.T, DT)


def test_three_mass_lands_the_swing_foot_inside_the_box_and_replans_from_it():
    """The paper's realization decides each landing inside eq. (11)'s box (the foot's
    centre on its planned footprint); at touchdown the plan's footstep moves there
    and the later footholds stay."""
    landings = []

    def spy(fw):
        original = fw._land
        planned = list(fw.plan.footsteps)

        def land(time):
            before = list(fw.plan.footsteps)
            target = fw._swing.state[:, 0].copy()
            original(time)
            after = fw.plan.footsteps
            changed = [k for k, (a, b) in enumerate(zip(before, after, strict=True)) if a != b]
            if changed:
                landings.append((changed, target, planned[changed[0]], after[changed[0]]))

        fw._land = land

    _, fw, _, telemetry = _walk("three_mass", steps=4, length=0.8)
    assert any(np.any(t.landing_correction) for t in telemetry)
    _walk("three_mass", steps=4, length=0.8, spy=spy)
    assert landings, "the MPC moved no landing on the 0.8 m walk"
    foot = FootGeometry()
    for changed, target, planned, landed in landings:
        assert len(changed) == 1  # only the landed footstep moves
        box = inner_box(planned, foot.length, foot.width)
        half = 0.5 * (box[1] - box[0])
        assert np.all(np.abs(target) <= half + 1e-9)
        np.testing.assert_allclose(landed.position - planned.position, target, atol=1e-12)
    assert LANDING_MIN_SAMPLES >= 1


@pytest.mark.parametrize("name", ["lipm", "three_mass"])
def test_a_measured_landing_moves_the_landed_footstep_alone(name):
    """Leg odometry: in double support the landed footstep moves to the measured
    sole, its heading and the later footholds kept; elsewhere it is an error."""
    model, decide = MODELS[name]
    _, plan = _plan(steps=4)
    fw = WalkingFramework(model, plan, FrameworkSettings(), decide_landing=decide)
    plant = ModelPlant(PLANT)
    obs = plant.reset(fw.initial_plant_positions())
    moved = False
    while obs.time < plan.end_time + 0.5:
        phase = plan.phase_at(obs.time)
        if phase.state is WalkState.DOUBLE_SUPPORT and phase.step == 1 and not moved:
            before = list(plan.footsteps)
            landed = before[3]
            fw.land_measured(obs.time, np.array([landed.x - 0.02, landed.y + 0.01]))
            after = plan.footsteps
            assert (after[3].x, after[3].y) == pytest.approx((landed.x - 0.02, landed.y + 0.01))
            assert (after[3].yaw, after[3].side) == (landed.yaw, landed.side)
            assert after[:3] == before[:3] and after[4:] == before[4:]
            moved = True
        elif phase.state is WalkState.SINGLE_SUPPORT:
            with pytest.raises(PlanningError, match="no footstep has just landed"):
                fw.land_measured(obs.time, np.zeros(2))
        jerks, _ = fw.step(obs.time, obs.measured)
        obs = plant.step(jerks.T, DT)
    assert moved
    # the plan stays continuous: the walk ends balanced between the final feet
    final = plan.footsteps[-2:]
    torso = obs.measured[:, 1]
    assert min(f.x for f in final) - 0.05 <= torso[0] <= max(f.x for f in final) + 0.05


def test_lipm_framework_measures_its_com_and_the_zmp():
    model, _ = MODELS["lipm"]
    _, plan = _plan()
    fw = WalkingFramework(model, plan, FrameworkSettings())
    assert fw.measurement_matrix().shape == (2, 3)
    np.testing.assert_allclose(fw.measurement_matrix()[1], model.discretize(DT).C_d[0])


def test_initial_positions_and_measurement_matrix_of_the_free_model():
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


def test_only_the_bound_model_decides_landings():
    _, plan = _plan()
    with pytest.raises(ValueError):
        WalkingFramework(LipmModel(), plan, FrameworkSettings(), decide_landing=True)
