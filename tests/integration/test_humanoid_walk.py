"""Closed-loop runs of real MuJoCo: COMAN stands and walks with both models.

Each test is a few simulated seconds of an experiment file shortened with
overrides (the acceptance runs are the files themselves, 30 s each, see the
README). Settings are the files', identical for both models.
"""

from pathlib import Path

import numpy as np
import pytest
from mcap.reader import make_reader

from harness.config.files import load_experiment
from harness.log.reader import read_log
from harness.run.trial import run_trial
from walking.control.estimator import KalmanEstimator
from walking.robot.command import WaistFeetCommand

ROOT = Path(__file__).resolve().parents[2]
MODELS = ["lipm", "three_mass", "three_mass_prescribed"]


def trial(tmp_path: Path, name: str, *overrides: str, record: bool = False) -> dict:
    """Metrics of one shortened humanoid trial (recording off unless asked)."""
    extra = [] if record else ["recording.enabled=false"]
    exp, _ = load_experiment(ROOT / "experiments" / f"{name}.toml", [*overrides, *extra])
    return run_trial(exp, tmp_path / "trial").metrics


@pytest.mark.parametrize("model", MODELS)
def test_stands_ten_seconds(tmp_path, model):
    m = trial(tmp_path, "walk_in_place", f"model={model}", "scenario.n_steps=0",
              "scenario.settle_s=9.5")
    assert m["fell"] is False
    assert m["simulated_s"] == pytest.approx(10.0)
    assert m["net_displacement_m"] < 0.02
    assert m["zmp_rms_error_m"] < 0.02
    assert m["ik_clipped_cycles"] == 0


@pytest.mark.parametrize("model", MODELS)
def test_walks_in_place(tmp_path, model):
    m = trial(tmp_path, "walk_in_place", f"model={model}", "scenario.n_steps=4",
              "scenario.settle_s=0.3")
    assert m["fell"] is False
    assert m["net_displacement_m"] < 0.05
    assert m["distance_walked_m"] >= m["net_displacement_m"]  # the path sways
    assert m["peak_joint_torque_nm"] < 50.0


@pytest.mark.parametrize("model", MODELS)
def test_walks_forward(tmp_path, model):
    m = trial(tmp_path, "walk_forward", f"model={model}", "scenario.n_steps=5",
              "scenario.settle_s=0.3")
    assert m["fell"] is False
    assert 0.35 < m["net_displacement_m"] < 0.7  # 5 steps of 0.1 m planned
    assert m["distance_walked_m"] >= m["net_displacement_m"]
    assert abs(m["heading_change_rad"]) < 0.1


def test_turns_and_steps_sideways(tmp_path):
    turn = trial(tmp_path / "turn", "walk_turn", "scenario.n_steps=4", "scenario.settle_s=0.3")
    assert turn["fell"] is False
    assert 0.1 < turn["heading_change_rad"] < 0.3  # 4 x 0.05 rad planned
    side = trial(tmp_path / "side", "walk_lateral", "model=lipm", "scenario.n_steps=4",
                 "scenario.settle_s=0.3")
    assert side["fell"] is False
    assert side["net_displacement_m"] > 0.06  # 4 x 0.03 m planned


def test_log_has_control_robot_zmp_models_and_events(tmp_path):
    m = trial(tmp_path, "walk_forward", "scenario.n_steps=1", "scenario.settle_s=0.2",
              record=True)
    for key in ("distance_walked_m", "net_displacement_m", "mean_speed_mps", "heading_change_rad",
                "estimate_rms_error_m", "zmp_prediction_rms_error_m", "realtime_factor",
                "zmp_model_rms_error_three_mass_m", "zmp_model_rms_error_lipm_m"):
        assert np.isfinite(m[key]), key
    assert m["zmp_prediction_rms_error_m"] > 0
    with open(tmp_path / "trial" / "log.mcap", "rb") as f:
        reader = make_reader(f, validate_crcs=True)
        summary = reader.get_summary()
        topics = {c.topic: summary.statistics.channel_message_counts[i]
                  for i, c in summary.channels.items()}
        attachments = {a.name for a in reader.iter_attachments()}
    n_cycles = round(m["simulated_s"] / 0.02)
    assert topics["/control"] == topics["/robot"] == n_cycles
    assert topics["/robot/zmp_models"] == n_cycles - 2
    assert topics["/events"] >= 5  # phases and the end of the trial
    assert {"trial.json", "model.xml"} <= attachments


def test_ground_truth_state_is_a_flag_and_walks_too(tmp_path):
    m = trial(tmp_path, "walk_in_place", "plant.ground_truth_state=true", "scenario.n_steps=3",
              "scenario.settle_s=0.2")
    assert m["fell"] is False


def test_a_push_at_the_waist_is_survived(tmp_path):
    m = trial(tmp_path, "walk_in_place", "scenario.n_steps=6",
              'scenario.push={start_s = 2.0, duration_s = 0.1, force_n = 40.0, '
              'direction = "y", recovery_s = 1.5}')
    assert m["fell"] is False
    assert m["simulated_s"] == pytest.approx(3.6)


@pytest.mark.parametrize("model", MODELS)
def test_the_estimator_propagates_the_jerk_the_waist_executed(tmp_path, monkeypatch, model):
    """The waist target follows the cubic of the model's torso (or COM) jerk, walking
    straight (its offset from the waist stays put); the estimator's next prediction
    takes exactly that jerk, nothing the robot did not do."""
    propagated, waists = [], []
    predict, command = KalmanEstimator.predict, WaistFeetCommand.command

    def spy_predict(self, u):
        propagated.append(np.array(u, dtype=float))
        return predict(self, u)

    def spy_command(self, cycle):
        targets, jerks = command(self, cycle)
        waists.append(targets.waist[:, :2].copy())
        return targets, jerks

    monkeypatch.setattr(KalmanEstimator, "predict", spy_predict)
    monkeypatch.setattr(WaistFeetCommand, "command", spy_command)
    # four waist targets a period: the cubic's third difference within one period
    trial(tmp_path, "walk_forward", f"model={model}", "scenario.n_steps=3",
          "scenario.settle_s=0.2", "plant.ik_substeps=4")
    h = 0.02 / len(waists[0])  # the substeps
    assert len(propagated) == len(waists)
    for k in range(1, len(waists) - 1):
        points = np.vstack([waists[k - 1][-1:], waists[k]])[:4]  # 4 equally spaced
        executed = np.diff(points, n=3, axis=0)[0] / h**3  # a cubic's third difference
        np.testing.assert_allclose(propagated[k + 1][:, 0], executed, rtol=1e-6, atol=1e-6)


@pytest.mark.parametrize("model", ["lipm", "three_mass"])
def test_measured_footholds_keep_the_plan_on_the_feet(tmp_path, model):
    """Leg odometry (plant.footholds = "measured"): each landed footstep moves to
    where the encoders put the sole, so the plan's support foot stays on the true
    one (planned footholds drift 3-7 cm over these 8 steps: the steps land short)
    and the walk covers its planned 0.8 m."""
    m = trial(tmp_path, "walk_forward", f"model={model}", "scenario.n_steps=8",
          "scenario.settle_s=0.3", "plant.footholds=measured", record=True)
    log = next(tmp_path.rglob("*.mcap"))
    slip = np.array([np.asarray(s) for s in read_log(log, "/robot").support_slip])
    assert np.linalg.norm(slip[-1, :2] - slip[0, :2]) < 0.01
    assert m["fell"] is False
    assert 0.77 < m["net_displacement_m"] < 0.83
