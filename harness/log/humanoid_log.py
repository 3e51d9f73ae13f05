"""What a humanoid trial writes to its MCAP log, topic by topic.

- ``/control`` every cycle: the framework's whole :class:`~walking.framework.Telemetry`;
- ``/robot`` every cycle: true COM and waist pose, the ZMP measured by the ankle
  sensors (plan and world frame), the ZMP the controller's model predicted for
  this instant one cycle earlier, measured and true mass positions, the targets;
- ``/robot/setup`` once: the model, its masses and heights, the footsteps;
- ``/robot/footsteps`` after each replan (the disk steered by position);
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

import json
from pathlib import Path

import mujoco
import numpy as np

from harness.config.scenarios import disk_center
from harness.config.schema import Experiment
from harness.log import foxglove as fg
from harness.log.control_log import ControlLog
from harness.log.provenance import provenance
from walking.framework import Telemetry
from walking.planning.footsteps import Footstep, start_point
from walking.planning.gait import FootGeometry, GaitPlan
from walking.robot.rotations import quat_to_matrix
from walking.sim.mujoco.tiles import (
    MIN_TILE_THICKNESS_M,
    TileField,
    tile_color,
)

#: Colours of the scene (the robot's geoms keep their own).
FLOOR_COLOR = (0.35, 0.4, 0.45, 1.0)


FOOT_COLOR = (0.2, 0.4, 0.9, 0.35)


LIVE_FOOT_COLOR = (0.2, 0.4, 0.9, 0.7)


POLYGON_COLOR = (0.1, 0.7, 0.2, 1.0)


ZMP_COLOR = (0.9, 0.1, 0.1, 1.0)


COM_COLOR = (0.1, 0.1, 0.9, 1.0)


PUSH_COLOR = (1.0, 0.5, 0.0, 1.0)


DISK_COLOR = (0.6, 0.6, 0.6, 0.6)


#: The fastest rate of /tf and the live scene [Hz]: a film's (``tmh run --video`` films
#: at 25 frames per second); drawing every 20 ms control cycle cost twice as much.
VISUAL_RATE_HZ = 25.0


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


def world_entities(exp: Experiment, plan: GaitPlan, terrain: TileField | None) -> list[dict]:
    """What the scenario puts in the world: the disk to walk around, the tiles."""
    out = []
    s = exp.scenario
    if getattr(s, "kind", None) == "disk":
        c = disk_center(s, start_point(plan.footsteps))
        d = 2 * s.disk_radius_m
        out.append(fg.scene_entity(0.0, "world", "disk", cylinders=[
            fg.cylinder((*c, 0.05), (d, d, 0.1), DISK_COLOR, (0.0, 0.0, 0.0, 1.0))]))
    if terrain is not None:
        field = terrain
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
        self._transforms: fg.BodyTransforms | None = None
        self._waist = 0
        # the live scene's feet cubes and support polygon line, kept while the
        # phase's feet and polygon are the same: (key, cubes, lines)
        self._phase_shapes: tuple | None = None

    def start(self, exp: Experiment, model: mujoco.MjModel, xml: str, summary: dict,
              setup: dict, plan: GaitPlan, waist: str, terrain: TileField | None) -> None:
        """Config, model, provenance, the derived parameters and the static scene.

        Args:
            exp: The trial's configuration (attached as ``trial.json``).
            model: The compiled robot (its bodies and geoms make the scene).
            xml: Its MJCF (attached as ``model.xml``).
            summary: ``robot_summary`` (metadata ``robot``).
            setup: The controller's derived parameters (``/robot/setup``).
            plan: The gait plan (footsteps in the scene, the live feet).
            waist: The root body's name (the push arrow's anchor).
            terrain: The tiles, if any.
        """
        rec = self._recorder
        if rec is None:
            return
        rec.attach("trial.json", "application/json", exp.model_dump_json(indent=2).encode())
        rec.attach("model.xml", "application/xml", xml.encode())
        rec.metadata("provenance", provenance(exp.seed))
        rec.metadata("robot", {k: json.dumps(v) for k, v in summary.items()})
        rec.log("/robot/setup", 0.0, setup)
        if self._visual:
            self._plan = plan
            self._transforms = fg.BodyTransforms(
                "world", [model.body(b).name for b in range(1, model.nbody)])
            self._waist = model.body(waist).id
            feet = [_foot_cube(f, plan.foot, FOOT_COLOR) for f in plan.footsteps]
            rec.log("/scene", 0.0, fg.scene_update(
                [*body_entities(model), fg.scene_entity(0.0, "world", "plan", cubes=feet),
                 *world_entities(exp, plan, terrain)]),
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
        rec.log("/tf", t, self._transforms(t, data.xpos[1:], data.xquat[1:]),
                "foxglove.FrameTransforms")
        phase = plan.phase_at(t)
        feet = {(f.x, f.y, f.yaw): f for f in (phase.stance, phase.other, phase.landing)}
        key = (tuple(feet), support.tobytes())  # the feet and polygon change per phase
        if self._phase_shapes is None or self._phase_shapes[0] != key:
            self._phase_shapes = (key, [_foot_cube(f, plan.foot, LIVE_FOOT_COLOR)
                                        for f in feet.values()],
                                  [fg.line_loop([(*p, 0.008) for p in support],
                                                POLYGON_COLOR, 0.005)])
        _, cubes, lines = self._phase_shapes
        arrows = []
        force = np.asarray(push_force, dtype=float)
        if np.any(force):
            arrows.append(fg.arrow(data.xpos[self._waist], force,
                                   ARROW_M_PER_N * float(np.linalg.norm(force)), PUSH_COLOR))
        spheres = [fg.sphere(data.subtree_com[self._waist], 0.04, COM_COLOR)]
        if np.all(np.isfinite(zmp_world)):  # no ZMP before a foot is loaded
            spheres.append(fg.sphere((*zmp_world, 0.0), 0.03, ZMP_COLOR))
        entity = fg.scene_entity(t, "world", "live", cubes=cubes, lines=lines,
                                 spheres=spheres, arrows=arrows)
        rec.log("/scene", t, fg.scene_update([entity]), "foxglove.SceneUpdate")
