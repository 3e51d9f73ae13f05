"""``tmh bench humanoid --json``: the fields the speed work reports, and a breakdown
whose parts add up to the cycle (no timing is asserted)."""

import json

import pytest
from typer.testing import CliRunner

from harness.cli.main import app
from walking.robot.compiled import STAGES


def test_bench_humanoid_json_has_factors_and_a_breakdown_that_adds_up():
    result = CliRunner().invoke(app, ["bench", "humanoid", "--json", "--seconds", "1"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.output)
    for key in ("realtime_factor_cpu", "realtime_factor_wall", "mpc_ms_median", "mpc_ms_p99"):
        assert data[key] > 0
    parts = data["breakdown_us_per_cycle"]
    assert {"physics", "recording: telemetry", "recording: visuals (/tf, /scene)",
            "MPC (vectors + QP solve)"} <= set(parts)
    assert sum(parts.values()) == pytest.approx(data["cycle_us_cpu"], rel=1e-9)
    assert data["cycles"] > 25 and data["recording"] is True
    # the cycle in units of its physics, and what 25x and 30x need on this host
    assert data["cycle_over_physics"] == pytest.approx(
        data["cycle_us_cpu"] / parts["physics"], rel=1e-9)
    assert data["cycle_over_physics"] > 1
    ceiling = data["physics_realtime_factor"]
    assert ceiling == pytest.approx(data["realtime_factor_cpu"] * data["cycle_over_physics"],
                                    rel=1e-9)
    assert data["cycle_over_physics_for"] == pytest.approx({"25x": ceiling / 25,
                                                            "30x": ceiling / 30})
    # which path each compiled stage took (numpy without numba, or where it differs)
    assert tuple(data["compiled_stages"]) == STAGES  # every stage, loaded before timing
    assert set(data["compiled_stages"].values()) <= {"compiled", "numpy"}


def test_bench_rejects_an_unknown_benchmark_and_a_model_plant_walk_for_humanoid():
    runner = CliRunner()
    assert runner.invoke(app, ["bench", "physics"]).exit_code != 0
    result = runner.invoke(app, ["bench", "humanoid", "--experiment",
                                 "experiments/tracking.toml"])
    assert result.exit_code != 0 and "humanoid" in result.output


def test_bench_recording_json_pairs_the_runs(monkeypatch):
    from harness.run import bench
    from harness.run.timing import RECORDING, VISUALS, CycleClock

    # a warm-up, then off, on; on, off; off, on (a host slowing down)
    times = iter([9.0, 1.0, 1.1, 2.4, 2.0, 1.0, 1.05])
    clock = CycleClock()
    clock.cpu.update({RECORDING: 0.06, VISUALS: 0.03, "physics": 0.91})
    monkeypatch.setattr(bench, "_timed_trial",
                        lambda exp, directory: (None, clock, next(times), 0.0))
    result = CliRunner().invoke(app, ["bench", "recording", "--json", "--repeats", "3"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.output)
    assert data["recording_shares"] == pytest.approx([0.1 / 1.1, 0.4 / 2.4, 0.05 / 1.05])
    assert data["recording_share"] == pytest.approx(0.1 / 1.1)  # the median pair's
    assert data["cpu_off_s"] == 1.0 and data["cpu_on_s"] == 1.1
    assert data["loop_recording_share"] == pytest.approx(0.09)
