"""Static figures of the standing robot that the stabilizers' gain rules need.

:func:`force_difference_stiffness`: how much the difference of the feet's normal
forces changes when one foot's height target moves, in double support (the plant
of the force difference control, ``walking.robot.force_difference``). It is
measured, not modelled: the robot stands on the floor in its standing pose, its
left ankle target is raised and lowered by a couple of millimetres through the
leg IK (the servos, the contact and the body's sway all take part), and the
settled force differences give the slope. One short simulation per robot
description, cached.
"""

from functools import lru_cache

import numpy as np

from walking.robot.description import RobotDescription
from walking.robot.kinematics import kinematics, leg_ik, standing_pose

#: The height offsets of the measurement [m] and how long each is held [s].
PROBE_M, SETTLE_S = 0.002, 0.6


@lru_cache(maxsize=16)
def force_difference_stiffness(description: RobotDescription) -> float:
    """d(F_left - F_right) / d(z_left - z_right) of the standing robot, magnitude [N/m]."""
    from walking.sim.mujoco.humanoid import MujocoHumanoid  # it imports this package

    kin = kinematics(description)
    stand = standing_pose(kin)
    robot = MujocoHumanoid(description=description)
    left = kin.legs[0]

    def difference(dz: float) -> float:
        q = stand.copy()
        ankle = np.array([left.hip[0], left.hip[1],
                          left.ankle_to_sole - description.stand_waist_height + dz])
        q[left.indices] = leg_ik(left, ankle, warn=False)
        robot.reset()
        obs = robot.step(q, SETTLE_S)
        normal = -obs.ankle_forces[:, 2]
        return float(normal[0] - normal[1])

    return abs(difference(PROBE_M) - difference(-PROBE_M)) / (2 * PROBE_M)
