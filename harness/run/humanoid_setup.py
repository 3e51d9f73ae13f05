"""The humanoid built from a config: the robot, its models and its plan, before the first cycle.

The robot is the experiment's ``[robot]``: a description folder (COMAN's by
default, ``walking/robots/coman/``), scaled (``walking.robot.scaling``). The
three-mass parameters and the LIPM's COM height come from the compiled model in
the walking pose (``robot_summary``), never from the config; only the model (and
where its masses sit on the robot, ``walking.robot.mass_map.MassMap``) differs
between the models.
"""

import dataclasses
from dataclasses import dataclass

import mujoco
import numpy as np

from harness.config.scenarios import footsteps as scenario_footsteps
from harness.config.schema import Experiment
from harness.run.controller import build_controller
from walking.models import GRAVITY, LegBinding, LinearModel, ThreeMassModel
from walking.planning.footsteps import Footstep
from walking.planning.gait import GaitPlan
from walking.robot.ankle_compliance import ComplianceGains
from walking.robot.description import RobotDescription
from walking.robot.failure import FailureMonitor
from walking.robot.foot_stabilizers import FootStabilizerSettings
from walking.robot.force_difference import ForceDifferenceSettings, gain_for
from walking.robot.kinematics import RobotKinematics, kinematics
from walking.robot.landing_compliance import LandingSettings
from walking.robot.mass_map import BodyGeometry, MassMap
from walking.robot.touchdown import TerrainSettings
from walking.sim.mujoco.model import add_stand_keyframe, build_spec, check_joint_order
from walking.sim.mujoco.statics import force_difference_stiffness
from walking.sim.mujoco.summary import robot_summary, three_mass_model
from walking.sim.mujoco.tiles import (
    TileField,
    add_tiles,
    random_tiles,
)
from walking.state_machine import PhaseTimings

#: The keyframe the trial starts from: standing on the plan's first pair of feet.
WALK_KEYFRAME = "walk"


def body_geometry(summary: dict, kin: RobotKinematics, waist_height: float) -> BodyGeometry:
    """The figures the humanoid glue needs, from ``robot_summary`` and the leg
    kinematics (sole boxes, hip centres, ankle height)."""
    tm = summary["three_mass"]
    return BodyGeometry(
        sole_offsets=np.array([leg.sole_centre[:2] for leg in kin.legs]),
        ankle_height=kin.legs[0].ankle_to_sole,
        waist_height=waist_height,
        hips=np.array([leg.hip for leg in kin.legs]),
        leg_com_offsets=np.array(tm["leg_com_offsets"]),
        torso_com_offset=np.array(tm["torso_com_offset"][:2]),
        leg_masses=np.array(summary["leg_masses"]),
        torso_mass=float(summary["torso_mass"]),
    )


def leg_binding(summary: dict, geometry: BodyGeometry) -> LegBinding:
    """The built robot's legs and torso as the bound three-mass model sees them."""
    tm = summary["three_mass"]
    return LegBinding(
        leg_masses=np.array(summary["leg_masses"]),
        leg_heights=np.array([tm["z_stance"], tm["z_swing"]]),
        torso_mass=float(summary["torso_mass"]), torso_height=float(tm["z_torso"]),
        leg_com_offsets=geometry.leg_com_offsets, hips=geometry.hips[:, :2],
        torso_offset=geometry.torso_com_offset, sole_offsets=geometry.sole_offsets)


def humanoid_footsteps(exp: Experiment, geometry: BodyGeometry) -> list[Footstep]:
    """The scenario's footsteps as sole centres, starting from the standing pose.

    The robot stands with its waist origin at the world origin, so the first pair
    of sole centres is ``gait.half_width_m`` to either side of the sole offset.
    """
    return scenario_footsteps(exp, tuple(geometry.sole_offsets.mean(axis=0)))


def terrain_field(exp: Experiment) -> TileField | None:
    """The scenario's tiles (heights from the experiment's seed), if it has any."""
    t = getattr(exp.scenario, "terrain", None)
    if t is None:
        return None
    return random_tiles(t.size_m, t.tile_m, t.start_x_m, t.min_height_m, t.max_height_m,
                        t.ground_m, exp.seed)


@dataclass(frozen=True)
class HumanoidSetup:
    """Everything built from the config before the first cycle.

    Attributes:
        description: The robot (``exp.robot``, scaled).
        kinematics: Its legs and mountings (numpy).
        spec: The model's spec (for the MJCF attachment).
        model: The compiled robot, with the walking keyframe.
        summary: ``robot_summary`` in the walking pose.
        geometry: The figures the humanoid glue needs.
        controller: The controller's model (``harness.run.controller.build_controller``).
        decide_landing: Whether its MPC decides where the swing foot lands.
        mass_map: Where that model's masses are on the robot.
        three_mass: The robot's three-mass model (for the ZMP comparison, either way).
        plan: The gait plan (footsteps are sole centres).
        stand: The walking pose's joint angles (the joints outside the legs stay there).
        terrain: The tiles in the world, if the scenario has uneven terrain.
    """

    description: RobotDescription
    kinematics: RobotKinematics
    spec: mujoco.MjSpec
    model: mujoco.MjModel
    summary: dict
    geometry: BodyGeometry
    controller: LinearModel
    decide_landing: bool
    mass_map: MassMap
    three_mass: ThreeMassModel
    plan: GaitPlan
    stand: np.ndarray
    terrain: TileField | None = None


def build_setup(exp: Experiment) -> HumanoidSetup:
    """Compile the robot in the walking pose and derive the models and the plan from it."""
    p, g = exp.plant, exp.gait
    description = exp.robot.build()
    kin = kinematics(description)
    waist_height = p.waist_height_m or description.stand_waist_height
    spec = build_spec(description)
    spec.option.timestep = p.physics_dt_s
    stand = add_stand_keyframe(spec, description, WALK_KEYFRAME, waist_height, g.half_width_m)
    terrain = terrain_field(exp)
    if terrain is not None:
        add_tiles(spec, terrain)
    model = spec.compile()
    check_joint_order(model, description)
    summary = robot_summary(model, description, WALK_KEYFRAME)
    tol = 1e-9
    if (g.foot_length_m > summary["foot_length"] + tol
            or g.foot_width_m > summary["foot_width"] + tol):
        raise ValueError(
            f"gait.foot_length_m x foot_width_m ({g.foot_length_m} x {g.foot_width_m} m) "
            f"exceed the robot's sole ({description.name}: {summary['foot_length']:.3f} x "
            f"{summary['foot_width']:.3f} m): the ZMP bounds would leave the foot")
    geometry = body_geometry(summary, kin, waist_height)
    three_mass = three_mass_model(model, description, WALK_KEYFRAME)
    controller, decide_landing = build_controller(exp.model, leg_binding(summary, geometry))
    mass_map = (MassMap.lipm(geometry, np.array(summary["com_offset_from_waist"][:2]))
                if exp.model == "lipm" else MassMap.three_mass(geometry))
    plan = GaitPlan(
        humanoid_footsteps(exp, geometry),
        PhaseTimings(g.initialize_s, g.single_support_s, g.double_support_s),
        g.foot_geometry(),
        com_height=g.com_height_m or summary["com_height"], t_start=g.start_s)
    return HumanoidSetup(description, kin, spec, model, summary, geometry, controller,
                         decide_landing, mass_map, three_mass, plan, stand, terrain)


def with_the_robot(exp: Experiment) -> dict[str, float]:
    """What the stabilizers' figures are multiplied by on the experiment's robot.

    The settings are COMAN's; on a robot ``robot.scale`` = s times as large (the
    one scaling rule, ``walking.robot.scaling``) a figure scales by its dimensions
    at the experiment's own timing, which does not scale (the gait, the control
    period): forces (contact thresholds) by s^3 with the weight, torques and the
    foot damping's D (torque per joint rate) by s^4 with the joints' strength,
    lengths and speeds by s. Times, angles and fractions stay as they are.
    """
    s = exp.robot.scale
    return {"force": s**3, "torque": s**4, "length": s}


def _scale(settings: dict, k: dict[str, float], **dimensions: str) -> dict:
    """``settings`` with each named figure multiplied by its dimension's factor."""
    return {key: (value * k[dimensions[key]] if key in dimensions and value is not None
                  else value) for key, value in settings.items()}


def terrain_settings(exp: Experiment) -> TerrainSettings:
    """The touchdown adaptation's settings on the experiment's robot."""
    k = with_the_robot(exp)
    return TerrainSettings(**_scale(dataclasses.asdict(TerrainSettings()), k,
                                    contact_force_n="force", search_speed_mps="length",
                                    search_depth_m="length"))


def foot_stabilizer_settings(exp: Experiment, setup: HumanoidSetup, dt: float
                             ) -> FootStabilizerSettings:
    """The foot stabilizers the plant config switches on, with their settings on
    the experiment's robot (:func:`with_the_robot`); the force difference control's
    default gain by its rule (half the loop gain on the standing robot's measured
    force-difference stiffness), the landing compliance's longest hold by the
    gait's double support."""
    p, k = exp.plant, with_the_robot(exp)
    landing = None
    if p.landing_compliance:
        ls = _scale(p.landing_compliance_settings.model_dump(), k, contact_n="force")
        if ls["max_hold_s"] is None:
            ls["max_hold_s"] = exp.gait.double_support_s
        landing = LandingSettings(**ls)
    force = None
    if p.force_difference:
        fd = _scale(p.force_difference_settings.model_dump(), k, contact_n="force",
                    max_m="length")
        if fd["gain_mpns"] is None:
            fd["gain_mpns"] = gain_for(force_difference_stiffness(setup.description), dt)
        force = ForceDifferenceSettings(**fd)
    ankle = (ComplianceGains(**_scale(p.ankle_compliance_gains.model_dump(), k,
                                      contact_n="force", damping_nms="torque"))
             if p.ankle_compliance else None)
    return FootStabilizerSettings(landing=landing, force_difference=force, ankle=ankle)


def failure_monitor(setup: HumanoidSetup, dt: float) -> FailureMonitor:
    """The fall diagnosis of the trial's robot (its sole box in the F/T frames)."""
    leg = setup.kinematics.legs[0]
    weight = float(setup.summary["total_mass"]) * GRAVITY
    return FailureMonitor(leg.sole_centre[:2] - leg.sole_half[:2],
                          leg.sole_centre[:2] + leg.sole_half[:2], weight,
                          setup.description.torque_limit, dt)
