"""Names the MuJoCo model gives to what it adds to any robot description.

The description names the robot's joints, links and frames, and per leg the sole
plate, sole box and F/T sensors the model adds (``robot.toml``); these names are
the builder's own, the same for every robot.
"""

#: The free joint of the root (floating base) body.
FREE_JOINT = "root"
#: The IMU's site (at the origin of the description's IMU link) and its sensors.
IMU_SITE = "imu"
IMU_QUAT_SENSOR = "imu_quat"
IMU_GYRO_SENSOR = "imu_gyro"
IMU_ACC_SENSOR = "imu_acc"
#: The ground plane.
FLOOR_GEOM = "floor"
#: The keyframe of the description's standing pose.
STAND_KEYFRAME = "stand"
#: The camera that follows the robot (renders and videos).
TRACK_CAMERA = "track"


def joint_pos_sensor(joint: str) -> str:
    """The name of an actuated joint's position sensor."""
    return f"{joint}_pos"


def joint_vel_sensor(joint: str) -> str:
    """The name of an actuated joint's velocity sensor."""
    return f"{joint}_vel"


def feedforward_actuator(joint: str) -> str:
    """The name of an actuated joint's feed-forward torque motor (its servo is
    named as the joint)."""
    return f"{joint}_ff"
