"""One trial on the MuJoCo humanoid: build robot and framework from a config, loop, record.

The robot is the experiment's ``[robot]``: a description folder (COMAN's by
default, ``walking/robots/coman/``), scaled (``walking.robot.scaling``).

The robot, the planner, the estimator, the MPC settings, the IK, the joint gains
and the control period are the same for every model; only the model (and where
its masses sit on the robot, ``walking.robot.mass_map.MassMap``) changes. The
three-mass parameters and the LIPM's COM height come from the compiled model in
the walking pose (``robot_summary``), never from the config.

Each control period: the sensors (joint encoders, IMU attitude, ankle F/T) give
the mass positions and the ZMP in the plan frame; the framework runs the state
machine, planner, estimator and MPC; its command strategy turns the model's
solution into waist and feet targets at ``plant.ik_substeps`` instants; the IK
turns those into joint targets, which MuJoCo's position actuators track at the
physics rate (one ``mj_step(nstep=k)`` per substep). Ground truth is used for the
log and the metrics only, unless ``plant.ground_truth_state`` says otherwise.

The MCAP log (``log.mcap``) holds:

- ``/control`` every cycle: the framework's whole :class:`~walking.framework.Telemetry`;
- ``/robot`` every cycle: true COM and waist pose, the ZMP measured by the ankle
  sensors (plan and world frame), the ZMP the controller's model predicted for
  this instant one cycle earlier, measured and true mass positions, the targets;
- ``/robot/zmp_models`` every cycle (one cycle late, for the central difference):
  the ZMP each model (three-mass eq. (4) on the true leg and torso COMs, LIPM on
  the true COM) gives for the true motion, beside the ankle sensors' ZMP;
- ``/events``: phase changes, each push's start and end (as the simulation passes
  them), IK clipping, the fall;
- ``/tf`` (``foxglove.FrameTransforms``): ``world`` to every MuJoCo body, from
  ``data.xpos`` / ``data.xquat``, each control cycle but at most 50 Hz;
- ``/scene`` (``foxglove.SceneUpdate``): at t = 0 one entity per body (``frame_id``
  the body's name, frame-locked) holding its geoms (box -> cube, sphere -> sphere,
  capsule -> cylinder and two end spheres), the floor and the plan's footsteps;
  then, with ``/tf``, a ``live`` entity in ``world``: the plan's feet of the
  current phase (stance, other and landing foot), the support polygon, the ZMP the
  ankle sensors measure, the true COM and an arrow at the waist while a push acts;
- attachments ``trial.json`` and ``model.xml`` (the compiled MJCF), provenance.

``/tf`` and ``/scene`` are written only with ``recording.visual``; opening the log
in Foxglove's 3D panel with ``world`` as display frame shows the robot.
``recording.plant_decimation`` does not apply here: the robot is logged once per
control period.
"""

import dataclasses
import json
import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from harness import foxglove as fg
from harness.config import DiskScenario, Experiment
from harness.metrics import TrialTrace, trial_metrics
from harness.provenance import provenance
from harness.scenarios import disk_center, scenario_metrics
from harness.scenarios import footsteps as scenario_footsteps
from harness.store import stopped_status, write_json, write_status
from harness.trial import (
    PushEvents,
    TrialResult,
    build_controller,
    framework_settings,
    push_metrics,
    pushes,
    ramp_metrics,
    trial_end,
)
from harness.trial_log import ControlLog
from walking.exceptions import SolverError
from walking.framework import Telemetry, WalkingFramework
from walking.models import GRAVITY, LegBinding, LinearModel, ThreeMassModel
from walking.planar import rotate
from walking.planning.circuit import Circuit, PlanToWorld
from walking.planning.footsteps import Footstep, start_point
from walking.planning.gait import FootGeometry, GaitPlan, side_index
from walking.planning.support import distance_outside
from walking.robot.ankle_compliance import ComplianceGains
from walking.robot.command import WaistFeetCommand
from walking.robot.description import RobotDescription
from walking.robot.failure import FailureMonitor
from walking.robot.foot_stabilizers import FootStabilizers, FootStabilizerSettings
from walking.robot.force_difference import ForceDifferenceSettings, gain_for
from walking.robot.frames import Measurement, PlanFrame, measure, yaw_of
from walking.robot.ik import joint_targets, roll_pitch
from walking.robot.kinematics import RobotKinematics, kinematics
from walking.robot.landing_compliance import LandingSettings
from walking.robot.mass_map import BodyGeometry, MassMap
from walking.robot.rotations import quat_to_matrix
from walking.robot.sensors import base_orientation_from_imu, foot_cop, measured_zmp, tilt_of
from walking.robot.touchdown import TerrainAdaptation
from walking.sim.mujoco.feedforward import PlannedFeedforward
from walking.sim.mujoco.humanoid import HumanoidObservation, MujocoHumanoid
from walking.sim.mujoco.model import add_stand_keyframe, build_spec, check_joint_order
from walking.sim.mujoco.statics import force_difference_stiffness
from walking.sim.mujoco.summary import robot_summary, three_mass_model
from walking.sim.mujoco.tiles import (
    MIN_TILE_THICKNESS_M,
    TileField,
    add_tiles,
    random_tiles,
    tile_color,
)
from walking.state_machine import PhaseTimings, WalkState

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
        controller: The controller's model (``harness.trial.build_controller``).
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
        FootGeometry(g.foot_length_m, g.foot_width_m, g.zmp_scale, g.swing_height_m),
        com_height=g.com_height_m or summary["com_height"], t_start=g.start_s)
    return HumanoidSetup(description, kin, spec, model, summary, geometry, controller,
                         decide_landing, mass_map, three_mass, plan, stand, terrain)


def foot_stabilizer_settings(exp: Experiment, setup: HumanoidSetup, dt: float
                             ) -> FootStabilizerSettings:
    """The foot stabilizers the plant config switches on, with their settings; the
    force difference control's default gain by its rule (half the loop gain on the
    standing robot's measured force-difference stiffness)."""
    p = exp.plant
    landing = None
    if p.landing_compliance:
        ls = p.landing_compliance_settings.model_dump()
        if ls["max_hold_s"] is None:
            ls["max_hold_s"] = exp.gait.double_support_s
        landing = LandingSettings(**ls)
    force = None
    if p.force_difference:
        fd = p.force_difference_settings.model_dump()
        if fd["gain_mpns"] is None:
            fd["gain_mpns"] = gain_for(force_difference_stiffness(setup.description), dt)
        force = ForceDifferenceSettings(**fd)
    ankle = (ComplianceGains(**p.ankle_compliance_gains.model_dump())
             if p.ankle_compliance else None)
    return FootStabilizerSettings(landing=landing, force_difference=force, ankle=ankle)


#: A joint counts as saturated at this fraction of its torque limit.
SATURATION = 0.98


def sole_cops(obs: HumanoidObservation, kin: RobotKinematics) -> np.ndarray:
    """Each loaded foot's centre of pressure (2, 2) [m] in its F/T site frame (NaN
    for a foot in the air)."""
    out = np.full((2, 2), np.nan)
    for i in range(2):
        if -obs.ankle_forces[i, 2] > kin.contact_threshold:
            out[i] = foot_cop(obs.ankle_forces[i], obs.ankle_torques[i], kin.ft_height)[:2]
    return out


def sliding_speeds(obs: HumanoidObservation, cops: np.ndarray, height: float) -> np.ndarray:
    """Each foot's true horizontal speed (2,) [m/s] at its centre of pressure (``cops``
    in the F/T site frames, ``height`` above the sole; at the sole frame for a foot
    in the air)."""
    out = np.zeros(2)
    for i in range(2):
        R = obs.true_ft_rotations[i]
        site = obs.true_ft_positions[i]
        point = site + R @ np.array([*np.nan_to_num(cops[i]), -height])
        v = obs.true_sole_velocities[i] + np.cross(obs.true_sole_angular_velocities[i],
                                                   point - obs.true_sole_positions[i])
        out[i] = float(np.linalg.norm(v[:2]))
    return out


def failure_monitor(setup: HumanoidSetup, dt: float) -> FailureMonitor:
    """The fall diagnosis of the trial's robot (its sole box in the F/T frames)."""
    leg = setup.kinematics.legs[0]
    weight = float(setup.summary["total_mass"]) * GRAVITY
    return FailureMonitor(leg.sole_centre[:2] - leg.sole_half[:2],
                          leg.sole_centre[:2] + leg.sole_half[:2], weight,
                          setup.description.torque_limit, dt)


class Sensing:
    """Turns observations into plan-frame measurements and plan-frame ground truth."""

    def __init__(self, setup: HumanoidSetup, ground_truth: bool):
        self.setup, self.ground_truth = setup, ground_truth
        self._ankle_up = np.array([0.0, 0.0, setup.geometry.ankle_height])
        self._masses = np.array([*setup.summary["leg_masses"], setup.summary["torso_mass"]])
        self._lipm = setup.controller.mass_names == ("com",)
        self._last_zmp: np.ndarray | None = None

    def planned_support(self, t: float) -> tuple[int, np.ndarray, float]:
        """Support foot at ``t``, its planned ankle (3,) and heading."""
        phase = self.setup.plan.phase_at(t)
        foot = phase.stance
        sole = np.array([foot.x, foot.y, 0.0])
        ankle = self.setup.geometry.ankles_of_soles(
            np.stack([sole, sole]), np.array([foot.yaw, foot.yaw]))[0]
        return side_index(foot.side), ankle, foot.yaw

    def true_ankle(self, obs: HumanoidObservation, side: int) -> np.ndarray:
        """True ankle centre (3,) in the world."""
        return obs.true_sole_positions[side] + obs.true_ft_rotations[side] @ self._ankle_up

    def measure(self, obs: HumanoidObservation) -> Measurement:
        """The framework's measurements (plan frame, or world with ground truth)."""
        stance, ankle, yaw = self.planned_support(obs.time)
        if self.ground_truth:
            R_w = quat_to_matrix(obs.true_waist_quat)
            ankle = self.true_ankle(obs, stance)
            yaw = yaw_of(obs.true_ft_rotations[stance])
        else:
            R_w = quat_to_matrix(base_orientation_from_imu(self.setup.kinematics, obs.imu_quat))
        m = measure(self.setup.kinematics, self.setup.mass_map, obs.joint_positions, R_w,
                    obs.ankle_forces, obs.ankle_torques, stance, ankle, yaw)
        if np.all(np.isfinite(m.zmp)):
            self._last_zmp = m.zmp
        else:  # no foot loaded (before the first physics step): the last reading,
            # else the plan's ZMP
            zmp = (self._last_zmp if self._last_zmp is not None
                   else self.setup.plan.sample(np.array([obs.time])).zmp[0])
            m = dataclasses.replace(m, zmp=zmp)
        return m

    def truth_frame(self, obs: HumanoidObservation) -> PlanFrame:
        """World to plan frame through the true support ankle."""
        stance, ankle, yaw = self.planned_support(obs.time)
        return PlanFrame.at_support(ankle, yaw, self.true_ankle(obs, stance),
                                    obs.true_ft_rotations[stance])

    def true_parts(self, obs: HumanoidObservation) -> dict[str, np.ndarray]:
        """True COMs (world, (x, y, z)): legs (2, 3), torso (3,), whole body (3,)."""
        legs = obs.true_leg_coms
        m_l, m_t = self._masses[:2], self._masses[2]
        total = self._masses.sum()
        torso = (total * obs.true_com - m_l @ legs) / m_t
        return {"legs": legs, "torso": torso, "com": obs.true_com}

    def true_masses(self, obs: HumanoidObservation, frame: PlanFrame) -> np.ndarray:
        """The model's masses (left, torso, right) in truth, plan frame, (3, 2): the
        torso mass for the three-mass model, the whole-body COM for the LIPM."""
        parts = self.true_parts(obs)
        torso = parts["com"] if self._lipm else parts["torso"]
        points = frame.point(np.stack([parts["legs"][0], torso, parts["legs"][1]]))
        return points[:, :2]


class ZmpComparison:
    """Each model's ZMP for the true motion, against the ankle sensors' ZMP.

    Three-mass: eq. (4) on the true leg and torso COMs at the model's heights;
    LIPM: cart-table on the true COM at its height. Accelerations are central
    differences over the control period, so the result is one period late.
    """

    def __init__(self, three_mass: ThreeMassModel, com_height: float, dt: float):
        self._m = three_mass.masses[[0, 1, 2]]  # legs equal: (left, torso, right)
        self._z = three_mass.heights
        self._zc, self._dt = com_height, dt
        self._history: list[tuple[float, np.ndarray, np.ndarray, np.ndarray]] = []

    def add(self, t: float, masses: np.ndarray, com: np.ndarray, zmp: np.ndarray
            ) -> dict | None:
        """Add true masses (3, 2) (left, torso, right), COM (2,) and F/T ZMP (2,) at
        ``t``; returns the comparison at the previous sample once there are three."""
        self._history = [*self._history[-2:], (t, masses, com, zmp)]
        if len(self._history) < 3:
            return None
        (_, x0, c0, _), (t1, x1, c1, z1), (_, x2, c2, _) = self._history
        a = (x2 - 2 * x1 + x0) / self._dt**2
        ac = (c2 - 2 * c1 + c0) / self._dt**2
        M = self._m.sum()
        three = (self._m @ x1 - (self._m * self._z) @ a / GRAVITY) / M
        lipm = c1 - self._zc * ac / GRAVITY
        return {"time": t1, "zmp_measured": z1, "zmp_three_mass": three, "zmp_lipm": lipm}


#: Colours of the scene (the robot's geoms keep their own).
FLOOR_COLOR = (0.35, 0.4, 0.45, 1.0)
FOOT_COLOR = (0.2, 0.4, 0.9, 0.35)
LIVE_FOOT_COLOR = (0.2, 0.4, 0.9, 0.7)
POLYGON_COLOR = (0.1, 0.7, 0.2, 1.0)
ZMP_COLOR = (0.9, 0.1, 0.1, 1.0)
COM_COLOR = (0.1, 0.1, 0.9, 1.0)
PUSH_COLOR = (1.0, 0.5, 0.0, 1.0)
DISK_COLOR = (0.6, 0.6, 0.6, 0.6)
#: The fastest rate of /tf and the live scene [Hz]: playback needs no more.
VISUAL_RATE_HZ = 50.0
#: Side of the square floor drawn around the origin [m] (MuJoCo's plane is infinite).
FLOOR_SIZE_M = 20.0
#: Arrow length per newton of push [m/N].
ARROW_M_PER_N = 0.002


def xyzw(quat_wxyz: np.ndarray) -> tuple[float, float, float, float]:
    """A MuJoCo quaternion (w, x, y, z) in Foxglove's order (x, y, z, w)."""
    w, x, y, z = (float(c) for c in quat_wxyz)
    return (x, y, z, w)


def geom_primitives(model: mujoco.MjModel, geom: int) -> dict[str, list[dict]]:
    """One geom as Foxglove primitives in its body's frame.

    Box -> cube of full extents; sphere -> sphere of its diameter; capsule ->
    cylinder of its length plus a sphere at each end; cylinder -> cylinder. Other
    types (planes, meshes, ellipsoids) give nothing.
    """
    G = mujoco.mjtGeom
    kind, size = int(model.geom_type[geom]), model.geom_size[geom]
    pos, quat = model.geom_pos[geom], model.geom_quat[geom]
    color = tuple(float(c) for c in model.geom_rgba[geom])
    out: dict[str, list[dict]] = {"cubes": [], "spheres": [], "cylinders": []}
    if kind == G.mjGEOM_BOX:
        out["cubes"].append(fg.cube(pos, 2 * size, color, rotation_xyzw=xyzw(quat)))
    elif kind == G.mjGEOM_SPHERE:
        out["spheres"].append(fg.sphere(pos, 2 * size[0], color))
    elif kind in (G.mjGEOM_CAPSULE, G.mjGEOM_CYLINDER):
        radius, half = float(size[0]), float(size[1])
        out["cylinders"].append(fg.cylinder(pos, (2 * radius, 2 * radius, 2 * half), color,
                                            xyzw(quat)))
        if kind == G.mjGEOM_CAPSULE:
            axis = quat_to_matrix(quat)[:, 2] * half
            out["spheres"] += [fg.sphere(pos + sign * axis, 2 * radius, color)
                               for sign in (1.0, -1.0)]
    return out


def body_entities(model: mujoco.MjModel) -> list[dict]:
    """The robot at t = 0: an entity per body (not the world) in the body's frame,
    frame-locked, with its geoms; and the floor in ``world``."""
    entities = []
    for body in range(1, model.nbody):
        name = model.body(body).name
        parts: dict[str, list[dict]] = {"cubes": [], "spheres": [], "cylinders": []}
        for geom in np.flatnonzero(model.geom_bodyid == body):
            for key, items in geom_primitives(model, int(geom)).items():
                parts[key] += items
        entities.append(fg.scene_entity(0.0, name, f"body/{name}", frame_locked=True,
                                        **parts))
    floor = fg.cube((0.0, 0.0, -0.001), (FLOOR_SIZE_M, FLOOR_SIZE_M, 0.002), FLOOR_COLOR)
    entities.append(fg.scene_entity(0.0, "world", "floor", cubes=[floor]))
    return entities


def world_entities(exp: Experiment, setup: HumanoidSetup) -> list[dict]:
    """What the scenario puts in the world: the disk to walk around, the tiles."""
    out = []
    s = exp.scenario
    if getattr(s, "kind", None) == "disk":
        c = disk_center(s, start_point(setup.plan.footsteps))
        d = 2 * s.disk_radius_m
        out.append(fg.scene_entity(0.0, "world", "disk", cylinders=[
            fg.cylinder((*c, 0.05), (d, d, 0.1), DISK_COLOR, (0.0, 0.0, 0.0, 1.0))]))
    if setup.terrain is not None:
        field = setup.terrain
        low, high = float(field.heights.min()), float(field.heights.max())
        cubes = [fg.cube((*xy, 0.5 * h), (field.tile, field.tile, h),
                         tuple(tile_color(h, low, high)))
                 for xy, h in zip(field.centers().reshape(-1, 2), field.heights.ravel(),
                                  strict=True) if h >= MIN_TILE_THICKNESS_M]
        out.append(fg.scene_entity(0.0, "world", "terrain", cubes=cubes))
    return out


def _foot_cube(foot: Footstep, geometry: FootGeometry, color: tuple) -> dict:
    return fg.cube((foot.x, foot.y, 0.003), (geometry.length, geometry.width, 0.006), color,
                   foot.yaw)


class HumanoidLog(ControlLog):
    """The trial's MCAP log (see the module docstring), or nothing when disabled."""

    def __init__(self, exp: Experiment, path: Path):
        super().__init__(exp, path)
        self._next_visual = 0.0
        self._plan: GaitPlan | None = None
        self._bodies: list[str] = []
        self._waist = 0

    def start(self, exp: Experiment, setup: HumanoidSetup) -> None:
        """Config, model, provenance, the derived parameters and the static scene."""
        rec = self._recorder
        if rec is None:
            return
        rec.attach("trial.json", "application/json", exp.model_dump_json(indent=2).encode())
        rec.attach("model.xml", "application/xml", setup.spec.to_xml().encode())
        rec.metadata("provenance", provenance(exp.seed))
        rec.metadata("robot", {k: json.dumps(v) for k, v in setup.summary.items()})
        rec.log("/robot/setup", 0.0, {
            "model": exp.model, "masses": setup.controller.masses,
            "heights": setup.controller.heights, "torso_offset": setup.mass_map.torso_offset,
            "decide_landing": setup.decide_landing,
            "footsteps": [[f.x, f.y, f.yaw, f.side.value] for f in setup.plan.footsteps],
            "ground_truth_state": exp.plant.ground_truth_state})
        if self._visual:
            model, plan = setup.model, setup.plan
            self._plan = plan
            self._bodies = [model.body(b).name for b in range(1, model.nbody)]
            self._waist = model.body(setup.description.root).id
            feet = [_foot_cube(f, plan.foot, FOOT_COLOR) for f in plan.footsteps]
            rec.log("/scene", 0.0, fg.scene_update(
                [*body_entities(model), fg.scene_entity(0.0, "world", "plan", cubes=feet),
                 *world_entities(exp, setup)]),
                "foxglove.SceneUpdate")

    def replanned(self, t: float, plan: GaitPlan, first: int) -> None:
        """The plan's footsteps after a replan (``/robot/footsteps``), and the scene's."""
        rec = self._recorder
        if rec is None:
            return
        rec.log("/robot/footsteps", t, {
            "first_replaced": first,
            "footsteps": [[f.x, f.y, f.yaw, f.side.value] for f in plan.footsteps]})
        if self._visual:
            feet = [_foot_cube(f, plan.foot, FOOT_COLOR) for f in plan.footsteps]
            rec.log("/scene", t, fg.scene_update(
                [fg.scene_entity(t, "world", "plan", cubes=feet)]), "foxglove.SceneUpdate")

    def cycle(self, tel: Telemetry, robot: dict, zmp_models: dict | None) -> None:
        """One control cycle."""
        rec = self._recorder
        if rec is None:
            return
        self.control(tel)
        rec.log("/robot", tel.time, robot)
        if zmp_models is not None:
            rec.log("/robot/zmp_models", zmp_models["time"], zmp_models)

    def visuals(self, t: float, data: mujoco.MjData, support: np.ndarray,
                zmp_world: np.ndarray, push_force: np.ndarray) -> None:
        """/tf and the live scene at ``t`` (at most ``VISUAL_RATE_HZ``).

        Args:
            t: Simulation time [s].
            data: The robot's state at ``t`` (after ``mj_forward``).
            support: The plan's support polygon (k, 2) [m].
            zmp_world: The ZMP the ankle sensors measure, world frame (2,) [m].
            push_force: The force on the waist (3,) [N] (zero without a push).
        """
        if not self._visual or t < self._next_visual - 1e-9:
            return
        self._next_visual = t + 1.0 / VISUAL_RATE_HZ
        rec, plan = self._recorder, self._plan
        rec.log("/tf", t, fg.frame_transforms(t, [
            ("world", name, data.xpos[b], xyzw(data.xquat[b]))
            for b, name in enumerate(self._bodies, start=1)]), "foxglove.FrameTransforms")
        phase = plan.phase_at(t)
        feet = {(f.x, f.y, f.yaw): f for f in (phase.stance, phase.other, phase.landing)}
        arrows = []
        force = np.asarray(push_force, dtype=float)
        if np.any(force):
            arrows.append(fg.arrow(data.xpos[self._waist], force,
                                   ARROW_M_PER_N * float(np.linalg.norm(force)), PUSH_COLOR))
        spheres = [fg.sphere(data.subtree_com[self._waist], 0.04, COM_COLOR)]
        if np.all(np.isfinite(zmp_world)):  # no ZMP before a foot is loaded
            spheres.append(fg.sphere((*zmp_world, 0.0), 0.03, ZMP_COLOR))
        entity = fg.scene_entity(
            t, "world", "live",
            cubes=[_foot_cube(f, plan.foot, LIVE_FOOT_COLOR) for f in feet.values()],
            lines=[fg.line_loop([(*p, 0.008) for p in support], POLYGON_COLOR, 0.005)],
            spheres=spheres, arrows=arrows)
        rec.log("/scene", t, fg.scene_update([entity]), "foxglove.SceneUpdate")


class DiskSteering:
    """The disk circuit steered by the robot's real position (Sect. 7.2.1).

    At the start of every step the circuit is planned again from the robot's
    true pose (the simulator's, as a localisation system would give it): the
    transform from the plan frame to the world is measured at the support foot,
    and the footsteps beyond the MPC's preview are replaced by the rest of the
    lap steered from there (``walking.planning.circuit``). The plan ends when the
    lap closes, so the trial's length follows the robot.
    """

    def __init__(self, exp: Experiment, plan: GaitPlan, framework: WalkingFramework):
        s = exp.scenario
        start = start_point(plan.footsteps)
        self._circuit = Circuit(disk_center(s, start), start, s.keep_distance_m,
                                s.step_length_m, exp.gait.half_width_m, s.lookahead_m,
                                s.max_turn_rad)
        self._plan, self._framework, self._step = plan, framework, -1

    def update(self, t: float, frame: PlanFrame) -> int | None:
        """Replan if a step has just begun; returns the first replaced index, if any."""
        phase = self._plan.phase_at(t)
        if phase.state is not WalkState.SINGLE_SUPPORT or phase.step == self._step:
            return None
        self._step = phase.step
        first = self._framework.preview_footsteps(t) + 2
        if first >= len(self._plan.footsteps) - 1:  # the lap's end is already in view
            return None
        to_world = PlanToWorld(frame.target[:2], frame.anchor[:2], -frame.yaw)
        feet = self._circuit.continue_from(self._plan.footsteps[:first], to_world)
        self._framework.replan(t, first, feet[first:])
        return first


class SoleCorners:
    """The corners of both soles on the ground, world frame, (2, 4, 2) [m]."""

    def __init__(self, setup: HumanoidSetup):
        g, s = setup.geometry, setup.summary
        half = 0.5 * np.array([s["foot_length"], s["foot_width"]])
        corners = half * np.array([[1, 1], [-1, 1], [-1, -1], [1, -1]])
        self._local = g.sole_offsets[:, None, :] + corners  # (2, 4, 2) in the foot frames

    def __call__(self, obs: HumanoidObservation) -> np.ndarray:
        R = obs.true_ft_rotations[:, :2, :2]  # (2, 2, 2)
        return obs.true_sole_positions[:, None, :2] + np.einsum("fij,fcj->fci", R, self._local)


class PhasePolygons:
    """The plan's support and reach polygons at a time, computed once per phase."""

    def __init__(self, plan: GaitPlan):
        self._plan, self._key, self._value = plan, None, None

    def __call__(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        key = self._plan.phase_at(t).t_start
        if key != self._key:
            self._key = key
            self._value = (self._plan.support_polygon(t), self._plan.reach_polygon(t))
        return self._value



def _rms(values: list) -> float:
    a = np.asarray(values, dtype=float)
    a = a[np.all(np.isfinite(a), axis=-1)] if a.ndim > 1 else a[np.isfinite(a)]
    return float(np.sqrt(np.mean(np.sum(a**2, axis=-1)))) if a.size else 0.0


def run_humanoid_trial(exp: Experiment, directory: Path, *,
                       on_cycle: Callable[[MujocoHumanoid], bool] | None = None
                       ) -> TrialResult:
    """Simulate one trial on the humanoid, record it and measure it.

    Args:
        exp: The trial's configuration (``plant.kind = "humanoid"``).
        directory: Trial directory to create (log.mcap, metrics.json, status.json).
        on_cycle: Called with the robot after every control period (a viewer);
            returning False stops the trial early (recorded as such).
    """
    directory.mkdir(parents=True, exist_ok=True)
    write_status(directory, "running")
    setup = build_setup(exp)
    plan, dt = setup.plan, exp.controller.control_dt_s
    robot = MujocoHumanoid(setup.model, setup.description)
    obs = robot.reset(WALK_KEYFRAME)
    trial_pushes = pushes(exp, plan)
    for push in trial_pushes:  # a single push, or every push of a ramp
        robot.set_push(push.start_s, push.duration_s, [*push.force_n, 0.0])
    sensing = Sensing(setup, exp.plant.ground_truth_state)
    command = WaistFeetCommand(setup.controller, plan, setup.mass_map, dt,
                               exp.plant.ik_substeps)
    framework = WalkingFramework(setup.controller, plan, framework_settings(exp),
                                 command=command, decide_landing=setup.decide_landing,
                                 initial_measurement=sensing.measure(obs).measured)
    feedforward = (PlannedFeedforward(setup.model, setup.description, setup.kinematics,
                                      setup.stand, dt, exp.plant.feedforward == "dynamics")
                   if exp.plant.feedforward != "none" else None)
    adaptation = TerrainAdaptation(plan) if exp.plant.terrain_adaptation else None
    feet = FootStabilizers(setup.kinematics, plan, setup.geometry.sole_offsets,
                           foot_stabilizer_settings(exp, setup, dt), adaptation)
    failures = failure_monitor(setup, dt)
    mpc_zmp = exp.plant.feedforward_zmp == "mpc"
    comparison = ZmpComparison(setup.three_mass, setup.summary["com_height"], dt)
    zmp_row = setup.controller.output_names.index("zmp")
    steering = (DiskSteering(exp, plan, framework)
                if isinstance(exp.scenario, DiskScenario) and exp.scenario.steer_by_position
                else None)
    polygons = PhasePolygons(plan)
    trace, reason, fell_at = TrialTrace(), None, None
    push_events = PushEvents(trial_pushes)
    extra = {"predicted": [], "models": {"three_mass": [], "lipm": []}, "bias": []}
    world_com = [obs.true_com[:2].copy()]
    sole_corners = SoleCorners(setup)
    world_soles = [sole_corners(obs)]
    start_yaw = yaw_of(quat_to_matrix(obs.true_waist_quat))
    yaw, last_yaw, ik_clipped, peak_torque = 0.0, start_yaw, 0, 0.0
    saturated_cycles = 0
    predicted = None
    wall = time.perf_counter()
    with HumanoidLog(exp, directory / "log.mcap") as log:
        log.start(exp, setup)
        try:
            while obs.time < trial_end(exp, plan) - 1e-9:
                t = obs.time
                m = sensing.measure(obs)
                try:
                    targets, tel = framework.step(t, m.measured)
                except SolverError as error:  # the controller gave up: that is a fall
                    reason, fell_at = f"MPC failed: {error}", t
                    log.event(t, f"fall: {reason}", "error")
                    break
                if adaptation is not None:  # the feet's ground, from the ankle F/T
                    targets = adaptation.adapt(targets, -obs.ankle_forces[:, 2], m.ankles[:, 2])
                j = len(targets.times) // 2  # the period's middle substep
                # the feet's shares of the load and their centres of pressure, by the ZMP
                # the MPC plans (its feedback included) or the plan's reference
                share, cops = targets.support_loads(
                    j, tel.predicted_outputs[:, 0, zmp_row] if mpc_zmp else None)
                targets = feet.adjust_targets(targets, share, -obs.ankle_forces[:, 2], dt)
                roll, pitch = roll_pitch(m.waist_rotation)
                gain = exp.plant.tilt_gain
                tilt = (-gain * roll, -gain * pitch)
                q, exact = joint_targets(setup.kinematics, targets, setup.stand, tilt)
                q, stiffness = feet.adjust_joints(
                    t, dt, q, targets, cops, obs.joint_positions, m.waist_rotation,
                    obs.ankle_forces, obs.ankle_torques, m.ankles[:, 2])
                robot.set_stiffness(stiffness)
                torques = (feedforward.torques(targets, q[-1], tilt, share, cops, robot.damping)
                           if feedforward is not None else None)
                if not exact:
                    if not ik_clipped:
                        log.event(t, "IK clipped a joint or a target was out of reach",
                                  "warning")
                    ik_clipped += 1
                frame = sensing.truth_frame(obs)
                if steering is not None and (first := steering.update(t, frame)) is not None:
                    log.replanned(t, plan, first)
                true_masses = sensing.true_masses(obs, frame)
                true_com = frame.point(obs.true_com)[:2]
                true_vel = rotate(frame.yaw, obs.true_com_velocity[:2])
                world_zmp = measured_zmp(obs, setup.kinematics)[:2]
                parts = sensing.true_parts(obs)
                models = comparison.add(t, np.stack([parts["legs"][0][:2], parts["torso"][:2],
                                                     parts["legs"][1][:2]]),
                                        parts["com"][:2], world_zmp)
                if models is not None:
                    extra["models"]["three_mass"].append(models["zmp_three_mass"]
                                                         - models["zmp_measured"])
                    extra["models"]["lipm"].append(models["zmp_lipm"] - models["zmp_measured"])
                if predicted is not None:
                    extra["predicted"].append(predicted - m.zmp)
                if tel.state in (WalkState.SINGLE_SUPPORT, WalkState.DOUBLE_SUPPORT):
                    extra["bias"].append(m.zmp - tel.zmp_reference)
                support, reach = polygons(t)
                outside = distance_outside(m.zmp, support)
                capture = true_com + true_vel / plan.omega
                waist_R = quat_to_matrix(obs.true_waist_quat)
                wyaw = yaw_of(waist_R)
                yaw += math.remainder(wyaw - last_yaw, 2 * math.pi)
                last_yaw = wyaw
                joint_torques = robot.joint_torques
                torque = float(np.abs(joint_torques).max())
                saturated = int(np.sum(np.abs(joint_torques)
                                       >= SATURATION * setup.description.torque_limit))
                saturated_cycles += saturated > 0
                foot_cops = sole_cops(obs, setup.kinematics)
                failures.add(t, tilt_of(quat_to_matrix(obs.true_waist_quat)),
                             -obs.ankle_forces[:, 2], foot_cops,
                             sliding_speeds(obs, foot_cops, setup.kinematics.ft_height),
                             joint_torques)
                log.cycle(tel, {
                    "true_com": obs.true_com, "true_com_velocity": obs.true_com_velocity,
                    "waist_position": obs.true_waist_position,
                    "waist_quat": obs.true_waist_quat, "waist_tilt_rad": tilt_of(waist_R),
                    "waist_yaw_rad": start_yaw + yaw,
                    "sole_positions": obs.true_sole_positions,
                    "zmp_measured": m.zmp, "zmp_measured_world": world_zmp,
                    "zmp_predicted": predicted if predicted is not None else m.zmp,
                    "zmp_estimated": tel.estimated_zmp,
                    "measured_masses": m.masses, "true_masses": true_masses,
                    "true_com_plan": true_com, "waist_target": targets.waist[-1],
                    "waist_measured": m.waist, "ankle_targets": targets.ankles[-1],
                    "joint_positions": obs.joint_positions, "joint_targets": q[-1],
                    "ik_exact": exact, "push_force": obs.push_force,
                    "plan_frame_yaw_rad": frame.yaw,
                    "support_slip": frame.target - frame.anchor,
                    "peak_torque_nm": torque,
                    "joint_torques": joint_torques, "saturated_joints": saturated,
                    "feedforward_torques": (torques if torques is not None
                                            else np.zeros(len(joint_torques))),
                    "stiffness_scale": stiffness, **feet.telemetry,
                }, models)
                log.visuals(t, robot.data, support, world_zmp, obs.push_force)
                peak_torque = max(peak_torque, torque)
                trace.time.append(t)
                trace.zmp.append(m.zmp)  # the F/T sensors' ZMP: the humanoid's only one
                trace.zmp_reference.append(tel.zmp_reference)
                trace.zmp_outside.append(outside)
                trace.solve_ms.append(1e3 * float(tel.solve_time_s.sum()))
                trace.slack.append(float(tel.slack.max()))
                # the masses only: the ZMP's truth here is the measurement itself
                trace.measurement_error.append(m.measured[:, :-1] - true_masses.T)
                trace.com.append(true_com)
                truth = true_masses[[1]] if len(tel.estimated_masses) == 1 else true_masses
                trace.estimate_error.append(tel.estimated_masses - truth)
                trace.capture_outside.append(distance_outside(capture, reach))
                predicted = tel.predicted_outputs[:, 0, zmp_row].copy()

                obs = robot.step_ramp(q, dt, torques)
                world_com.append(obs.true_com[:2].copy())
                world_soles.append(sole_corners(obs))
                for time_s, text in push_events.due(obs.time):
                    log.event(time_s, text)
                reason = robot.fallen()
                if reason:
                    fell_at = obs.time
                    log.event(obs.time, f"fall: {reason}", "error")
                    break
                if on_cycle is not None and not on_cycle(robot):
                    log.event(obs.time, "stopped by the viewer", "warning")
                    break
            if reason is None:
                log.event(obs.time, "trial complete")
        except BaseException as error:  # the log is closed by the recorder either way
            write_status(directory, stopped_status(error), error, obs.time)
            raise
    wall = time.perf_counter() - wall
    metrics = trial_metrics(trace, fell=reason is not None, fall_reason=reason)
    metrics.update(_humanoid_metrics(exp, obs, np.asarray(world_com), yaw, wall, extra,
                                     ik_clipped, peak_torque))
    metrics["saturated_cycles"] = int(saturated_cycles)
    if fell_at is not None:  # how the fall began (walking.robot.failure)
        metrics.update({f"fall_{k}": v for k, v in failures.diagnose(fell_at).items()})
    metrics.update(scenario_metrics(exp, plan.footsteps, np.asarray(world_com),
                                    reason is not None, np.asarray(world_soles)))
    metrics.update(ramp_metrics(exp, trial_pushes, obs.time, fell_at,
                                float(setup.summary["total_mass"])))
    metrics.update(push_metrics(exp, trial_pushes, plan, obs.time))
    write_json(directory / "metrics.json", metrics)
    write_status(directory, "done")
    return TrialResult(directory, metrics)


def _humanoid_metrics(exp: Experiment, obs: HumanoidObservation, com: np.ndarray,
                      heading: float, wall: float, extra: dict, ik_clipped: int,
                      peak_torque: float) -> dict:
    """``com``: the true COM's ground projection every control cycle, (N, 2) [m]."""
    distance = float(np.linalg.norm(np.diff(com, axis=0), axis=1).sum())
    offsets = np.asarray(extra["bias"], dtype=float).reshape(-1, 2)
    offsets = offsets[np.all(np.isfinite(offsets), axis=1)]
    bias = offsets.mean(axis=0) if len(offsets) else np.zeros(2)
    walking = max(obs.time - exp.gait.start_s, 1e-9)
    return {
        "distance_walked_m": distance,
        "net_displacement_m": float(np.linalg.norm(com[-1] - com[0])),
        "mean_speed_mps": distance / walking,
        "heading_change_rad": float(heading),
        "zmp_prediction_rms_error_m": _rms(extra["predicted"]),
        # the static calibration check: the F/T ZMP's mean offset from the plan's
        # ZMP reference while stepping, sagittal and lateral
        "zmp_reference_bias_m": float(bias[0]),
        "zmp_reference_bias_y_m": float(bias[1]),
        "zmp_model_rms_error_three_mass_m": _rms(extra["models"]["three_mass"]),
        "zmp_model_rms_error_lipm_m": _rms(extra["models"]["lipm"]),
        "realtime_factor": float(obs.time / wall) if wall > 0 else 0.0,
        "simulated_s": float(obs.time),
        "wall_time_s": float(wall),
        "ik_clipped_cycles": int(ik_clipped),
        "peak_joint_torque_nm": float(peak_torque),
    }
