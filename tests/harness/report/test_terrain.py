"""A terrain run over all its trials (``harness.report.terrain``): the falls-per-metre
table and the survival curves, on trials whose outcome is known."""

import math
from types import SimpleNamespace

import numpy as np
import pytest

from harness.report import terrain
from harness.report.hazard import fall_rate, stratified_rate_ratio_test


def trial(tile, distance, fell, succeeded=False):
    return {"point": {"scenario.terrain.tile_m": tile}, "distance_before_fall_m": distance,
            "fell": fell, "succeeded": succeeded}


TRIALS = {  # a fall past the far edge (4 m) is no fall in the square
    "lipm": [trial(0.1, 1.0, True), trial(0.1, 4.0, True), trial(0.2, 2.0, True)],
    "three_mass": [trial(0.1, 3.0, True), trial(0.1, 4.0, False, True),
                   trial(0.2, 4.0, False, True)],
    "three_mass_prescribed": [],
}


@pytest.fixture
def run(monkeypatch):
    monkeypatch.setattr(terrain, "all_trials", lambda run, model: TRIALS[model])
    return SimpleNamespace(resolved={"scenario": {"terrain": {"size_m": 4.0}}},
                           models=list(TRIALS))


def test_the_table_counts_falls_inside_the_square_and_stratifies_by_tile(run):
    table = terrain.hazard_table(run).set_index(["tiles", "controller"])
    assert table.loc[("0.1 m", "lipm"), "falls"] == 1
    assert table.loc[("0.1 m", "lipm"), "metres"] == 5.0
    assert table.loc[("all", "lipm"), "falls"] == 2
    assert table.loc[("all", "three_mass"), "metres"] == 11.0
    assert table.loc[("all", "three_mass"), "crossing observed"] == pytest.approx(2 / 3)
    assert table.loc[("all", "three_mass"), "crossing predicted"] == pytest.approx(
        math.exp(-4.0 / 11.0))
    assert table.loc[("all", "three_mass"), "hazard / lipm"] == pytest.approx(
        (1 / 11) / (2 / 7))
    strata = [(fall_rate(1, 5.0), fall_rate(1, 7.0)), (fall_rate(1, 2.0), fall_rate(0, 4.0))]
    assert table.loc[("all", "three_mass"), "p"] == pytest.approx(
        stratified_rate_ratio_test(strata))
    assert ("all", "three_mass_prescribed") not in table.index


def test_without_the_lipm_the_table_has_no_ratios(run):
    table = terrain.hazard_table(run, ["three_mass"])
    assert list(table["controller"]) == ["three_mass"] * 3
    assert "hazard / lipm" not in table and "p" not in table


def test_the_survival_curves_hold_each_trial_s_distance_and_the_hazard(run):
    curves = terrain.survival_curves(run)
    assert sorted(curves) == [0.1, 0.2]
    assert list(curves[0.1]) == ["lipm", "three_mass"]  # no trials, no curve
    assert np.array_equal(curves[0.1]["three_mass"].distances, [3.0, 4.0])
    assert curves[0.1]["three_mass"].falls_per_m == pytest.approx(1 / 7)


def test_a_run_without_terrain_has_no_curves_and_no_figure(run, tmp_path):
    run.resolved = {"scenario": {}}
    assert terrain.survival_curves(run) == {}
    assert terrain.survival_blocks(run, tmp_path) == []


def test_the_square_s_length_is_zero_off_the_tiles():
    for resolved in ({}, {"scenario": None}, {"scenario": {"terrain": None}}):
        assert terrain.square_size(SimpleNamespace(resolved=resolved)) == 0.0
    assert terrain.square_size(SimpleNamespace(
        resolved={"scenario": {"terrain": {"size_m": 4.0}}})) == 4.0


def test_table2_s_terrain_table_counts_falls_crossings_and_trials_that_ended_standing(
        monkeypatch):
    from harness.report import table2

    trials = [trial(0.1, 1.0, True) | {"fall_foot": "left", "fall_direction": "left",
                                       "fall_edge_contact": True},
              trial(0.1, 4.0, False, True),
              trial(0.1, 3.8, False),  # the plan ran out before the far edge
              trial(0.2, 2.0, True) | {"fall_foot": "both", "fall_direction": "backward",
                                       "fall_slip": True}]
    monkeypatch.setattr(table2, "all_trials", lambda run, model: trials)
    run = SimpleNamespace(metrics={"aggregates": [
        {"point": {"scenario.terrain.tile_m": 0.1}, "model": "lipm", "trials": 3,
         "success_rate": 1 / 3, "distance_before_fall_m_mean": 8.8 / 3},
        {"point": {"scenario.terrain.tile_m": 0.2}, "model": "lipm", "trials": 1,
         "success_rate": 0.0, "distance_before_fall_m_mean": 2.0}]})
    table = table2.terrain_table(run).set_index("tile_m")
    assert table.loc[0.1, "falls"] == 1 and table.loc[0.1, "ended standing"] == 1
    assert table.loc[0.2, "falls"] == 1 and table.loc[0.2, "ended standing"] == 0
    assert table.loc[0.1, "fall foot (left / right / both)"] == "1 / 0 / 0"
    assert table.loc[0.2, "fall direction (forward / backward / left / right)"] == "0 / 1 / 0 / 0"
    assert table.loc[0.1, "edge contact"] == 1 and table.loc[0.1, "slip"] == 0
    assert table.loc[0.2, "slip"] == 1
