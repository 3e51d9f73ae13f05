"""A humanoid in MuJoCo as a simulator backend: joint targets in, sensor readings out.

Any robot description (``walking.robot.description``) built by
``walking.sim.mujoco.model``; COMAN by default.

Each joint is torque-controlled inside MuJoCo at the physics rate
(``walking.sim.mujoco.model.add_joint_actuators``): an impedance about a target
that MuJoCo ramps, plus a feed-forward torque, their sum clamped to the torque
limit. A control period is one ``mj_step(m, d, nstep=k)`` call (split where a
push starts or ends inside it): :meth:`MujocoHumanoid.step_ramp` ramps the
targets to the period's end values (or through a few, one per equal slice) with
the period's feed-forward torques; :meth:`MujocoHumanoid.step` and
:meth:`MujocoHumanoid.step_targets` hold targets (steps), as a position servo
would. Pushes act on the waist body through
``xfrc_applied`` during windows of physics steps ``[start, start + duration)``;
there may be several (a ramp of pushes), and overlapping ones add up.

Observations are taken on a state made consistent by ``mj_forward`` (``mj_step``
leaves the sensors one physics step behind the integrated state), which does not
change the trajectory.

Divergence: when the state blows up (a huge push, say), MuJoCo warns (bad qpos,
qvel or qacc), resets the data to the model's default pose and carries on. The
backend watches those warning counters and the state's finiteness after every
``mj_step`` call; on divergence it restores the state from before the control
period (so the observation is the last sane one) and :meth:`MujocoHumanoid.fallen`
says ``"simulation diverged"``. MuJoCo's warnings go to Python's ``logging``
(logger ``mujoco``) instead of its default handler, which writes
``MUJOCO_LOG.TXT`` into the current directory.
"""

import copy
import logging
from dataclasses import dataclass

import mujoco
import numpy as np

from walking.exceptions import StateError
from walking.robot.description import RobotDescription, load_description
from walking.sim.mujoco import names as N
from walking.sim.mujoco.falls import fallen
from walking.sim.mujoco.model import compile_model

#: ``fallen()``'s reason when the simulation blew up.
DIVERGED = "simulation diverged"
#: MuJoCo's warnings that mean the state is no longer physical.
_DIVERGENCE_WARNINGS = [int(mujoco.mjtWarning.mjWARN_BADQPOS),
                        int(mujoco.mjtWarning.mjWARN_BADQVEL),
                        int(mujoco.mjtWarning.mjWARN_BADQACC)]
_LOG = logging.getLogger("mujoco")


def _route_mujoco_warnings() -> None:
    """Send MuJoCo's warnings to ``logging`` (no MUJOCO_LOG.TXT in the current directory)."""
    mujoco.set_mju_user_warning(_LOG.warning)


@dataclass(frozen=True)
class HumanoidObservation:
    """Sensor readings of the humanoid, and ground truth for logging and metrics.

    Per-foot arrays are ordered (left, right); joint arrays follow the
    description's ``actuated`` order.

    Attributes:
        time: Simulation time [s].
        joint_positions: Joint encoders (n_joints,) [rad].
        joint_velocities: Joint velocities (n_joints,) [rad/s].
        imu_quat: IMU frame attitude (w, x, y, z) (see
            ``walking.robot.sensors.base_orientation_from_imu`` for the waist's).
        gyro: Angular velocity in the IMU frame (3,) [rad/s].
        accelerometer: Specific force in the IMU frame (3,) [m/s^2] (upright at
            rest COMAN's reads +9.81 on the IMU's y axis).
        ankle_forces: Raw ankle F/T forces (2, 3) [N], in each F/T site frame
            (the foot's force on the sole plate: minus the ground reaction).
        ankle_torques: Raw ankle F/T torques (2, 3) [N m] about the F/T sites.
        true_waist_position: Ground truth: waist origin (3,) [m].
        true_waist_quat: Ground truth: waist attitude (w, x, y, z).
        true_com: Ground truth: whole-body COM (3,) [m].
        true_com_velocity: Ground truth: whole-body COM velocity (3,) [m/s].
        true_sole_positions: Ground truth: sole frames (2, 3) [m] (under the
            ankles, on the soles' bottom faces).
        true_ft_positions: Ground truth: ankle F/T sites (2, 3) [m].
        true_ft_rotations: Ground truth: ankle F/T site rotations (2, 3, 3).
        push_force: External force on the waist in the last physics step (3,) [N].
        true_leg_coms: Ground truth: each leg's COM (the subtree from its leg link,
            the hip pitch joint's child, down), (2, 3) [m].
        true_sole_velocities: Ground truth: each sole frame's linear velocity
            (2, 3) [m/s], world frame.
        true_sole_angular_velocities: Ground truth: each sole's angular velocity
            (2, 3) [rad/s], world frame.
    """

    time: float
    joint_positions: np.ndarray
    joint_velocities: np.ndarray
    imu_quat: np.ndarray
    gyro: np.ndarray
    accelerometer: np.ndarray
    ankle_forces: np.ndarray
    ankle_torques: np.ndarray
    true_waist_position: np.ndarray
    true_waist_quat: np.ndarray
    true_com: np.ndarray
    true_com_velocity: np.ndarray
    true_sole_positions: np.ndarray
    true_ft_positions: np.ndarray
    true_ft_rotations: np.ndarray
    push_force: np.ndarray
    true_leg_coms: np.ndarray | None = None
    true_sole_velocities: np.ndarray | None = None
    true_sole_angular_velocities: np.ndarray | None = None


def _sensor_slice(model: mujoco.MjModel, name: str) -> slice:
    s = model.sensor(name)
    return slice(int(s.adr[0]), int(s.adr[0] + s.dim[0]))


class MujocoHumanoid:
    """A humanoid in MuJoCo driven by joint position targets.

    Args:
        model: The compiled robot (default: :func:`compile_model` of
            ``description``).
        description: The robot the model was built from (default: COMAN).
    """

    def __init__(self, model: mujoco.MjModel | None = None,
                 description: RobotDescription | None = None) -> None:
        self.description = d = load_description() if description is None else description
        # a private copy: the servos' gains change at run time (set_stiffness)
        self.model = compile_model(d) if model is None else copy.deepcopy(model)
        self.data = mujoco.MjData(self.model)
        m = self.model
        self._waist = m.body(d.root).id
        self._soles = [m.site(leg.sole_frame).id for leg in d.legs]
        self._fts = [m.site(leg.ft_frame).id for leg in d.legs]
        self._legs = [m.body(leg.link).id for leg in d.legs]
        self._qpos = self._sensor_block(tuple(N.joint_pos_sensor(j) for j in d.actuated))
        self._qvel = self._sensor_block(tuple(N.joint_vel_sensor(j) for j in d.actuated))
        self._quat = _sensor_slice(m, N.IMU_QUAT_SENSOR)
        self._gyro = _sensor_slice(m, N.IMU_GYRO_SENSOR)
        self._acc = _sensor_slice(m, N.IMU_ACC_SENSOR)
        # (2, 3) sensordata indices: one fancy index reads both feet
        self._force = np.array([np.arange(sl.start, sl.stop) for sl in (
            _sensor_slice(m, leg.force_sensor) for leg in d.legs)])
        self._torque = np.array([np.arange(sl.start, sl.stop) for sl in (
            _sensor_slice(m, leg.torque_sensor) for leg in d.legs)])
        self._n = n = len(d.actuated)
        servos = np.array([m.actuator(j).id for j in d.actuated])
        motors = np.array([m.actuator(N.feedforward_actuator(j)).id for j in d.actuated])
        if not (np.array_equal(servos, np.arange(n))
                and np.array_equal(motors, np.arange(n, 2 * n))):
            raise StateError("the model's actuators must be the joints' servos, then their "
                             "feed-forward motors (walking.sim.mujoco.model)")
        self._servo, self._ff = slice(0, n), slice(n, 2 * n)
        self._act = m.actuator_actadr[servos]
        self._act_lo, self._act_hi = m.actuator_actrange[servos].T
        self._dofs = m.jnt_dofadr[[m.joint(j).id for j in d.actuated]]
        self._kp = m.actuator_gainprm[servos, 0].copy()
        self._kv = -m.actuator_biasprm[servos, 2].copy()
        self._stiffness: bytes | None = None  # the scales' bytes last written
        self._steps = 0
        self._slice_memo: dict[tuple[int, float, float], tuple[np.ndarray, np.ndarray]] = {}
        self._pushes: list[tuple[int, int, np.ndarray]] = []
        self._fresh = False
        self._diverged = False
        self._state_spec = mujoco.mjtState.mjSTATE_INTEGRATION
        self._saved = np.empty(mujoco.mj_stateSize(m, self._state_spec))
        _route_mujoco_warnings()

    def _sensor_block(self, names: tuple[str, ...]) -> np.ndarray:
        return np.array([self.model.sensor(n).adr[0] for n in names])

    @property
    def dt(self) -> float:
        """Physics step [s]."""
        return float(self.model.opt.timestep)

    @property
    def time(self) -> float:
        """Simulation time [s]."""
        return float(self.data.time)

    def reset(self, keyframe: str = N.STAND_KEYFRAME) -> HumanoidObservation:
        """Restart from a keyframe (state and actuator targets), with no push."""
        mujoco.mj_resetDataKeyframe(self.model, self.data, self.model.key(keyframe).id)
        self._stiffness = None
        self.set_stiffness(np.ones(self._n))
        self._steps = int(round(self.data.time / self.dt))
        self._pushes = []
        self._fresh = False
        self._diverged = False
        return self.observation()

    def set_push(self, start_s: float, duration_s: float, force: np.ndarray) -> None:
        """Push the waist with a world-frame force (3,) [N] during a time window.

        The window is rounded to physics steps. Each call adds a window (a later
        call does not replace an earlier one; where windows overlap their forces
        add); :meth:`reset` removes them all.
        """
        force = np.asarray(force, dtype=float)
        if force.shape != (3,) or not np.all(np.isfinite(force)):
            raise StateError(f"push force must be 3 finite numbers, got {force!r}")
        start = int(round(start_s / self.dt))
        self._pushes.append((start, start + int(round(duration_s / self.dt)), force))

    def clear_pushes(self) -> None:
        """Remove every push window (one under way keeps its force for this step)."""
        self._pushes = []

    def push(self, force: np.ndarray, duration: float) -> None:
        """Push the waist with ``force`` (3,) [N] from now for ``duration`` [s]."""
        self.set_push(self._steps * self.dt, duration, force)

    @property
    def n_joints(self) -> int:
        """Number of actuated joints (each has a servo and a feed-forward motor)."""
        return self._n

    @property
    def targets(self) -> np.ndarray:
        """The servos' current joint targets (n_joints,) [rad] (their activations)."""
        return self.data.act[self._act].copy()

    @property
    def joint_torques(self) -> np.ndarray:
        """Each actuated joint's total actuator torque (n_joints,) [N m] in the last
        physics step: servo plus feed-forward, clamped to the torque limit."""
        return self.data.qfrc_actuator[self._dofs].copy()

    @property
    def damping(self) -> np.ndarray:
        """The servos' current damping kv (n_joints,) [N m s/rad]."""
        return -self.model.actuator_biasprm[self._servo, 2].copy()

    def set_stiffness(self, scale: np.ndarray) -> None:
        """Scale each servo's stiffness (n_joints,) from its nominal kp, and its damping
        kv by the square root of that (the same damping ratio on the same inertia),
        from the next physics step on; :meth:`reset` restores the nominal gains."""
        scale = np.asarray(scale, dtype=float)
        key = scale.tobytes()
        if key == self._stiffness and scale.shape == (self._n,):
            return  # as set last (most periods): nothing to write
        scale = self._check(scale, "stiffness scales")
        if np.any(scale <= 0):
            raise StateError(f"stiffness scales must be positive, got {scale}")
        kp, kv = self._kp * scale, self._kv * np.sqrt(scale)
        m = self.model
        m.actuator_gainprm[self._servo, 0] = kp
        m.actuator_biasprm[self._servo, 1] = -kp
        m.actuator_biasprm[self._servo, 2] = -kv
        self._stiffness = key

    def _check(self, values: np.ndarray, what: str, rows: bool = False) -> np.ndarray:
        a = np.asarray(values, dtype=float)
        shape_ok = (a.ndim == 2 and a.shape[1] == self._n and len(a)) if rows else (
            a.shape == (self._n,))
        if not shape_ok or not np.all(np.isfinite(a)):
            want = f"(k, {self._n})" if rows else f"{self._n}"
            raise StateError(f"{what} must be {want} finite numbers, got shape {a.shape}")
        return a

    def _set_feedforward(self, feedforward: np.ndarray | None) -> None:
        self.data.ctrl[self._ff] = (0.0 if feedforward is None
                                    else self._check(feedforward, "feed-forward torques"))

    def step(self, joint_targets: np.ndarray, duration: float,
             feedforward: np.ndarray | None = None) -> HumanoidObservation:
        """Hold joint targets (n_joints,) [rad] for ``round(duration / dt)`` physics
        steps (the servos' targets jump there), with feed-forward torques (n_joints,)
        [N m] (default none)."""
        targets = self._check(joint_targets, "joint targets")
        self._set_feedforward(feedforward)
        self._hold(targets)
        self._advance(max(int(round(duration / self.dt)), 1))
        return self.observation()

    def _hold(self, targets: np.ndarray) -> None:
        self.data.act[self._act] = np.clip(targets, self._act_lo, self._act_hi)
        self.data.ctrl[self._servo] = 0.0

    def step_targets(self, joint_targets: np.ndarray, duration: float,
                     feedforward: np.ndarray | None = None) -> HumanoidObservation:
        """Apply k joint-target vectors (k, n_joints) [rad] in turn over ``duration``
        [s], each held (a step) during its slice.

        The ``round(duration / dt)`` physics steps are split into k slices as equal
        as whole steps allow; target j is held during slice j.
        """
        targets = self._check(joint_targets, "joint targets", rows=True)
        self._set_feedforward(feedforward)
        for target, a, b in zip(targets, *self._slices(len(targets), duration), strict=True):
            if b > a:
                self._hold(target)
                self._advance(int(b - a))
        return self.observation()

    def ankle_wrenches(self) -> tuple[np.ndarray, np.ndarray]:
        """The raw ankle F/T forces and torques (2, 3) of the last physics step, as
        MuJoCo left them (no ``mj_forward``: one physics step old, cheap)."""
        s = self.data.sensordata
        return s[self._force], s[self._torque]

    def step_ramp(self, joint_targets: np.ndarray, duration: float,
                  feedforward: np.ndarray | None = None, observe: bool = True
                  ) -> HumanoidObservation | None:
        """Ramp the servos' targets through k joint-target vectors (k, n_joints) (or
        one, (n_joints,)) [rad] over ``duration`` [s], with feed-forward torques
        (n_joints,) [N m] held over it (default none).

        Each target is reached at the end of its slice (the period split as
        :meth:`step_targets` splits it), linearly from where the previous one
        ended: MuJoCo integrates the rate at every physics step (the servos'
        activations), so a period is one ``mj_step`` call per slice and no
        Python runs at the physics rate. With ``observe`` False nothing is
        observed (None is returned; :meth:`ankle_wrenches` still reads the F/T).
        """
        targets = np.atleast_2d(np.asarray(joint_targets, dtype=float))
        targets = self._check(targets, "joint targets", rows=True)
        self._set_feedforward(feedforward)
        for target, a, b in zip(targets, *self._slices(len(targets), duration), strict=True):
            if b > a:
                goal = np.clip(target, self._act_lo, self._act_hi)
                self.data.ctrl[self._servo] = (goal - self.data.act[self._act]) / (
                    (b - a) * self.dt)
                self._advance(int(b - a))
                if not self._diverged:  # exactly there (no round-off drift)
                    self.data.act[self._act] = goal
        self.data.ctrl[self._servo] = 0.0
        return self.observation() if observe else None

    def _slices(self, k: int, duration: float) -> tuple[np.ndarray, np.ndarray]:
        """Each of ``k`` slices' first and end physics steps (k,) (kept per ``(k,
        duration)`` and physics step: a trial asks for the same every period)."""
        dt = self.dt
        key = (k, duration, dt)
        found = self._slice_memo.get(key)
        if found is None:
            if len(self._slice_memo) > 64:
                self._slice_memo.clear()
            n = max(int(round(duration / dt)), 1)
            bounds = np.round(np.linspace(0, n, k + 1)).astype(int)
            bounds.setflags(write=False)
            found = self._slice_memo[key] = (bounds[:-1], bounds[1:])
        return found

    @property
    def diverged(self) -> bool:
        """Whether the simulation blew up (the state is the last one before it)."""
        return self._diverged

    def _advance(self, n: int) -> None:
        """``n`` physics steps, split where a push starts or ends; on divergence, the
        state from before them is restored and no more steps are taken."""
        if self._diverged:
            return
        end = self._steps + n
        cuts = [self._steps, end]
        for push in self._pushes:
            cuts += [k for k in push[:2] if self._steps < k < end]
        cuts = sorted(set(cuts))
        mujoco.mj_getState(self.model, self.data, self._saved, self._state_spec)
        for a, b in zip(cuts[:-1], cuts[1:], strict=True):
            self._set_force(a)
            mujoco.mj_step(self.model, self.data, nstep=b - a)
            if self._blew_up():
                mujoco.mj_setState(self.model, self.data, self._saved, self._state_spec)
                self._diverged, self._fresh = True, False
                return
        self._steps = end
        self._fresh = False

    def _blew_up(self) -> bool:
        """MuJoCo warned of a bad state (and reset it), or the state is not finite."""
        d = self.data
        return (bool(d.warning.number[_DIVERGENCE_WARNINGS].any())
                or not (np.isfinite(d.qpos).all() and np.isfinite(d.qvel).all()
                        and np.isfinite(d.qacc).all()))

    def _set_force(self, step: int) -> None:
        frc = self.data.xfrc_applied[self._waist]
        frc[:3] = 0.0
        for start, stop, force in self._pushes:
            if start <= step < stop:
                frc[:3] += force

    def observation(self) -> HumanoidObservation:
        """Sensor readings and ground truth of the current state."""
        m, d = self.model, self.data
        if not self._fresh:
            mujoco.mj_forward(m, d)
            mujoco.mj_subtreeVel(m, d)
            self._fresh = True
        s = d.sensordata
        w = self._waist
        return HumanoidObservation(
            time=float(d.time),
            joint_positions=s[self._qpos].copy(),
            joint_velocities=s[self._qvel].copy(),
            imu_quat=s[self._quat].copy(),
            gyro=s[self._gyro].copy(),
            accelerometer=s[self._acc].copy(),
            ankle_forces=s[self._force],
            ankle_torques=s[self._torque],
            true_waist_position=d.xpos[w].copy(),
            true_waist_quat=d.xquat[w].copy(),
            true_com=d.subtree_com[w].copy(),
            true_com_velocity=d.subtree_linvel[w].copy(),
            true_sole_positions=d.site_xpos[self._soles].copy(),
            true_ft_positions=d.site_xpos[self._fts].copy(),
            true_ft_rotations=d.site_xmat[self._fts].reshape(2, 3, 3).copy(),
            push_force=d.xfrc_applied[w, :3].copy(),
            true_leg_coms=d.subtree_com[self._legs].copy(),
            **self._sole_velocities(),
        )

    def _sole_velocities(self) -> dict[str, np.ndarray]:
        out = np.zeros((2, 6))
        for i, site in enumerate(self._soles):
            mujoco.mj_objectVelocity(self.model, self.data, mujoco.mjtObj.mjOBJ_SITE, site,
                                     out[i], 0)
        return {"true_sole_velocities": out[:, 3:].copy(),
                "true_sole_angular_velocities": out[:, :3].copy()}

    def fallen(self) -> str | None:
        """Why the robot counts as fallen (see :func:`walking.sim.mujoco.falls.fallen`;
        :data:`DIVERGED` when the simulation blew up), or None."""
        if self._diverged:
            return DIVERGED
        if not self._fresh:
            self.observation()
        return fallen(self.data, self.description)
