"""COMAN generated in code with ``mujoco.MjSpec`` from the figures of ``joints.csv``.

The kinematic tree follows the tables' parent/child columns from ``Waist`` (a free
joint; ``base_link`` is skipped):

- the 23 joints of the paper (``constants.ACTUATED_JOINTS``) are hinges;
- every other joint whose child has mass (the IMU link; forearm, wrist and hand
  beyond the four arm joints) welds a jointless child body, so its mass counts;
- fixed joints to massless frames (torso, gaze, soles, toes, foot corners) are
  sites; the ankle F/T frames are massless bodies welded to the feet ("sole
  plates") carrying the sole boxes and the F/T sites, so the ankle sensors read
  the ground wrench alone, not the foot's own weight.

Inertia comes only from ``links.csv`` (``inertiafromgeom`` false, every geom
massless). Only the two sole boxes and the floor collide; the other shapes are
visual, so a render looks like a robot. The figures used by the physics and the
controller live here as module constants.
"""

import mujoco
import numpy as np

from walking.sim.coman import constants as C
from walking.sim.coman.figures import (
    JointRow,
    joint_table,
    link_table,
    matrix_to_quat,
)
from walking.sim.coman.kinematics import leg_geometry, leg_ik

#: Physics step [s] and integrator.
TIMESTEP = 0.001
INTEGRATOR = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
#: Position-actuator gains of the leg joints: kp [N m/rad], kv [N m s/rad].
LEG_KP = 1000.0
LEG_KV = 20.0
#: Gains of the waist and arm joints (half the legs').
UPPER_KP = 500.0
UPPER_KV = 10.0
#: Actuator torque limit [N m] (COMAN's nominal effort limit).
TORQUE_LIMIT = 50.0
#: Rotor inertia [kg m^2] and passive damping [N m s/rad] of every actuated joint;
#: without armature the light swing ankle chatters under a stiff PD.
ARMATURE = 0.02
JOINT_DAMPING = 0.5
#: Sliding, torsional, rolling friction of soles and floor.
FRICTION = (1.0, 0.005, 0.0001)
CONDIM = 3
#: Contact softness of the soles (time constant [s], damping ratio); the soles
#: have geom priority, so their friction and solref hold on any terrain.
SOLE_SOLREF = (0.005, 1.0)
#: Half the sole box's thickness [m] (its length and width come from the foot
#: corner frames of joints.csv).
SOLE_HALF_THICKNESS = 0.02
#: Collision bits: the floor (and any default terrain geom) has contype 1; the
#: soles only have conaffinity 1, so they touch terrain but not each other.
SOLE_CONTYPE, SOLE_CONAFFINITY = 0, 1
FLOOR_CONTYPE, FLOOR_CONAFFINITY = 1, 0

#: Standing pose: waist origin above the soles [m], shoulder roll magnitude
#: [rad] (abduction), elbow [rad] (negative is flexed).
STAND_WAIST_HEIGHT = 0.48
STAND_SHOULDER_ROLL = 0.15
STAND_ELBOW = -0.4

_SIDE = {"L": "left", "R": "right"}
_FT_FRAMES = {C.FT_SITES[s]: s for s in C.FEET}
_RGBA = {
    "leg": (0.25, 0.28, 0.33, 1.0),
    "arm": (0.25, 0.28, 0.33, 1.0),
    "trunk": (0.85, 0.85, 0.88, 1.0),
    "sole": (0.75, 0.3, 0.2, 1.0),
}


def stand_joint_angles(waist_height: float = STAND_WAIST_HEIGHT,
                       foot_half_width: float | None = None) -> np.ndarray:
    """The 23 joint angles (actuator order) of the standing pose [rad].

    Each ankle straight below its hip centre (or ``foot_half_width`` to the side of
    the waist's centre line), the sole ``waist_height`` below the waist origin,
    feet flat; waist joints at zero; arms slightly abducted and bent.
    """
    q = np.zeros(len(C.ACTUATED_JOINTS))
    for side in C.FEET:
        g = leg_geometry(side)
        y = g.hip[1] if foot_half_width is None else np.sign(g.hip[1]) * foot_half_width
        ankle = np.array([g.hip[0], y, g.ankle_to_sole - waist_height])
        q[C.LEG_SLICES[side]] = leg_ik(side, ankle)
    q[C.JOINT_INDEX["LShLat"]] = STAND_SHOULDER_ROLL
    q[C.JOINT_INDEX["RShLat"]] = -STAND_SHOULDER_ROLL
    q[C.JOINT_INDEX["LElbj"]] = STAND_ELBOW
    q[C.JOINT_INDEX["RElbj"]] = STAND_ELBOW
    return q


def sole_box(side: str) -> tuple[np.ndarray, np.ndarray]:
    """Centre (3,) in the foot frame and half sizes (3,) of one sole box [m].

    The footprint spans the four foot-corner frames (relative to the sole frame);
    the box's bottom face lies on the sole frame.
    """
    table = joint_table()
    p = side[0]
    sole = np.array(table[f"{p}_sole_joint"].pos)
    corners = np.array([
        table[f"{p}_foot_{a}_{b}_joint"].pos
        for a in ("upper", "lower") for b in ("left", "right")
    ])
    lo, hi = corners.min(axis=0), corners.max(axis=0)
    centre = sole + np.array([(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2,
                              SOLE_HALF_THICKNESS])
    half = np.array([(hi[0] - lo[0]) / 2, (hi[1] - lo[1]) / 2, SOLE_HALF_THICKNESS])
    return centre, half


def _set_inertial(body: mujoco.MjsBody, name: str) -> None:
    link = link_table()[name]
    body.explicitinertial = True
    body.mass = link.mass
    body.ipos = link.com
    body.fullinertia = link.inertia


def _visual(body: mujoco.MjsBody, group: str, **kwargs) -> None:
    body.add_geom(contype=0, conaffinity=0, mass=0.0, group=1, rgba=_RGBA[group],
                  **kwargs)


def _group(name: str) -> str:
    if any(k in name for k in ("Hip", "Thigh", "Leg", "Foot", "Ank", "Knee")):
        return "leg"
    if any(k in name for k in ("Sh", "Elb", "Forearm", "Wr", "Hand")):
        return "arm"
    return "trunk"


def _children(link: str) -> list[JointRow]:
    rows = [r for r in joint_table().values() if r.parent == link]
    order = {name: i for i, name in enumerate(C.ACTUATED_JOINTS)}
    # Jointless children first; hinges in actuator order, so qpos follows it.
    return sorted(rows, key=lambda r: order.get(r.name, -1))


def _add_subtree(body: mujoco.MjsBody, link: str, pos: np.ndarray, rot: np.ndarray,
                 links: dict) -> None:
    """Add the children of frame ``link``, placed at (pos, rot) in ``body``."""
    for row in _children(link):
        child_pos = pos + rot @ np.array(row.pos)
        child_rot = rot @ row.rotation
        quat = matrix_to_quat(child_rot)
        if row.name in C.JOINT_INDEX or row.child in links:
            child = body.add_body(name=row.child, pos=child_pos, quat=quat)
            _set_inertial(child, row.child)
            if row.name in C.JOINT_INDEX:
                child.add_joint(
                    name=row.name, type=mujoco.mjtJoint.mjJNT_HINGE, axis=row.axis,
                    range=[row.lower, row.upper],
                    limited=mujoco.mjtLimited.mjLIMITED_TRUE,
                    armature=ARMATURE, damping=JOINT_DAMPING,
                )
            _add_link_visual(child, row.child)
            _add_subtree(child, row.child, np.zeros(3), np.eye(3), links)
        elif row.child in _FT_FRAMES:
            _add_sole_plate(body, _FT_FRAMES[row.child], child_pos, quat)
        else:
            body.add_site(name=row.child, pos=child_pos, quat=quat, size=[0.005])
            _add_subtree(body, row.child, child_pos, child_rot, links)


def _add_link_visual(body: mujoco.MjsBody, link: str) -> None:
    group = _group(link)
    radius = {"leg": 0.03, "arm": 0.025, "trunk": 0.04}[group]
    for row in _children(link):
        if row.name in C.JOINT_INDEX or row.child in link_table():
            end = np.array(row.pos)
            if np.linalg.norm(end) > 0.01:
                _visual(body, group, type=mujoco.mjtGeom.mjGEOM_CAPSULE,
                        size=[radius, 0, 0], fromto=[0, 0, 0, *end])
    if link in C.FOOT_BODIES.values():
        _visual(body, "leg", type=mujoco.mjtGeom.mjGEOM_CAPSULE, size=[0.025, 0, 0],
                fromto=[0, 0, 0, 0, 0, -0.05])
    if link == C.IMU_BODY:
        body.add_site(name=C.IMU_SITE, size=[0.01])


def _add_sole_plate(foot: mujoco.MjsBody, side: str, pos: np.ndarray,
                    quat: np.ndarray) -> None:
    plate = foot.add_body(name=C.SOLE_PLATE_BODIES[side], pos=pos, quat=quat)
    plate.explicitinertial = True
    plate.mass = 0.0
    plate.add_site(name=C.FT_SITES[side], size=[0.01])
    centre, half = sole_box(side)
    plate.add_geom(
        name=C.SOLE_GEOMS[side], type=mujoco.mjtGeom.mjGEOM_BOX, size=half,
        pos=centre - pos, mass=0.0, contype=SOLE_CONTYPE, conaffinity=SOLE_CONAFFINITY,
        condim=CONDIM, friction=FRICTION, solref=SOLE_SOLREF, priority=1,
        rgba=_RGBA["sole"],
    )


def _add_trunk_visuals(waist: mujoco.MjsBody, torso: mujoco.MjsBody) -> None:
    hip = leg_geometry("left").hip
    _visual(waist, "trunk", type=mujoco.mjtGeom.mjGEOM_BOX,
            size=[0.06, hip[1] + 0.02, 0.04], pos=[-0.01, 0, 0.03])
    shoulder = np.array(joint_table()["LShSag"].pos)
    # Chest box from the waist joints up to the shoulders, a head above them.
    _visual(torso, "trunk", type=mujoco.mjtGeom.mjGEOM_BOX,
            size=[0.07, shoulder[1], shoulder[2] / 2 + 0.02],
            pos=[shoulder[0], 0, shoulder[2] / 2])
    _visual(torso, "trunk", type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[0.055, 0, 0],
            pos=[shoulder[0], 0, shoulder[2] + 0.055])


def build_coman(floor: bool = True) -> mujoco.MjSpec:
    """COMAN's MuJoCo model as an editable spec (with a floor plane by default)."""
    spec = mujoco.MjSpec()
    spec.modelname = "coman"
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
        world.add_geom(name=C.FLOOR_GEOM, type=mujoco.mjtGeom.mjGEOM_PLANE,
                       size=[0, 0, 0.05], material="grid", contype=FLOOR_CONTYPE,
                       conaffinity=FLOOR_CONAFFINITY, condim=CONDIM, friction=FRICTION)

    links = link_table()
    waist = world.add_body(name=C.ROOT_BODY, pos=[0, 0, STAND_WAIST_HEIGHT])
    waist.add_freejoint(name=C.FREE_JOINT)
    _set_inertial(waist, C.ROOT_BODY)
    _add_subtree(waist, C.ROOT_BODY, np.zeros(3), np.eye(3), links)
    _add_trunk_visuals(waist, spec.body(C.TORSO_BODY))
    cam = world.add_camera(name="track", mode=mujoco.mjtCamLight.mjCAMLIGHT_TRACKCOM,
                           pos=[0.0, -1.8, 0.55])
    cam.alt.type = mujoco.mjtOrientation.mjORIENTATION_XYAXES
    cam.alt.xyaxes = [1, 0, 0, 0, 0.05, 1]

    for name in C.ACTUATED_JOINTS:
        row = joint_table()[name]
        leg = name in C.LEG_JOINTS["left"] or name in C.LEG_JOINTS["right"]
        act = spec.add_actuator(name=name, target=name,
                                trntype=mujoco.mjtTrn.mjTRN_JOINT)
        kp, kv = (LEG_KP, LEG_KV) if leg else (UPPER_KP, UPPER_KV)
        act.set_to_position(kp=kp, kv=kv)
        act.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
        act.ctrlrange = [row.lower, row.upper]
        act.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
        act.forcerange = [-TORQUE_LIMIT, TORQUE_LIMIT]

    S, O = mujoco.mjtSensor, mujoco.mjtObj
    for name, pos_name, vel_name in zip(C.ACTUATED_JOINTS, C.JOINT_POS_SENSORS,
                                        C.JOINT_VEL_SENSORS, strict=True):
        spec.add_sensor(name=pos_name, type=S.mjSENS_JOINTPOS, objtype=O.mjOBJ_JOINT,
                        objname=name)
        spec.add_sensor(name=vel_name, type=S.mjSENS_JOINTVEL, objtype=O.mjOBJ_JOINT,
                        objname=name)
    for name, kind in ((C.IMU_QUAT_SENSOR, S.mjSENS_FRAMEQUAT),
                       (C.IMU_GYRO_SENSOR, S.mjSENS_GYRO),
                       (C.IMU_ACC_SENSOR, S.mjSENS_ACCELEROMETER)):
        spec.add_sensor(name=name, type=kind, objtype=O.mjOBJ_SITE, objname=C.IMU_SITE)
    for side in C.FEET:
        spec.add_sensor(name=C.FORCE_SENSORS[side], type=S.mjSENS_FORCE,
                        objtype=O.mjOBJ_SITE, objname=C.FT_SITES[side])
        spec.add_sensor(name=C.TORQUE_SENSORS[side], type=S.mjSENS_TORQUE,
                        objtype=O.mjOBJ_SITE, objname=C.FT_SITES[side])

    add_stand_keyframe(spec, C.STAND_KEYFRAME)
    return spec


def add_stand_keyframe(spec: mujoco.MjSpec, name: str,
                       waist_height: float = STAND_WAIST_HEIGHT,
                       foot_half_width: float | None = None) -> np.ndarray:
    """Add a standing keyframe (see :func:`stand_joint_angles`) with the soles on
    the floor and the actuator targets at the pose; returns its joint angles."""
    q = stand_joint_angles(waist_height, foot_half_width)
    spec.add_key(name=name, qpos=[0.0, 0.0, waist_height, 1.0, 0.0, 0.0, 0.0, *q],
                 ctrl=list(q))
    return q


def compile_coman(floor: bool = True) -> mujoco.MjModel:
    """The compiled COMAN model."""
    return build_coman(floor).compile()
