"""What the humanoid's controller measures, and the truth the metrics judge it by.

:class:`Sensing` turns an observation into the framework's plan-frame
measurements (joint encoders, IMU attitude, ankle F/T) and into plan-frame
ground truth; :class:`ZmpComparison` gives each model's ZMP for the true motion
beside the ankle sensors'; :class:`SoleCorners` the soles on the ground;
:func:`sliding_speeds` what the fall diagnosis watches. Ground truth feeds the log
and the metrics only, unless ``plant.ground_truth_state`` says otherwise.
"""

import dataclasses
import math

import numpy as np

from harness.run.humanoid_setup import HumanoidSetup
from walking.models import GRAVITY, ThreeMassModel
from walking.planning.gait import side_index
from walking.robot.frames import Measurement, PlanFrame, measure, yaw_of
from walking.robot.rotations import quat_to_matrix
from walking.robot.sensors import waist_rotation_from_imu
from walking.sim.mujoco.humanoid import HumanoidObservation


class Sensing:
    """Turns observations into plan-frame measurements and plan-frame ground truth."""

    def __init__(self, setup: HumanoidSetup, ground_truth: bool):
        self.setup, self.ground_truth = setup, ground_truth
        self._ankle_up = np.array([0.0, 0.0, setup.geometry.ankle_height])
        self._masses = np.array([*setup.summary["leg_masses"], setup.summary["torso_mass"]])
        self._lipm = setup.controller.mass_names == ("com",)
        self._last_zmp: np.ndarray | None = None
        self._support: tuple = (None, None)  # the last support footstep and its answer

    def planned_support(self, t: float) -> tuple[int, np.ndarray, float]:
        """Support foot at ``t``, its planned ankle (3,) and heading (kept while the
        support footstep stays the same)."""
        foot = self.setup.plan.phase_at(t).stance
        if foot == self._support[0]:
            return self._support[1]
        sole = np.array([foot.x, foot.y, 0.0])
        ankle = self.setup.geometry.ankles_of_soles(
            np.stack([sole, sole]), np.array([foot.yaw, foot.yaw]))[0]
        ankle.setflags(write=False)
        self._support = (foot, (side_index(foot.side), ankle, foot.yaw))
        return self._support[1]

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
            R_w = waist_rotation_from_imu(self.setup.kinematics, obs.imu_quat)
        m = measure(self.setup.kinematics, self.setup.mass_map, obs.joint_positions, R_w,
                    obs.ankle_forces, obs.ankle_torques, stance, ankle, yaw)
        if all(map(math.isfinite, m.zmp.tolist())):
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

    def true_masses(self, parts: dict[str, np.ndarray], frame: PlanFrame) -> np.ndarray:
        """The model's masses (left, torso, right) in truth, plan frame, (3, 2), from
        :meth:`true_parts`: the torso mass for the three-mass model, the whole-body
        COM for the LIPM."""
        torso = parts["com"] if self._lipm else parts["torso"]
        points = frame.point(np.array([parts["legs"][0], torso, parts["legs"][1]]))
        return points[:, :2]


class ZmpComparison:
    """Each model's ZMP for the true motion, against the ankle sensors' ZMP.

    Three-mass: eq. (4) on the true leg and torso COMs at the model's heights;
    LIPM: cart-table on the true COM at its height. Accelerations are central
    differences over the control period, so the result is one period late.
    """

    def __init__(self, three_mass: ThreeMassModel, com_height: float, dt: float):
        self._m = three_mass.masses[[0, 1, 2]]  # legs equal: (left, torso, right)
        self._mz = self._m * three_mass.heights
        self._total = self._m.sum()
        self._zc, self._dt2 = com_height, dt**2
        self._history: list[tuple[float, np.ndarray, np.ndarray, np.ndarray]] = []

    def add(self, t: float, masses: np.ndarray, com: np.ndarray, zmp: np.ndarray
            ) -> dict | None:
        """Add true masses (3, 2) (left, torso, right), COM (2,) and F/T ZMP (2,) at
        ``t``; returns the comparison at the previous sample once there are three."""
        self._history = [*self._history[-2:], (t, masses, com, zmp)]
        if len(self._history) < 3:
            return None
        (_, x0, c0, _), (t1, x1, c1, z1), (_, x2, c2, _) = self._history
        a = (x2 - 2 * x1 + x0) / self._dt2
        ac = (c2 - 2 * c1 + c0) / self._dt2
        three = (self._m @ x1 - self._mz @ a / GRAVITY) / self._total
        lipm = c1 - self._zc * ac / GRAVITY
        return {"time": t1, "zmp_measured": z1, "zmp_three_mass": three, "zmp_lipm": lipm}


class SoleCorners:
    """The corners of both soles on the ground, world frame, (2, 4, 2) [m]."""

    def __init__(self, setup: HumanoidSetup):
        g, s = setup.geometry, setup.summary
        half = 0.5 * np.array([s["foot_length"], s["foot_width"]])
        corners = half * np.array([[1, 1], [-1, 1], [-1, -1], [1, -1]])
        self._local = (g.sole_offsets[:, None, :] + corners).tolist()  # (2, 4, 2), foot frames

    def __call__(self, obs: HumanoidObservation) -> np.ndarray:
        """``soles[:, None, :2] + np.einsum("fij,fcj->fci", R[:, :2, :2], local)`` on
        floats, as einsum sums (onto zero, term by term): bit for bit (tested)."""
        return np.array([
            [(sx + ((0.0 + r00 * lx) + r01 * ly), sy + ((0.0 + r10 * lx) + r11 * ly))
             for lx, ly in local]
            for ((r00, r01), (r10, r11)), (sx, sy), local in zip(
                obs.true_ft_rotations[:, :2, :2].tolist(),
                obs.true_sole_positions[:, :2].tolist(), self._local, strict=True)])


def sliding_speeds(obs: HumanoidObservation, cops: np.ndarray, height: float) -> np.ndarray:
    """Each foot's true horizontal speed (2,) [m/s] at its centre of pressure (``cops``
    in the F/T site frames, ``height`` above the sole; at the sole frame for a foot
    in the air)."""
    out = np.zeros(2)
    local = np.nan_to_num(cops).tolist()
    # the point's offset from the sole frame: site + R (cop, -height) - sole
    offsets = (obs.true_ft_positions - obs.true_sole_positions
               + np.einsum("fij,fj->fi", obs.true_ft_rotations,
                           np.column_stack([local, [-height, -height]])))
    for i, ((wx, wy, wz), (rx, ry, rz), (vx, vy, _)) in enumerate(zip(
            obs.true_sole_angular_velocities.tolist(), offsets.tolist(),
            obs.true_sole_velocities.tolist(), strict=True)):
        # v + w x r, horizontal part
        out[i] = math.hypot(vx + wy * rz - wz * ry, vy + wz * rx - wx * rz)
    return out
