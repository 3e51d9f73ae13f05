"""Feed-forward joint torques: the inverse dynamics of a planned motion under planned
foot loads.

For the robot's joint-space dynamics ``M(q) qdd + c(q, qd) = S' tau + sum_i J_i' f_i``
(floating base, gravity in ``c``), the torque of each actuated joint that realises a
planned motion ``(q, qd, qdd)`` while the ground pushes on each foot with a planned
force ``f_i`` at a planned centre of pressure ``p_i`` is the joint's row of

    tau = M(q) qdd + c(q, qd) - sum_i J_i(p_i)' f_i

``M qdd + c`` comes from MuJoCo's recursive Newton-Euler (``mj_rne``, plus the
joints' armature times ``qdd``, which ``mj_rne`` leaves out); ``J_i(p_i)`` is the
translational Jacobian of the point ``p_i`` on foot ``i`` (``mj_jac``). The feet's
forces are the plan's shares of the total force the planned motion needs from the
ground (the free joint's translational rows of ``M qdd + c``: the robot's weight
plus its mass times its COM's acceleration), each at its centre of pressure; the
moments are the plan's (a foot's force at its centre of pressure), so only the
total force is matched, not the moment about the COM. In static equilibrium with
consistent centres of pressure both match and this is the static torque of every
joint (gravity and the feet's reactions; ``mj_inverse`` agrees, see the tests).

Joints in the air (arms, waist, a swing leg) get gravity and their own inertia.
The computation runs on a private ``MjData`` (kinematics and RNE only: no
collision, so the tiles cost nothing) once per control period.
"""

import mujoco
import numpy as np

from walking.robot.command import PoseTargets
from walking.robot.description import RobotDescription
from walking.robot.ik import joint_targets
from walking.robot.joint_control import PlannedMotion
from walking.robot.kinematics import RobotKinematics
from walking.robot.rotations import rot_x, rot_y, rot_z


class InverseDynamics:
    """Feed-forward torques of a robot's actuated joints (see the module docstring).

    Args:
        model: The compiled robot.
        description: The robot (its joints, legs and root).
    """

    def __init__(self, model: mujoco.MjModel, description: RobotDescription):
        self.model = model
        self.data = mujoco.MjData(model)
        d = description
        joints = [model.joint(n).id for n in d.actuated]
        self._dofs = model.jnt_dofadr[joints]
        self._feet = [model.body(leg.sole_plate).id for leg in d.legs]
        self._armature = model.dof_armature.copy()
        self._jac = np.zeros((3, model.nv))
        self._rne = np.zeros(model.nv)
        #: The robot's weight [N].
        self.weight = float(model.body_subtreemass[model.body(d.root).id]
                            * -model.opt.gravity[2])
        #: The last call's total ground force (3,) [N], world (plan) frame.
        self.ground_force = np.zeros(3)

    def torques(self, waist_position: np.ndarray, waist_quat: np.ndarray,
                joint_positions: np.ndarray, shares: np.ndarray, cops: np.ndarray,
                base_velocity: np.ndarray | None = None,
                joint_velocities: np.ndarray | None = None,
                base_acceleration: np.ndarray | None = None,
                joint_accelerations: np.ndarray | None = None) -> np.ndarray:
        """Joint torques (n_joints,) [N m] of a planned motion under planned foot loads.

        Args:
            waist_position: The root's position (3,) [m].
            waist_quat: Its attitude (w, x, y, z).
            joint_positions: The actuated joints (n_joints,) [rad].
            shares: Each foot's share (2,) (left, right) of the ground force (summing
                to one; zero for a foot in the air).
            cops: Each foot's centre of pressure (2, 3) [m], same frame as the waist.
            base_velocity: The free joint's velocity (6,): linear (world) and angular
                (root frame) [m/s, rad/s]; default zero.
            joint_velocities: (n_joints,) [rad/s]; default zero.
            base_acceleration: The free joint's acceleration (6,); default zero.
            joint_accelerations: (n_joints,) [rad/s^2]; default zero.
        """
        m, d = self.model, self.data
        d.qpos[:3], d.qpos[3:7] = waist_position, waist_quat
        d.qpos[7:] = joint_positions
        d.qvel[:] = 0.0
        d.qacc[:] = 0.0
        if base_velocity is not None:
            d.qvel[:6] = base_velocity
        if joint_velocities is not None:
            d.qvel[self._dofs] = joint_velocities
        if base_acceleration is not None:
            d.qacc[:6] = base_acceleration
        if joint_accelerations is not None:
            d.qacc[self._dofs] = joint_accelerations
        mujoco.mj_kinematics(m, d)
        mujoco.mj_comPos(m, d)
        mujoco.mj_comVel(m, d)
        mujoco.mj_rne(m, d, 1, self._rne)
        tau = self._rne + self._armature * d.qacc
        self.ground_force = tau[:3].copy()
        shares = np.asarray(shares, dtype=float)
        cops = np.asarray(cops, dtype=float)
        for body, share, cop in zip(self._feet, shares, cops, strict=True):
            if share <= 0.0:
                continue
            mujoco.mj_jac(m, d, self._jac, None, cop, body)
            tau -= self._jac.T @ (share * self.ground_force)
        return tau[self._dofs]


class PlannedFeedforward:
    """The feed-forward torques of each control period (``plant.feedforward``).

    The configuration is the period's commanded one (the joint targets the
    servos ramp to, with every stabilizer's offsets, and the waist at its
    planned position, heading and tilt reference), at the middle of the ramp
    (:class:`~walking.robot.joint_control.PlannedMotion`). With ``dynamic``, the
    velocities and accelerations are the *plan's* own (its waist and feet through
    the IK, without the stabilizers' feedback, whose derivatives would turn the
    feed-forward into a noisy differentiating feedback), and each servo's damping
    acts about the planned joint velocity (``kv qd`` is added); otherwise the
    robot is static (gravity and the loads alone). The feet's loads are the
    shares and centres of pressure the caller gives (``PoseTargets.support_loads``).

    Args:
        model: The compiled robot.
        description: The robot.
        kinematics: Its legs (for the plan's IK).
        stand: The joint angles the legs' are written into (the standing pose).
        dt: The control period [s].
        dynamic: Whether to include the planned motion's dynamics.
    """

    def __init__(self, model: mujoco.MjModel, description: RobotDescription,
                 kinematics: RobotKinematics, stand: np.ndarray, dt: float,
                 dynamic: bool = True):
        self.inverse = InverseDynamics(model, description)
        self.kinematics, self.stand, self.dynamic = kinematics, np.asarray(stand), dynamic
        self._commanded, self._plan = PlannedMotion(dt), PlannedMotion(dt)
        #: The last period's torques (n_joints,) [N m].
        self.last = np.zeros(len(description.actuated))

    def torques(self, targets: PoseTargets, q: np.ndarray, waist_tilt: tuple[float, float],
                shares: np.ndarray, cops: np.ndarray, damping: np.ndarray,
                planned: PoseTargets | None = None,
                planned_q: np.ndarray | None = None) -> np.ndarray:
        """The period's feed-forward torques (n_joints,) [N m].

        Args:
            targets: The period's waist and feet targets (plan frame), as commanded.
            planned: The same before any stabilizer moved them (the framework's):
                the motion whose rates are differentiated; default ``targets``.
            planned_q: Its joint targets at the period's end (n_joints,) [rad],
                ``joint_targets(kinematics, planned, stand)``'s last row, where the
                caller solved them with its own IK (``joint_targets_of``); default
                solved here.
            q: The joint targets at the period's end (n_joints,) [rad].
            waist_tilt: The waist's roll and pitch reference [rad].
            shares: The feet's shares of the ground force (2,).
            cops: Their centres of pressure (2, 3) [m], plan frame.
            damping: The servos' damping kv (n_joints,) [N m s/rad].
        """
        yaw = float(targets.waist_yaw[-1])
        R = rot_z(yaw) @ rot_y(waist_tilt[1]) @ rot_x(waist_tilt[0])
        pose = self._commanded.update(targets.waist[-1], R, q)
        rates = ()
        if self.dynamic:
            planned = targets if planned is None else planned
            if planned_q is None:
                planned_q = joint_targets(self.kinematics, planned, self.stand)[0][-1]
            plan = self._plan.update(planned.waist[-1], rot_z(float(planned.waist_yaw[-1])),
                                     planned_q)
            rates = (plan.base_velocity, plan.qd, plan.base_acceleration, plan.qdd)
        tau = self.inverse.torques(pose.waist, pose.waist_quat, pose.q, shares, cops, *rates)
        if self.dynamic:
            tau = tau + np.asarray(damping, dtype=float) * plan.qd
        self.last = tau
        return tau
