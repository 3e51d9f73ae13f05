"""The model plant as a rig (``harness.run.plant``): its masses, binding and gait plan
from a config, and short real trials through the trial loop: every model walks two
steps, a hard push makes it fall with the reason, the noise follows the seed."""

import re
from pathlib import Path

import numpy as np
import pytest

from harness.config.files import load_experiment
from harness.config.scenarios import footsteps
from harness.config.schema import MODELS
from harness.run.plant import PlantRig, gait_plan, plant_binding, plant_model
from harness.run.trial import run_trial
from walking.models import ThreeMassModel

ROOT = Path(__file__).resolve().parents[3]
TWO_STEPS = ["scenario.n_steps=2", "scenario.step_length_m=0.1", "scenario.settle_s=0.2",
             "recording.enabled=false"]
PLANT = ["plant.leg_mass_kg=10.0", "plant.torso_mass_kg=40.0", "plant.leg_height_m=0.4",
         "plant.torso_height_m=1.0"]


def experiment(*overrides: str):
    return load_experiment(ROOT / "experiments" / "tracking.toml", [*TWO_STEPS, *overrides])[0]


def test_the_plant_model_is_the_configs_three_masses():
    model = plant_model(experiment(*PLANT))
    assert isinstance(model, ThreeMassModel)
    np.testing.assert_array_equal(model.masses, [10.0, 40.0, 10.0])
    np.testing.assert_array_equal(model.heights, [0.4, 1.0, 0.4])


def test_the_binding_puts_each_leg_between_its_foot_and_the_torso():
    binding = plant_binding(experiment(*PLANT))
    np.testing.assert_array_equal(binding.leg_masses, [10.0, 10.0])
    np.testing.assert_array_equal(binding.leg_heights, [0.4, 0.4])
    assert (binding.torso_mass, binding.torso_height) == (40.0, 1.0)
    for offsets in (binding.leg_com_offsets, binding.hips, binding.torso_offset,
                    binding.sole_offsets):
        assert not np.any(offsets)  # a point-mass plant: no offsets


def test_the_gait_plan_takes_the_configs_footsteps_timings_and_feet():
    exp = experiment(*PLANT, "gait.start_s=0.3", "gait.single_support_s=0.5",
                     "gait.double_support_s=0.3", "gait.foot_length_m=0.12")
    plan = gait_plan(exp)
    assert plan.footsteps == footsteps(exp)
    com_height = (2 * 10 * 0.4 + 40 * 1.0) / 60  # the plant's mass-weighted height
    assert plan.omega == pytest.approx(np.sqrt(9.81 / com_height))
    first = plan.phases[2]
    assert (first.state.name, first.t_start, first.duration) == ("SINGLE_SUPPORT", 1.3, 0.5)
    assert plan.phases[3].duration == 0.3
    assert plan.foot.length == 0.12 and plan.foot.width == 0.05
    assert gait_plan(experiment("gait.com_height_m=0.8")).omega == pytest.approx(
        np.sqrt(9.81 / 0.8))


@pytest.mark.parametrize("model", MODELS)
def test_every_model_walks_two_steps_on_the_plant(tmp_path, model):
    exp = experiment(f"model={model}")
    rig = PlantRig(exp)
    assert rig.total_mass_kg == 80.0
    m = run_trial(exp, tmp_path).metrics
    assert m["fell"] is False and m["fall_reason"] is None and m["succeeded"] is True
    assert m["duration_s"] == pytest.approx(gait_plan(exp).end_time + 0.2)
    assert m["zmp_max_violation_m"] < 0.02  # within the fall margin throughout
    assert m["estimate_rms_error_m"] < 0.01  # no noise: the estimate tracks the truth
    assert m["measurement_noise_rms_m"] == 0.0


def test_a_hard_push_makes_the_plant_fall_with_the_reason(tmp_path):
    push = "scenario.push={start_s = 1.6, duration_s = 0.1, force_n = 400.0, recovery_s = 1.0}"
    m = run_trial(experiment(push), tmp_path).metrics
    assert m["fell"] is True and m["succeeded"] is False
    assert re.fullmatch(r"ZMP \d\.\d{3} m outside the support polygon"
                        r"|capture point \d\.\d{3} m beyond the feet", m["fall_reason"])
    assert 1.6 < m["duration_s"] < 2.7  # after the push began, well before the end


def test_the_rigs_path_is_the_masses_com_and_it_adds_no_metrics(tmp_path, monkeypatch):
    rigs = []
    monkeypatch.setattr("harness.run.trial.make_rig",
                        lambda exp, clock=None: rigs.append(PlantRig(exp)) or rigs[-1])
    exp = experiment("scenario.n_steps=0")
    run_trial(exp, tmp_path)
    (rig,) = rigs
    com, soles = rig.path()
    assert soles is None and com.shape == (len(rig.trace.time), 2)
    np.testing.assert_allclose(com[0], [0.0, 0.0], atol=1e-6)  # standing between the feet
    assert rig.metrics(None, None) == {}


def test_the_noise_follows_the_seed(tmp_path):
    noisy = ["scenario.n_steps=0", "plant.noise_std_m=0.02"]
    a = run_trial(experiment(*noisy), tmp_path / "a").metrics
    again = run_trial(experiment(*noisy), tmp_path / "again").metrics
    other = run_trial(experiment(*noisy, "seed=1"), tmp_path / "other").metrics
    assert a["measurement_noise_rms_m"] == again["measurement_noise_rms_m"]
    assert a["measurement_noise_rms_m"] != other["measurement_noise_rms_m"]
    assert 0.015 < a["measurement_noise_rms_m"] < 0.025  # sd 0.02, clipped at 0.05
