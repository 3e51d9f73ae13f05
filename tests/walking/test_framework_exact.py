"""The framework's shortcuts give bit for bit what the plain computations give."""

import numpy as np

from walking.framework import FrameworkSettings, WalkingFramework
from walking.models.lipm import LipmModel
from walking.planar import mean_yaw, rot2
from walking.planning.footsteps import Footstep, Side, plan_footsteps_from_commands
from walking.planning.gait import FootGeometry, GaitPlan
from walking.planning.support import inner_box
from walking.state_machine import PhaseTimings


def test_headings_by_row_are_each_rows_mean_yaw():
    yaws = np.random.default_rng(0).uniform(-4.0, 4.0, (2000, 2))
    yaws[:10] = 0.0
    yaws[10:20] = -0.0
    rows = mean_yaw(yaws)
    assert all(rows[i].tobytes() == mean_yaw(yaws[i]).tobytes() for i in range(len(yaws)))


def test_one_rotation_on_floats_is_the_array_rotation():
    for yaw in np.random.default_rng(1).uniform(-7.0, 7.0, 2000):
        assert rot2(float(yaw)).tobytes() == rot2(np.array(yaw)).tobytes()


def test_footprints_are_the_inner_boxes_half_sizes():
    plan = GaitPlan(plan_footsteps_from_commands(
        Footstep(0.0, 0.07, 0.0, Side.LEFT), Footstep(0.0, -0.07, 0.0, Side.RIGHT),
        np.array([[0.05, 0.0, 0.1]] * 3), 0.07), PhaseTimings(0.4, 0.24, 0.16),
        FootGeometry(0.2, 0.1, 0.9, 0.04), 0.509, t_start=0.2)
    framework = WalkingFramework(LipmModel(0.509), plan, FrameworkSettings())
    rng = np.random.default_rng(2)
    for yaw, heading in rng.uniform(-3.5, 3.5, (2000, 2)):
        foot = Footstep(rng.normal(), rng.normal(), float(yaw), Side.LEFT)
        box = inner_box(Footstep(0.0, 0.0, foot.yaw - heading, foot.side),
                        plan.foot.length, plan.foot.width)
        expected = 0.5 * (box[1] - box[0])
        assert framework._footprint(foot, float(heading)).tobytes() == expected.tobytes()
