"""The humanoid rig (``harness.run.humanoid``) without a long walk: the rig's metrics
and RMS on known arrays, and one very short real trial (1.4 s simulated, one step in
place) that stands and steps without falling."""

from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from harness.config.files import load_experiment
from harness.run import humanoid
from harness.run.humanoid import HumanoidRig, _humanoid_metrics, _rms
from harness.run.trial import run_trial
from walking.robot.capture_step import CaptureStep

ROOT = Path(__file__).resolve().parents[3]
#: One step in place after a short stand and weight shift: 1.4 s simulated.
SHORT = ["scenario.n_steps=1", "gait.start_s=0.1", "gait.initialize_s=0.4",
         "scenario.settle_s=0.1", "recording.enabled=false"]


def test_rms_is_over_finite_samples_of_vectors():
    assert _rms([]) == 0.0
    assert _rms([[3.0, 4.0], [0.0, 0.0]]) == pytest.approx(np.sqrt(12.5))
    # a sample with a NaN (no foot loaded yet) is left out, not counted as zero
    assert _rms([[3.0, 4.0], [np.nan, 1.0], [0.0, 0.0]]) == pytest.approx(np.sqrt(12.5))
    assert _rms([[np.nan, np.nan]]) == 0.0
    assert _rms([3.0, -4.0, np.nan]) == pytest.approx(np.sqrt(12.5))  # scalars


def test_the_rigs_metrics_on_known_arrays():
    exp = SimpleNamespace(gait=SimpleNamespace(start_s=0.5))
    com = np.array([[0.0, 0.0], [3.0, 4.0], [3.0, 0.0]])  # 5 m then 4 m, 3 m net
    extra = {"predicted": [[0.01, 0.0], [0.0, -0.01]],
             "models": {"three_mass": [[0.003, 0.004]], "lipm": [[0.0, 0.02], [np.nan, 0.0]]},
             "bias": [[0.01, -0.02], [np.nan, 0.0], [0.03, 0.0]]}
    m = _humanoid_metrics(exp, SimpleNamespace(time=2.5), com, -0.3, 0.5, extra, 4, 41.5)
    assert m == {
        "distance_walked_m": pytest.approx(9.0), "net_displacement_m": pytest.approx(3.0),
        "mean_speed_mps": pytest.approx(9.0 / 2.0), "heading_change_rad": -0.3,
        "zmp_prediction_rms_error_m": pytest.approx(0.01),
        "zmp_reference_bias_m": pytest.approx(0.02),
        "zmp_reference_bias_y_m": pytest.approx(-0.01),
        "zmp_model_rms_error_three_mass_m": pytest.approx(0.005),
        "zmp_model_rms_error_lipm_m": pytest.approx(0.02),
        "realtime_factor": pytest.approx(5.0), "simulated_s": 2.5, "wall_time_s": 0.5,
        "ik_clipped_cycles": 4, "peak_joint_torque_nm": 41.5}
    none = _humanoid_metrics(exp, SimpleNamespace(time=0.5), com[:1], 0.0, 0.0,
                             {"predicted": [], "models": {"three_mass": [], "lipm": []},
                              "bias": []}, 0, 0.0)
    assert none["zmp_reference_bias_m"] == 0.0 and none["realtime_factor"] == 0.0
    assert none["distance_walked_m"] == 0.0 and np.isfinite(none["mean_speed_mps"])


@pytest.fixture(scope="module")
def short_trial(tmp_path_factory):
    """One short humanoid trial, and the rig that ran it."""
    exp, _ = load_experiment(ROOT / "experiments" / "walk_in_place.toml", SHORT)
    rigs = []
    make_rig = humanoid.HumanoidRig  # the loop builds it through trial.make_rig
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr("harness.run.trial.make_rig",
                      lambda e, clock=None: rigs.append(make_rig(e)) or rigs[-1])
        metrics = run_trial(exp, tmp_path_factory.mktemp("humanoid")).metrics
    return exp, rigs[0], metrics


def test_a_very_short_humanoid_trial_stands_and_steps_without_falling(short_trial):
    exp, rig, m = short_trial
    assert isinstance(rig, HumanoidRig)
    assert m["fell"] is False and m["fall_reason"] is None and m["succeeded"] is True
    assert m["simulated_s"] == pytest.approx(rig.plan.end_time + 0.1)
    assert m["ik_clipped_cycles"] == 0
    assert m["net_displacement_m"] < 0.05  # in place
    assert m["distance_walked_m"] >= m["net_displacement_m"]
    assert 0 < m["peak_joint_torque_nm"] < 50.0  # COMAN's actuator limit
    assert rig.total_mass_kg == pytest.approx(31.46, abs=0.01)  # COMAN
    for key in ("zmp_prediction_rms_error_m", "zmp_model_rms_error_three_mass_m",
                "zmp_model_rms_error_lipm_m", "estimate_rms_error_m", "realtime_factor"):
        assert np.isfinite(m[key]) and m[key] > 0, key


def test_the_rigs_path_is_the_true_com_and_soles_every_cycle(short_trial):
    exp, rig, m = short_trial
    com, soles = rig.path()
    cycles = round(m["simulated_s"] / exp.controller.control_dt_s)
    assert com.shape == (cycles + 1, 2) and soles.shape == (cycles + 1, 2, 4, 2)
    # the soles start on the plan's first pair of feet, 0.2 x 0.1 m each
    start = soles[0]
    np.testing.assert_allclose(np.ptp(start[0], axis=0), [0.2, 0.1], atol=1e-3)
    feet = rig.plan.footsteps[:2]
    np.testing.assert_allclose(start.mean(axis=1), [[f.x, f.y] for f in feet], atol=5e-3)


def test_duration_is_the_simulated_time_as_on_the_model_plant(short_trial):
    _, _, m = short_trial
    assert m["duration_s"] == pytest.approx(m["simulated_s"])


# --- the foot stabilizers in the closed loop, on ground the plan does not know --------

LEFT_SOLE = np.array([0.03, 0.0726, 0.0])  # the walk's first left footprint (world)


def _add_box(monkeypatch, half: np.ndarray, centre: np.ndarray, R: np.ndarray,
             floor_z: float = 0.0) -> None:
    """Every trial's world gets a static box (the floor's contact), the floor at
    ``floor_z``: ground the robot walks on blind."""
    import mujoco

    from harness.run import humanoid_setup
    from walking.robot.rotations import matrix_to_quat

    build = humanoid_setup.build_spec

    def with_box(*args, **kwargs):
        spec = build(*args, **kwargs)
        floor = spec.geom("floor")
        floor.pos = [0.0, 0.0, floor_z]
        spec.worldbody.add_geom(name="block", type=mujoco.mjtGeom.mjGEOM_BOX, size=half,
                                pos=centre, quat=matrix_to_quat(R), contype=floor.contype,
                                conaffinity=floor.conaffinity, condim=floor.condim,
                                friction=floor.friction)
        return spec

    monkeypatch.setattr(humanoid_setup, "build_spec", with_box)


def _left_cop_errors(exp, tmp_path) -> tuple[dict, np.ndarray]:
    """A trial's metrics and its left foot's CoP error (n, 2) [m] every cycle (NaN
    in the air): the ankle F/T's CoP less the one the plan wants."""
    from harness.log.reader import read_log

    metrics = run_trial(exp, tmp_path).metrics
    robot = read_log(tmp_path / "log.mcap", "/robot")
    return metrics, np.array([np.asarray(e, float).reshape(2, 2)[0]
                              for e in robot["cop_error_m"]])


@pytest.mark.parametrize("slope_deg", [5.0, -5.0])
def test_the_ankle_control_drives_the_cop_error_toward_zero_on_a_tilted_block(
        monkeypatch, tmp_path, slope_deg):
    # the robot stands with its left foot on a block pitched 5 degrees that the
    # plan knows nothing of: the sole lands on its toe or heel edge
    from walking.robot.rotations import rot_y

    R, half = rot_y(np.radians(slope_deg)), np.array([0.25, 0.1, 0.05])
    _add_box(monkeypatch, half, LEFT_SOLE - R @ np.array([0.0, 0.0, half[2]]), R)
    final = {}
    for on in (True, False):
        exp, _ = load_experiment(ROOT / "experiments/walk_in_place.toml",
                                 ["scenario.n_steps=0", "scenario.settle_s=4.0",
                                  "recording.visual=false",
                                  f"plant.ankle_compliance={str(on).lower()}"])
        metrics, e = _left_cop_errors(exp, tmp_path / str(on))
        assert not metrics["fell"]
        assert abs(e[0, 0]) > 0.05  # on its edge, half a sole from the planned CoP
        final[on] = np.abs(e[-25:, 0]).mean()  # the last half second
    assert final[True] < 0.01  # the control brings the CoP back where it is planned
    assert final[False] > 0.03  # the impedance alone leaves it far off


def test_a_blind_25_mm_step_down_is_walked_by_the_three_mass_framework(monkeypatch, tmp_path):
    # the robot starts on a platform 25 mm above the floor whose edge is 0.35 m
    # ahead; the plan's ground is flat, so the feet meet the step unannounced
    drop, edge = 0.025, 0.35
    _add_box(monkeypatch, np.array([1.0, 1.0, 0.5 * drop]),
             np.array([edge - 1.0, 0.0, -0.5 * drop]), np.eye(3), floor_z=-drop)
    exp, _ = load_experiment(ROOT / "experiments/walk_forward.toml",
                             ["scenario.n_steps=10", "recording.enabled=false",
                              "model=three_mass"])
    m = run_trial(exp, tmp_path).metrics
    assert m["fell"] is False, m["fall_reason"]
    assert m["net_displacement_m"] > 0.8  # it walked down and on


@pytest.mark.parametrize("model", ["lipm", "three_mass"])
def test_the_capture_step_lands_the_foot_outward_after_a_sideways_push(model, monkeypatch,
                                                                         tmp_path):
    # a 100 ms push to the left as the right foot starts to carry the robot alone:
    # the left foot, swinging, lands further left (walking.robot.capture_step),
    # the same rule for every model; walking in place without the push, it lands
    # where planned
    landed = []
    original = CaptureStep.landed
    monkeypatch.setattr(CaptureStep, "landed",
                        lambda self: landed.append(original(self)) or landed[-1])
    steps = ["scenario.n_steps=6", "gait.start_s=0.1", "gait.initialize_s=0.4",
             "scenario.settle_s=0.5", "recording.enabled=false", f"model={model}",
             "plant.capture_step=true", "scenario.push.start_s=0.5"]
    exp, _ = load_experiment(ROOT / "experiments/push_phases.toml", [
        *steps, "scenario.push.direction=y",
        "scenario.push.force_n=100", "scenario.push.stance=right"])
    m = run_trial(exp, tmp_path / "pushed").metrics
    assert m["fell"] is False, m["fall_reason"]
    moved = [shift for foot, shift in filter(None, landed)]
    assert landed and moved and max(s[1] for s in moved) > 0.005  # left (+y), over 5 mm
    landed.clear()
    exp, _ = load_experiment(ROOT / "experiments/push_phases.toml",
                             [*steps, "scenario.push.force_n=0"])
    assert run_trial(exp, tmp_path / "still").metrics["fell"] is False
    assert landed and not any(landed)
