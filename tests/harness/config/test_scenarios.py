"""Scenario footsteps and success (harness.config.scenarios), config checks and aggregates."""

import math
from pathlib import Path

import numpy as np
import pytest

from harness.config.files import load_experiment
from harness.config.scenarios import disk_center, footsteps, scenario_metrics
from harness.config.schema import ConfigError
from harness.run.runner import aggregate, succeeded

ROOT = Path(__file__).resolve().parents[3]
EXPERIMENTS = ROOT / "experiments"


def test_the_disk_lap_is_judged_by_the_true_com():
    exp, _ = load_experiment(EXPERIMENTS / "disk.toml", ["search=[]"])
    feet = footsteps(exp, (0.03, 0.0))
    center = disk_center(exp.scenario, np.array([0.03, 0.0]))
    angles = np.linspace(-math.pi / 2, 1.5 * math.pi, 400)
    lap = center + 2.0 * np.stack([np.cos(angles), np.sin(angles)], axis=1)
    lap[0] = lap[-1] = (0.03, 0.0)  # starts and ends where it started
    good = scenario_metrics(exp, feet, lap, fell=False)
    assert good["succeeded"] and good["laps"] == pytest.approx(1.0, abs=0.02)
    assert good["disk_clearance_min_m"] > 0.4 and good["loop_closure_error_m"] == 0.0
    short = scenario_metrics(exp, feet, lap[: len(lap) // 2], fell=False)
    assert not short["succeeded"]  # half a lap
    assert not scenario_metrics(exp, feet, lap, fell=True)["succeeded"]
    over = lap.copy()
    over[100] = center  # the COM over the disk
    assert not scenario_metrics(exp, feet, over, fell=False)["succeeded"]
    drifted = lap + np.linspace(0.0, 1.0, len(lap))[:, None] * [0.5, 0.0]
    off = scenario_metrics(exp, feet, drifted, fell=False)
    assert off["loop_closure_error_m"] == pytest.approx(0.5)
    assert off["succeeded"]  # a full lap that closes 0.5 m off: the drift is reported
    soles = np.broadcast_to(lap[:, None, None, :], (len(lap), 2, 4, 2)).copy()
    soles[200, 1, 2] = center + [1.3, 0.0]  # one sole corner 5 cm over the disk's edge
    stepped = scenario_metrics(exp, feet, lap, fell=False, soles=soles)
    assert not stepped["succeeded"]
    assert stepped["disk_clearance_min_m"] == pytest.approx(-0.05)


def test_the_terrain_is_left_or_not():
    exp, _ = load_experiment(EXPERIMENTS / "terrain.toml", ["sweep={}"])
    feet = footsteps(exp, (0.03, 0.0))
    far = exp.scenario.terrain.start_x_m + exp.scenario.terrain.size_m
    across = np.stack([np.linspace(0.0, far + 0.3, 50), np.zeros(50)], axis=1)
    out = scenario_metrics(exp, feet, across, fell=False)
    assert out["succeeded"] and out["distance_before_fall_m"] == pytest.approx(4.0)
    half = scenario_metrics(exp, feet, across[:25], fell=True)
    assert not half["succeeded"] and 1.0 < half["distance_before_fall_m"] < 3.0


def test_the_omni_schedule_steps_through_its_segments():
    exp, _ = load_experiment(EXPERIMENTS / "omni.toml", ["search=[]", "sweep={}"])
    feet = footsteps(exp, (0.0, 0.0))
    assert len(feet) == 2 + 90 + 1  # 36 s of 0.4 s steps, and the closing step
    turned = feet[-1].yaw
    assert turned == pytest.approx(-math.radians(15) * 12.0, abs=0.05)  # 12 s turning right
    last, _ = load_experiment(EXPERIMENTS / "omni.toml",
                              ["search=[]", "sweep={}", 'scenario.part="last"'])
    segments = last.scenario.segments()
    assert [s.start_s for s in segments] == [0.0, 2.0, 14.0]
    assert segments[1].x_m == 0.2 and last.scenario.duration_s() == 18.0


@pytest.mark.parametrize("name, override, message", [
    ("terrain", 'plant={kind = "model"}', "scenario.terrain needs"),
    ("terrain", "scenario.n_steps=10", "could never leave the square"),
    ("tracking", "scenario.keep_heading=true", "scenario.keep_heading needs"),
    ("walk_turn", "scenario.keep_heading=true", "keep_heading steers a straight walk"),
    ("omni", "scenario.scale_factor=3.0", "would land on or across"),
    ("disk", "scenario.keep_distance_m=1.0", "must exceed disk_radius_m"),
    ("omni", "scenario.end_s=10.0", "must come after the last segment"),
])
def test_impossible_scenarios_are_config_errors(name, override, message):
    with pytest.raises(ConfigError, match=message):
        load_experiment(EXPERIMENTS / f"{name}.toml", ["sweep={}", "search=[]", override])


def test_repeated_seeds_aggregate_to_a_success_rate():
    results = [{"model": "lipm", "point": {"tile": 0.1, "seed": s}, "fell": s == 0,
                "succeeded": s != 0, "distance_before_fall_m": 1.0 + s} for s in range(4)]
    (row,) = aggregate(results)
    assert row["point"] == {"tile": 0.1} and row["trials"] == 4
    assert row["success_rate"] == 0.75 and row["distance_before_fall_m_mean"] == 2.5
    assert succeeded({"fell": False}) and not succeeded({"fell": False, "succeeded": False})
