"""Names in the generated COMAN model: joints, bodies, sites, geoms and sensors.

Joint, link and frame names are those of COMAN's description (``joints.csv``);
the sole plates, the sole boxes, the IMU site and the sensors are this model's own.
Per-foot tuples and dicts are ordered (left, right), like the model plant's masses.
"""

#: The two feet, in the order every per-foot array uses.
FEET = ("left", "right")

_LEG = ("HipSag", "HipLat", "HipYaw", "KneeSag", "AnkLat", "AnkSag")
_ARM = ("ShSag", "ShLat", "ShYaw", "Elbj")

#: Leg joints per side, from the waist down (HipSag -> ... -> AnkSag).
LEG_JOINTS = {
    "left": tuple(f"L{j}" for j in _LEG),
    "right": tuple(f"R{j}" for j in _LEG),
}
#: Waist joints, from the pelvis up (WaistLat's axis is tilted 20 degrees).
WAIST_JOINTS = ("WaistLat", "WaistSag", "WaistYaw")
#: Arm joints per side, from the shoulder out.
ARM_JOINTS = {
    "left": tuple(f"L{j}" for j in _ARM),
    "right": tuple(f"R{j}" for j in _ARM),
}
#: The 23 actuated joints in actuator order (which is also their qpos/qvel order).
ACTUATED_JOINTS = (
    *LEG_JOINTS["left"],
    *LEG_JOINTS["right"],
    *WAIST_JOINTS,
    *ARM_JOINTS["left"],
    *ARM_JOINTS["right"],
)
#: Index of each actuated joint in actuator (and joint-vector) order.
JOINT_INDEX = {name: i for i, name in enumerate(ACTUATED_JOINTS)}
#: Slices of the joint vector holding each leg's six joints.
LEG_SLICES = {"left": slice(0, 6), "right": slice(6, 12)}
WAIST_SLICE = slice(12, 15)
ARM_SLICES = {"left": slice(15, 19), "right": slice(19, 23)}

ROOT_BODY = "Waist"
FREE_JOINT = "root"
#: Upper body above the waist joints (carries the arms).
TORSO_BODY = "DWYTorso"
#: Child of each HipSag: its subtree is the leg of the three-mass model.
HIP_PITCH_LINKS = {"left": "LHipMot", "right": "RHipMot"}
#: Child of each HipLat: its origin is the hip joint centre.
HIP_ROLL_LINKS = {"left": "LThighUpLeg", "right": "RThighUpLeg"}
#: Child of each AnkLat: its origin is the ankle joint centre.
ANKLE_ROLL_LINKS = {"left": "LFootmot", "right": "RFootmot"}
FOOT_BODIES = {"left": "LFoot", "right": "RFoot"}
#: Massless bodies welded to the feet at the ankle F/T frames, carrying the soles.
SOLE_PLATE_BODIES = {"left": "l_sole_plate", "right": "r_sole_plate"}
IMU_BODY = "imu_link"

#: The only robot geoms that collide.
SOLE_GEOMS = {"left": "l_sole_box", "right": "r_sole_box"}
FLOOR_GEOM = "floor"

#: Ankle F/T frames (origin of each sole plate, 0.025 m above the sole).
FT_SITES = {"left": "l_leg_ft", "right": "r_leg_ft"}
#: Sole frames: under the ankle, on the bottom face of the sole.
SOLE_SITES = {"left": "l_sole", "right": "r_sole"}
ANKLE_SITES = {"left": "l_ankle", "right": "r_ankle"}
TOE_SITES = {"left": "l_toe", "right": "r_toe"}
IMU_SITE = "imu"

JOINT_POS_SENSORS = tuple(f"{j}_pos" for j in ACTUATED_JOINTS)
JOINT_VEL_SENSORS = tuple(f"{j}_vel" for j in ACTUATED_JOINTS)
IMU_QUAT_SENSOR = "imu_quat"
IMU_GYRO_SENSOR = "imu_gyro"
IMU_ACC_SENSOR = "imu_acc"
FORCE_SENSORS = {"left": "l_ankle_force", "right": "r_ankle_force"}
TORQUE_SENSORS = {"left": "l_ankle_torque", "right": "r_ankle_torque"}

STAND_KEYFRAME = "stand"
