"""A robot generated in code with ``mujoco.MjSpec`` from its description.

The kinematic tree follows the joints table's parent/child columns from the
description's root link (a free joint; what is above it is skipped):

- the description's actuated joints are hinges, with a position actuator each;
- every other joint whose child has mass (an IMU link; links beyond the actuated
  joints, such as COMAN's forearms, wrists and hands) welds a jointless child
  body, so its mass counts;
- fixed joints to massless frames (soles, toes, foot corners, ...) are sites; the
  ankle F/T frames are massless bodies welded to the feet ("sole plates")
  carrying the sole boxes and the F/T sites, so the ankle sensors read the ground
  wrench alone, not the foot's own weight.

Inertia comes only from the links table (``inertiafromgeom`` false, every geom
massless). Only the two sole boxes and the floor collide; the other shapes are
visual (capsules along the links, boxes for the pelvis and chest, a head), so a
render looks like a robot; they scale with ``description.scale``. Physics,
servos, contact and sensors take every figure from the description
(``walking.robot.description``); the simulator's own settings are here.
"""

import mujoco
import numpy as np

from walking.exceptions import ModelDefinitionError
from walking.robot.description import Gains, LegDescription, RobotDescription, load_description
from walking.robot.figures import JointRow
from walking.robot.kinematics import kinematics, sole_box, standing_pose
from walking.robot.rotations import matrix_to_quat
from walking.sim.mujoco import names as N

#: Physics step [s] and integrator (a trial sets its own step, plant.physics_dt_s).
TIMESTEP = 0.001
INTEGRATOR = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
#: Collision bits: the floor (and any default terrain geom) has contype 1; the
#: soles only have conaffinity 1, so they touch terrain but not each other.
SOLE_CONTYPE, SOLE_CONAFFINITY = 0, 1
FLOOR_CONTYPE, FLOOR_CONAFFINITY = 1, 0
#: Visual shapes, at scale 1 [m]: capsule radii per part of the robot, the foot's
#: stub below the ankle, the pelvis and chest boxes and the head.
VISUAL_RADIUS = {"leg": 0.03, "arm": 0.025, "trunk": 0.04}
FOOT_RADIUS, FOOT_STUB = 0.025, 0.05
PELVIS_HALF, PELVIS_MARGIN, PELVIS_POS = (0.06, 0.04), 0.02, (-0.01, 0.0, 0.03)
CHEST_HALF_X, CHEST_MARGIN, HEAD_RADIUS = 0.07, 0.02, 0.055
#: Shortest link drawn as a capsule [m] (at scale 1).
MIN_VISUAL_LINK = 0.01

_RGBA = {
    "leg": (0.25, 0.28, 0.33, 1.0),
    "arm": (0.25, 0.28, 0.33, 1.0),
    "trunk": (0.85, 0.85, 0.88, 1.0),
    "sole": (0.75, 0.3, 0.2, 1.0),
}


class _Builder:
    """Adds one description's bodies, joints and sites to a spec."""

    def __init__(self, spec: mujoco.MjSpec, d: RobotDescription):
        self.spec, self.d = spec, d
        self.ft_frames = {leg.ft_frame: leg for leg in d.legs}
        self.feet = {leg.foot for leg in d.legs}
        order = d.joint_index
        children: dict[str, list[JointRow]] = {}
        for row in d.joints.values():
            children.setdefault(row.parent, []).append(row)
        # Jointless children first; hinges in actuator order, so qpos follows it.
        self.children = {link: sorted(rows, key=lambda r: order.get(r.name, -1))
                         for link, rows in children.items()}

    def group(self, link: str) -> str:
        if link in self.d.leg_links:
            return "leg"
        if link in self.d.arm_links:
            return "arm"
        return "trunk"

    def visual(self, body: mujoco.MjsBody, group: str, **kwargs) -> None:
        body.add_geom(contype=0, conaffinity=0, mass=0.0, group=1, rgba=_RGBA[group],
                      **kwargs)

    def set_inertial(self, body: mujoco.MjsBody, name: str) -> None:
        link = self.d.links[name]
        body.explicitinertial = True
        body.mass = link.mass
        body.ipos = link.com
        body.fullinertia = link.inertia

    def add_subtree(self, body: mujoco.MjsBody, link: str, pos: np.ndarray,
                    rot: np.ndarray) -> None:
        """Add the children of frame ``link``, placed at (pos, rot) in ``body``."""
        d = self.d
        for row in self.children.get(link, []):
            child_pos = pos + rot @ np.array(row.pos)
            child_rot = rot @ row.rotation
            quat = matrix_to_quat(child_rot)
            if row.name in d.joint_index or row.child in d.links:
                child = body.add_body(name=row.child, pos=child_pos, quat=quat)
                self.set_inertial(child, row.child)
                if row.name in d.joint_index:
                    child.add_joint(
                        name=row.name, type=mujoco.mjtJoint.mjJNT_HINGE, axis=row.axis,
                        range=[row.lower, row.upper],
                        limited=mujoco.mjtLimited.mjLIMITED_TRUE,
                        armature=d.armature, damping=d.damping,
                    )
                self.add_link_visual(child, row.child)
                self.add_subtree(child, row.child, np.zeros(3), np.eye(3))
            elif row.child in self.ft_frames:
                self.add_sole_plate(body, self.ft_frames[row.child], child_pos, quat)
            else:
                body.add_site(name=row.child, pos=child_pos, quat=quat, size=[0.005])
                self.add_subtree(body, row.child, child_pos, child_rot)

    def add_link_visual(self, body: mujoco.MjsBody, link: str) -> None:
        d, s = self.d, self.d.scale
        group = self.group(link)
        radius = VISUAL_RADIUS[group] * s
        for row in self.children.get(link, []):
            if row.name in d.joint_index or row.child in d.links:
                end = np.array(row.pos)
                if np.linalg.norm(end) > MIN_VISUAL_LINK * s:
                    self.visual(body, group, type=mujoco.mjtGeom.mjGEOM_CAPSULE,
                                size=[radius, 0, 0], fromto=[0, 0, 0, *end])
        if link in self.feet:
            self.visual(body, "leg", type=mujoco.mjtGeom.mjGEOM_CAPSULE,
                        size=[FOOT_RADIUS * s, 0, 0], fromto=[0, 0, 0, 0, 0, -FOOT_STUB * s])
        if link == d.imu_body:
            body.add_site(name=N.IMU_SITE, size=[0.01])

    def add_sole_plate(self, foot: mujoco.MjsBody, leg: LegDescription, pos: np.ndarray,
                       quat: np.ndarray) -> None:
        d = self.d
        plate = foot.add_body(name=leg.sole_plate, pos=pos, quat=quat)
        plate.explicitinertial = True
        plate.mass = 0.0
        plate.add_site(name=leg.ft_frame, size=[0.01])
        centre, half = sole_box(d, leg)
        plate.add_geom(
            name=leg.sole_geom, type=mujoco.mjtGeom.mjGEOM_BOX, size=half,
            pos=centre - pos, mass=0.0, contype=SOLE_CONTYPE, conaffinity=SOLE_CONAFFINITY,
            condim=d.condim, friction=d.friction, solref=d.sole_solref, priority=1,
            rgba=_RGBA["sole"],
        )

    def add_trunk_visuals(self, waist: mujoco.MjsBody, torso: mujoco.MjsBody) -> None:
        d, s = self.d, self.d.scale
        hip = kinematics(d).legs[0].hip
        self.visual(waist, "trunk", type=mujoco.mjtGeom.mjGEOM_BOX,
                    size=[PELVIS_HALF[0] * s, hip[1] + PELVIS_MARGIN * s, PELVIS_HALF[1] * s],
                    pos=[c * s for c in PELVIS_POS])
        if not d.arms:
            return
        shoulder = np.array(d.joints[d.arms[0].joints[0]].pos)
        # Chest box from the waist joints up to the shoulders, a head above them.
        self.visual(torso, "trunk", type=mujoco.mjtGeom.mjGEOM_BOX,
                    size=[CHEST_HALF_X * s, shoulder[1], shoulder[2] / 2 + CHEST_MARGIN * s],
                    pos=[shoulder[0], 0, shoulder[2] / 2])
        self.visual(torso, "trunk", type=mujoco.mjtGeom.mjGEOM_SPHERE,
                    size=[HEAD_RADIUS * s, 0, 0],
                    pos=[shoulder[0], 0, shoulder[2] + HEAD_RADIUS * s])


def servo_gains(description: RobotDescription) -> dict[str, Gains]:
    """Each actuated joint's impedance: the description's leg or upper-body gains."""
    d = description
    return {name: d.leg_gains if name in d.leg_joints else d.upper_gains
            for name in d.actuated}


def add_joint_actuators(spec: mujoco.MjSpec, description: RobotDescription,
                        gains: dict[str, Gains]) -> None:
    """Two actuators per actuated joint, and the joint's torque limit.

    - The **servo** (named as the joint): an impedance ``kp (a - q) - kv qdot``
      about a target ``a`` that is the actuator's activation, an integrator of its
      control (``a' = ctrl``, ``a`` clamped to the joint's range): a control period
      sets the rate that ramps the target to the period's end value, and MuJoCo
      ramps it at every physics step.
    - The **feed-forward** motor (:func:`names.feedforward_actuator`): a torque
      equal to its control, held over the period.

    Their sum is clamped to the description's torque limit at the joint
    (``actuatorfrcrange``), so the feed-forward counts against the limit. Actuator
    order: the servos in the description's joint order, then the motors.
    """
    d = description
    servos = []
    for name in d.actuated:
        row, g = d.joints[name], gains[name]
        servo = spec.add_actuator(name=name, target=name, trntype=mujoco.mjtTrn.mjTRN_JOINT)
        servo.dyntype = mujoco.mjtDyn.mjDYN_INTEGRATOR
        servo.gaintype = mujoco.mjtGain.mjGAIN_FIXED
        servo.biastype = mujoco.mjtBias.mjBIAS_AFFINE
        servo.gainprm[0] = g.kp
        servo.biasprm[:3] = [0.0, -g.kp, -g.kv]
        servo.ctrllimited = mujoco.mjtLimited.mjLIMITED_FALSE
        servo.actlimited = mujoco.mjtLimited.mjLIMITED_TRUE
        servo.actrange = [row.lower, row.upper]
        servo.forcelimited = mujoco.mjtLimited.mjLIMITED_FALSE
        servos.append(servo)
        joint = spec.joint(name)
        joint.actfrclimited = mujoco.mjtLimited.mjLIMITED_TRUE
        joint.actfrcrange = [-d.torque_limit, d.torque_limit]
    for name in d.actuated:
        motor = spec.add_actuator(name=N.feedforward_actuator(name), target=name,
                                  trntype=mujoco.mjtTrn.mjTRN_JOINT)
        motor.gainprm[0] = 1.0
        motor.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
        motor.ctrlrange = [-d.torque_limit, d.torque_limit]


def build_spec(description: RobotDescription | None = None, floor: bool = True,
               gains: dict[str, Gains] | None = None) -> mujoco.MjSpec:
    """The robot's MuJoCo model as an editable spec (with a floor plane by default).

    Args:
        description: The robot (default: COMAN, ``load_description()``).
        floor: Add the ground plane.
        gains: Each actuated joint's impedance (default: :func:`servo_gains`).
    """
    d = load_description() if description is None else description
    spec = mujoco.MjSpec()
    spec.modelname = d.name
    spec.compiler.degree = False
    spec.compiler.inertiafromgeom = mujoco.mjtInertiaFromGeom.mjINERTIAFROMGEOM_FALSE
    spec.option.timestep = TIMESTEP
    spec.option.integrator = INTEGRATOR
    spec.option.cone = mujoco.mjtCone.mjCONE_PYRAMIDAL
    spec.visual.global_.offwidth, spec.visual.global_.offheight = 1280, 720

    world = spec.worldbody
    world.add_light(name="sun", pos=[0, 0, 3], dir=[0, 0, -1],
                    type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL)
    if floor:
        spec.add_texture(name="grid", type=mujoco.mjtTexture.mjTEXTURE_2D,
                         builtin=mujoco.mjtBuiltin.mjBUILTIN_CHECKER,
                         rgb1=[0.2, 0.3, 0.4], rgb2=[0.1, 0.2, 0.3], width=512,
                         height=512)
        mat = spec.add_material(name="grid", texrepeat=[1, 1], texuniform=True,
                                reflectance=0.1)
        mat.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = "grid"
        world.add_geom(name=N.FLOOR_GEOM, type=mujoco.mjtGeom.mjGEOM_PLANE,
                       size=[0, 0, 0.05], material="grid", contype=FLOOR_CONTYPE,
                       conaffinity=FLOOR_CONAFFINITY, condim=d.condim, friction=d.friction)

    builder = _Builder(spec, d)
    waist = world.add_body(name=d.root, pos=[0, 0, d.stand_waist_height])
    waist.add_freejoint(name=N.FREE_JOINT)
    builder.set_inertial(waist, d.root)
    builder.add_subtree(waist, d.root, np.zeros(3), np.eye(3))
    builder.add_trunk_visuals(waist, spec.body(d.torso))
    cam = world.add_camera(name=N.TRACK_CAMERA,
                           mode=mujoco.mjtCamLight.mjCAMLIGHT_TRACKCOM,
                           pos=[0.0, -1.8, 0.55])
    cam.alt.type = mujoco.mjtOrientation.mjORIENTATION_XYAXES
    cam.alt.xyaxes = [1, 0, 0, 0, 0.05, 1]

    for name in d.actuated:
        if spec.joint(name) is None:
            raise ModelDefinitionError(
                f"{d.folder}: the actuated joint {name!r} is not below the root "
                f"{d.root!r} in the joints table")
    add_joint_actuators(spec, d, servo_gains(d) if gains is None else gains)

    S, O = mujoco.mjtSensor, mujoco.mjtObj
    for name in d.actuated:
        spec.add_sensor(name=N.joint_pos_sensor(name), type=S.mjSENS_JOINTPOS,
                        objtype=O.mjOBJ_JOINT, objname=name)
        spec.add_sensor(name=N.joint_vel_sensor(name), type=S.mjSENS_JOINTVEL,
                        objtype=O.mjOBJ_JOINT, objname=name)
    for name, kind in ((N.IMU_QUAT_SENSOR, S.mjSENS_FRAMEQUAT),
                       (N.IMU_GYRO_SENSOR, S.mjSENS_GYRO),
                       (N.IMU_ACC_SENSOR, S.mjSENS_ACCELEROMETER)):
        spec.add_sensor(name=name, type=kind, objtype=O.mjOBJ_SITE, objname=N.IMU_SITE)
    for leg in d.legs:
        spec.add_sensor(name=leg.force_sensor, type=S.mjSENS_FORCE,
                        objtype=O.mjOBJ_SITE, objname=leg.ft_frame)
        spec.add_sensor(name=leg.torque_sensor, type=S.mjSENS_TORQUE,
                        objtype=O.mjOBJ_SITE, objname=leg.ft_frame)

    add_stand_keyframe(spec, d, N.STAND_KEYFRAME)
    return spec


def add_stand_keyframe(spec: mujoco.MjSpec, description: RobotDescription, name: str,
                       waist_height: float | None = None,
                       foot_half_width: float | None = None) -> np.ndarray:
    """Add a standing keyframe (see :func:`walking.robot.kinematics.standing_pose`)
    with the soles on the floor and the actuator targets at the pose; returns its
    joint angles.

    Args:
        spec: The robot's spec.
        description: The robot.
        name: The keyframe's name.
        waist_height: Waist origin above the soles [m] (default: the description's).
        foot_half_width: Each ankle's distance from the waist's centre line [m]
            (default: under its hip).
    """
    height = description.stand_waist_height if waist_height is None else waist_height
    q = standing_pose(kinematics(description), height, foot_half_width)
    spec.add_key(name=name, qpos=[0.0, 0.0, height, 1.0, 0.0, 0.0, 0.0, *q],
                 act=list(q), ctrl=[0.0] * (2 * len(q)))
    return q


def compile_model(description: RobotDescription | None = None, floor: bool = True
                  ) -> mujoco.MjModel:
    """The compiled robot (default: COMAN), checked: its joint vector must be the
    description's actuated joints in order."""
    d = load_description() if description is None else description
    model = build_spec(d, floor).compile()
    check_joint_order(model, d)
    return model


def check_joint_order(model: mujoco.MjModel, description: RobotDescription) -> None:
    """Raise ModelDefinitionError unless qpos after the free joint holds the actuated
    joints in the description's order (the code's joint vectors assume it)."""
    for i, name in enumerate(description.actuated):
        if model.jnt_qposadr[model.joint(name).id] != 7 + i:
            raise ModelDefinitionError(
                f"{description.folder}: actuated must list the joints in the order the "
                f"tree puts them (depth first from {description.root!r}, each link's "
                f"children in the order listed): {name!r} is not joint {i} of qpos")
