"""The names the MuJoCo model adds to any robot (``walking.sim.mujoco.names``), on COMAN."""

import mujoco
import numpy as np
import pytest

from walking.robot.description import load_description
from walking.sim.mujoco import names as N
from walking.sim.mujoco.model import compile_model

COMAN = load_description()
S, O = mujoco.mjtSensor, mujoco.mjtObj


@pytest.fixture(scope="module")
def model():
    return compile_model()


def test_the_free_joint_is_the_roots_and_comes_first(model):
    j = model.joint(N.FREE_JOINT)
    assert j.id == 0 and j.type[0] == mujoco.mjtJoint.mjJNT_FREE
    assert model.body(j.bodyid[0]).name == COMAN.root


def test_the_imu_site_and_its_three_sensors(model):
    site = model.site(N.IMU_SITE)
    assert model.body(site.bodyid[0]).name == COMAN.imu_body
    np.testing.assert_array_equal(site.pos, 0.0)  # at the origin of the IMU's link
    for name, kind in ((N.IMU_QUAT_SENSOR, S.mjSENS_FRAMEQUAT), (N.IMU_GYRO_SENSOR, S.mjSENS_GYRO),
                       (N.IMU_ACC_SENSOR, S.mjSENS_ACCELEROMETER)):
        sensor = model.sensor(name)
        assert sensor.type[0] == kind
        assert (sensor.objtype[0], sensor.objid[0]) == (O.mjOBJ_SITE, site.id)


def test_every_actuated_joint_has_a_position_and_a_velocity_sensor(model):
    assert N.joint_pos_sensor("LKneeSag") == "LKneeSag_pos"
    assert N.joint_vel_sensor("LKneeSag") == "LKneeSag_vel"
    for joint in COMAN.actuated:
        j = model.joint(joint).id
        for name, kind in ((N.joint_pos_sensor(joint), S.mjSENS_JOINTPOS),
                           (N.joint_vel_sensor(joint), S.mjSENS_JOINTVEL)):
            sensor = model.sensor(name)
            assert sensor.type[0] == kind
            assert (sensor.objtype[0], sensor.objid[0]) == (O.mjOBJ_JOINT, j)


def test_the_floor_the_stand_keyframe_and_the_camera(model):
    floor = model.geom(N.FLOOR_GEOM)
    assert floor.type[0] == mujoco.mjtGeom.mjGEOM_PLANE and floor.bodyid[0] == 0
    key = model.key(N.STAND_KEYFRAME)
    assert key.qpos[2] == pytest.approx(COMAN.stand_waist_height)
    # the servos' targets are their activations; no ramp and no feed-forward at rest
    np.testing.assert_array_equal(key.act, key.qpos[7:])
    np.testing.assert_array_equal(key.ctrl, np.zeros(2 * len(COMAN.actuated)))
    cam = model.camera(N.TRACK_CAMERA)
    assert model.cam_mode[cam.id] == mujoco.mjtCamLight.mjCAMLIGHT_TRACKCOM


def test_without_a_floor_there_is_no_floor_geom():
    model = compile_model(floor=False)
    with pytest.raises(KeyError):
        model.geom(N.FLOOR_GEOM)
    model.joint(N.FREE_JOINT)  # the rest is there
    model.key(N.STAND_KEYFRAME)


def test_the_builders_names_are_distinct_from_the_descriptions(model):
    own = [N.FREE_JOINT, N.IMU_SITE, N.IMU_QUAT_SENSOR, N.IMU_GYRO_SENSOR, N.IMU_ACC_SENSOR,
           N.FLOOR_GEOM, N.STAND_KEYFRAME, N.TRACK_CAMERA]
    assert len(set(own)) == len(own)
    described = set(COMAN.joints) | set(COMAN.links) | {j.child for j in COMAN.joints.values()}
    assert not set(own) & described
    sensors = [model.sensor(i).name for i in range(model.nsensor)]
    assert len(set(sensors)) == len(sensors)


def test_every_joint_has_its_servo_and_its_feed_forward_motor(model):
    for joint in COMAN.actuated:
        j = model.joint(joint).id
        for name in (joint, N.feedforward_actuator(joint)):
            act = model.actuator(name)
            assert (act.trntype[0], act.trnid[0]) == (mujoco.mjtTrn.mjTRN_JOINT, j)
