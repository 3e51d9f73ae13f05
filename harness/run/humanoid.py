"""The MuJoCo humanoid as a trial rig: sensing, the framework, IK and joint targets each cycle.

The robot, the planner, the estimator, the MPC settings, the IK, the joint gains
and the control period are the same for every model; only the model and where
its masses sit on the robot differ (:mod:`harness.run.humanoid_setup`).

Each control period (:meth:`HumanoidRig.control`): the sensors (joint encoders,
IMU attitude, ankle F/T) give the mass positions and the ZMP in the plan frame
(:mod:`harness.run.sensing`); the framework runs the state machine, planner,
estimator and MPC; its command strategy turns the model's solution into waist
and feet targets at ``plant.ik_substeps`` instants; the shared stabilizers
(touchdown adaptation, IMU torso tilt, the DCM feedback that moves the wanted ZMP
with the waist's measured lag or lead, and the foot stabilizers from the ankle
F/T: landing compliance, force difference control, foot damping) adjust them and
the IK turns them into joint targets. Each joint is torque controlled inside
MuJoCo at the physics rate (:meth:`HumanoidRig.step`): an impedance about its
target, ramped over the period, plus the feed-forward torque of the planned
motion under the planned foot loads (``plant.feedforward``), clamped to the
description's torque limit. The robot falls by the description's fall limits
(:func:`walking.sim.mujoco.falls.fallen`), and a fall is diagnosed
(:mod:`walking.robot.failure`: which foot, edge contact, slip, torque
saturation). What the log holds: :mod:`harness.log.humanoid_log`.
"""

import math
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from harness.config.scenarios import disk_center
from harness.config.schema import DiskScenario, Experiment, WalkScenario
from harness.log.humanoid_log import HumanoidLog
from harness.run.controller import framework_settings
from harness.run.humanoid_setup import (
    WALK_KEYFRAME,
    build_setup,
    failure_monitor,
    foot_stabilizer_settings,
    terrain_settings,
)
from harness.run.metrics import TrialTrace
from harness.run.sensing import Sensing, SoleCorners, ZmpComparison, sliding_speeds
from harness.run.timing import (
    FRAMEWORK,
    NO_CLOCK,
    PHYSICS,
    QP,
    RECORDING,
    SENSING,
    STABILIZERS,
    TRUTH,
    VISUALS,
    CycleClock,
)
from walking.framework import Telemetry, WalkingFramework
from walking.planar import rotate
from walking.planning.circuit import Circuit, PlanToWorld
from walking.planning.footsteps import Footstep, start_point
from walking.planning.gait import GaitPlan, side_index
from walking.planning.heading import keep_heading
from walking.planning.support import distance_outside
from walking.robot.balance import DcmFeedback
from walking.robot.capture_step import CaptureStep
from walking.robot.command import PoseTargets, WaistFeetCommand
from walking.robot.foot_stabilizers import FootStabilizers
from walking.robot.frames import Measurement, PlanFrame, yaw_of
from walking.robot.ik import joint_targets_of, roll_pitch
from walking.robot.rotations import quat_to_matrix
from walking.robot.sensors import measured_zmp, tilt_of
from walking.robot.touchdown import TerrainAdaptation
from walking.sim.model_plant import Push
from walking.sim.mujoco.feedforward import PlannedFeedforward
from walking.sim.mujoco.humanoid import HumanoidObservation, MujocoHumanoid
from walking.state_machine import WalkState

#: How a steering continues the plan's footsteps from index ``first`` on, given
#: where the plan frame is in the world: the whole new list (plan frame).
Continuation = Callable[[list[Footstep], int, PlanToWorld], list[Footstep]]


class StepSteering:
    """The plan steered by the robot's real pose, once a step.

    At the start of every step the transform from the plan frame to the world is
    measured at the true support foot (the simulator's pose, as a localisation
    system would give it) and the footsteps beyond the MPC's preview are replaced
    by ``continuation``'s from there. :func:`steering_of` builds the scenario's.
    """

    def __init__(self, plan: GaitPlan, framework: WalkingFramework,
                 continuation: Continuation):
        self._plan, self._framework, self._continue = plan, framework, continuation
        self._step = -1

    def update(self, t: float, frame: PlanFrame) -> int | None:
        """Replan if a step has just begun; returns the first replaced index, if any."""
        phase = self._plan.phase_at(t)
        if phase.state is not WalkState.SINGLE_SUPPORT or phase.step == self._step:
            return None
        self._step = phase.step
        first = self._framework.preview_footsteps(t) + 2
        if first >= len(self._plan.footsteps) - 1:  # the plan's end is already in view
            return None
        to_world = PlanToWorld(frame.target[:2], frame.anchor[:2], -frame.yaw)
        feet = self._continue(self._plan.footsteps, first, to_world)
        self._framework.replan(t, first, feet[first:])
        return first


#: The largest turn of one step back to a straight walk's heading [rad]: the disk
#: circuit's default (``scenario.max_turn_rad``).
KEEP_HEADING_MAX_TURN_RAD = 0.3


def steering_of(exp: Experiment, plan: GaitPlan, framework: WalkingFramework
                ) -> StepSteering | None:
    """The scenario's steering, or None:

    - the disk (``steer_by_position``, Sect. 7.2.1): the rest of the lap steered
      from the robot's real position (``walking.planning.circuit``); the plan ends
      when the lap closes, so the trial's length follows the robot;
    - a straight walk (``keep_heading``): each step turns back to the walk's
      heading (the plan's, 0 in the world) by at most
      ``KEEP_HEADING_MAX_TURN_RAD`` (``walking.planning.heading``).
    """
    s, half = exp.scenario, exp.gait.half_width_m
    if isinstance(s, DiskScenario) and s.steer_by_position:
        start = start_point(plan.footsteps)
        circuit = Circuit(disk_center(s, start), start, s.keep_distance_m,
                          s.step_length_m, half, s.lookahead_m, s.max_turn_rad)
        return StepSteering(plan, framework, lambda feet, first, to_world:
                            circuit.continue_from(feet[:first], to_world))
    if isinstance(s, WalkScenario) and s.keep_heading:
        return StepSteering(plan, framework, lambda feet, first, to_world: keep_heading(
            feet, first, to_world, 0.0, s.step_length_m, half, KEEP_HEADING_MAX_TURN_RAD))
    return None


def _rms(values: list) -> float:
    """RMS of the norms of finite samples: (N,) scalars or (N, k) vectors."""
    a = np.asarray(values, dtype=float)
    a = a.reshape(len(a), -1) if a.size else a
    a = a[np.all(np.isfinite(a), axis=-1)] if a.size else a
    return float(np.sqrt(np.mean(np.sum(a**2, axis=-1)))) if a.size else 0.0


#: A joint counts as saturated at this fraction of its torque limit.
SATURATION = 0.98


class HumanoidRig:
    """The humanoid and its framework, driven by :func:`harness.run.trial.run_trial`."""

    def __init__(self, exp: Experiment, clock: CycleClock = NO_CLOCK):
        self.exp, self.clock = exp, clock
        self.setup = setup = build_setup(exp)
        self.plan = setup.plan
        self.total_mass_kg = float(setup.summary["total_mass"])
        self.trace = TrialTrace()
        self.backend = MujocoHumanoid(setup.model, setup.description)
        self._dt = exp.controller.control_dt_s

    def open_log(self, path: Path) -> HumanoidLog:
        """The trial's log (:mod:`harness.log.humanoid_log`)."""
        self._log = HumanoidLog(self.exp, path)
        return self._log

    def reset(self, trial_pushes: tuple[Push, ...], log: HumanoidLog) -> HumanoidObservation:
        """Stand the robot in the walking pose, schedule the pushes on the waist, and
        build the framework and the stabilizers on the first measurement."""
        exp, setup, plan, dt = self.exp, self.setup, self.plan, self._dt
        p = exp.plant
        self._wall = time.perf_counter()
        self._simulated_from = 0.0
        robot = self.backend
        obs = robot.reset(WALK_KEYFRAME)
        self._schedule(trial_pushes)
        self.sensing = Sensing(setup, p.ground_truth_state)
        command = WaistFeetCommand(setup.controller, plan, setup.mass_map, dt, p.ik_substeps)
        self.framework = WalkingFramework(setup.controller, plan, framework_settings(exp),
                                          command=command,
                                          decide_landing=setup.decide_landing,
                                          initial_measurement=self.sensing.measure(obs).measured)
        self._feedforward = (PlannedFeedforward(setup.model, setup.description,
                                                setup.kinematics, setup.stand, dt,
                                                p.feedforward == "dynamics")
                             if p.feedforward != "none" else None)
        adaptation = (TerrainAdaptation(plan, terrain_settings(exp)) if p.terrain_adaptation
                      else None)
        self._adaptation = adaptation
        self._feet = FootStabilizers(setup.kinematics, plan, setup.geometry.sole_offsets,
                                     foot_stabilizer_settings(exp, setup, dt), adaptation)
        self._failures = failure_monitor(setup, dt)
        self._balance = DcmFeedback(plan.omega, p.dcm_gain, dt)
        self._capture = (CaptureStep(plan.omega, 0.5 * plan.foot.width, dt)
                         if p.capture_step else None)
        self._mpc_zmp = p.feedforward_zmp == "mpc"
        self._measured_footholds, self._measured_step = p.footholds == "measured", -1
        self._torques: np.ndarray | None = None
        self._saturated_cycles = 0
        self._comparison = ZmpComparison(setup.three_mass, setup.summary["com_height"], dt)
        self._zmp_row = setup.controller.output_names.index("zmp")
        self._steering = steering_of(exp, plan, self.framework)
        self._extra = {"predicted": [], "models": {"three_mass": [], "lipm": []}, "bias": []}
        self._world_com = [obs.true_com[:2].copy()]
        self._sole_corners = SoleCorners(setup)
        self._world_soles = [self._sole_corners(obs)]
        self._start_yaw = yaw_of(quat_to_matrix(obs.true_waist_quat))
        self._yaw, self._last_yaw = 0.0, self._start_yaw
        self._ik_clipped, self._peak_torque = 0, 0.0
        self._predicted = None
        log.start(exp, setup.model, setup.spec.to_xml(), setup.summary, {
            "model": exp.model, "masses": setup.controller.masses,
            "heights": setup.controller.heights, "torso_offset": setup.mass_map.torso_offset,
            "decide_landing": setup.decide_landing,
            "footsteps": [[f.x, f.y, f.yaw, f.side.value] for f in plan.footsteps],
            "ground_truth_state": p.ground_truth_state},
            plan, setup.description.root, setup.terrain)
        return obs

    def _schedule(self, trial_pushes: tuple[Push, ...]) -> None:
        """The pushes on the waist: a single push, or every push of a ramp."""
        for push in trial_pushes:
            self.backend.set_push(push.start_s, push.duration_s, [*push.force_n, 0.0])

    def resume(self, exp: Experiment, trial_pushes: tuple[Push, ...], log: HumanoidLog,
               t: float) -> None:
        """Go on at ``t`` [s] as trial ``exp`` (a copy of a kept past,
        :mod:`harness.run.prefix`): its pushes instead of the kept trial's, its log,
        and its real-time factor counted from now."""
        self.exp, self._log = exp, log
        self._wall, self._simulated_from = time.perf_counter(), t
        self.backend.clear_pushes()
        self._schedule(trial_pushes)

    def control(self, obs: HumanoidObservation) -> np.ndarray:
        """Measure, run the framework, and turn its targets into joint targets
        (k, nu) [rad] for the period; record the cycle's signals."""
        clock = self.clock
        m = self.sensing.measure(obs)
        clock.mark(SENSING)
        if self._measured_footholds:
            self._land_measured(obs.time, m)
        landing = self._feet.landing
        if landing is not None and (late := landing.lift_wait(obs.time, self._dt)) is not None:
            self.framework.delay_lift_off(obs.time, late)  # the stance foot still settles
        targets, tel = self.framework.step(obs.time, m.measured)
        clock.mark(FRAMEWORK)
        clock.move(FRAMEWORK, QP, float(tel.solve_time_s.sum()))
        targets, q, exact, stiffness = self._joint_targets(obs, m, targets, tel)
        clock.mark(STABILIZERS)
        self._record(obs, m, tel, targets, q, exact, stiffness)
        return q

    def _land_measured(self, t: float, m: Measurement) -> None:
        """Once per step, at the middle of its double support: the landed footstep
        where the encoders put the sole (``plant.footholds = "measured"``)."""
        phase = self.plan.phase_at(t)
        if (phase.state is not WalkState.DOUBLE_SUPPORT or phase.step < 0
                or phase.step == self._measured_step
                or t < phase.t_start + 0.5 * phase.duration - 1e-9):
            return
        self._measured_step = phase.step
        side = side_index(self.plan.footsteps[phase.step + 2].side)
        soles = self.setup.geometry.soles_of_ankles(m.ankles, m.foot_yaws)
        self.framework.land_measured(t, soles[side])

    def _joint_targets(self, obs: HumanoidObservation, m: Measurement, targets: PoseTargets,
                       tel: Telemetry) -> tuple[PoseTargets, np.ndarray, bool, np.ndarray]:
        """The shared stabilizers on the framework's targets, then the IK: the
        targets as adapted to the ground, joint targets (k, nu) [rad], whether the
        IK reached every target exactly, and the servos' stiffness scales (nu,);
        the period's feed-forward torques go to ``self._torques``."""
        setup, dt, t = self.setup, self._dt, obs.time
        planned = targets  # the framework's, before any stabilizer moves them
        loads = -obs.ankle_forces[:, 2]
        if self._adaptation is not None:  # the feet's ground, from the ankle F/T
            targets = self._adaptation.adapt(targets, loads, m.ankles[:, 2])
        j = len(targets.times) // 2  # the period's middle substep
        # the feet's shares of the load and their centres of pressure, by the ZMP
        # the MPC plans (its feedback included) or the plan's reference, moved by
        # the waist's DCM error (the whole-body balance feedback)
        wanted = (tel.predicted_outputs[:, 0, self._zmp_row] if self._mpc_zmp
                  else targets.zmp[j])
        wanted = wanted + self._balance.update(m.waist[:2], planned.waist[-1, :2])
        if self._capture is not None:
            targets = self._capture_step(t, m, targets, j)
        share, cops = targets.support_loads(j, wanted)
        targets = self._feet.adjust_targets(targets, share, loads, dt)
        roll, pitch = roll_pitch(m.waist_rotation)
        gain = self.exp.plant.tilt_gain
        tilt = (-gain * roll, -gain * pitch)
        ff = self._feedforward
        dynamic = ff is not None and ff.dynamic
        # the dynamic feed-forward's IK of the plan (no tilt), batched with the targets'
        solved = joint_targets_of(setup.kinematics, [(targets, tilt)] + (
            [(planned, (0.0, 0.0))] if dynamic else []), setup.stand)
        q, exact = solved[0]
        q, stiffness = self._feet.adjust_joints(
            t, dt, q, targets, cops, obs.joint_positions, m.waist_rotation,
            obs.ankle_forces, obs.ankle_torques, m.ankles[:, 2])
        self.backend.set_stiffness(stiffness)
        self._torques = (ff.torques(targets, q[-1], tilt, share, cops, self.backend.damping,
                                    planned, solved[1][0][-1] if dynamic else None)
                         if ff is not None else None)
        return targets, q, exact, stiffness

    def _capture_step(self, t: float, m: Measurement, targets: PoseTargets, j: int
                      ) -> PoseTargets:
        """The swing foot's targets moved by the capture step
        (:mod:`walking.robot.capture_step`); at the touchdown the landed footstep
        moves by the same shift (from the next period on: this one's targets are
        moved here)."""
        phase, capture = self.plan.phase_at(t), self._capture
        if phase.state is WalkState.SINGLE_SUPPORT:
            foot, f = side_index(phase.landing.side), phase.landing
            end = phase.t_start + phase.duration
            lift, swing = self.plan.swing_window(phase)
            travel_end = lift + self.exp.gait.swing_travel_end * swing
            com = self.setup.geometry.com(m.masses[[0, 2]], m.waist, m.waist_yaw)
            shift = capture.update(phase.step, foot, com, targets.zmp[j],
                                   np.array([f.x, f.y]), f.yaw, end - t, travel_end - t)
            if not shift.any():
                return targets
        elif (landed := capture.landed()) is not None:  # the first period after it
            foot, shift = landed
            if phase.state is WalkState.DOUBLE_SUPPORT and phase.step >= 0:
                f = self.plan.footsteps[phase.step + 2]
                self.framework.land_measured(t, np.array([f.x, f.y]) + shift)
        else:
            return targets
        ankles = targets.ankles.copy()
        ankles[:, foot, :2] += shift
        return targets.moved(ankles)

    def _record(self, obs: HumanoidObservation, m: Measurement, tel: Telemetry,
                targets: PoseTargets, q: np.ndarray, exact: bool, stiffness: np.ndarray
                ) -> None:
        """Log the cycle and add it to the trace (ground truth in the plan frame)."""
        t, log, plan, extra, trace = obs.time, self._log, self.plan, self._extra, self.trace
        predicted = self._predicted
        if not exact:
            if not self._ik_clipped:
                log.event(t, "IK clipped a joint or a target was out of reach", "warning")
            self._ik_clipped += 1
        frame = self.sensing.truth_frame(obs)
        steering = self._steering
        if steering is not None and (first := steering.update(t, frame)) is not None:
            log.replanned(t, plan, first)
        parts = self.sensing.true_parts(obs)
        true_masses = self.sensing.true_masses(parts, frame)
        true_com = frame.point(obs.true_com)[:2]
        true_vel = rotate(frame.yaw, obs.true_com_velocity[:2])
        world_zmp = measured_zmp(obs, self.setup.kinematics)[:2]
        models = self._comparison.add(t, np.array([parts["legs"][0][:2], parts["torso"][:2],
                                                   parts["legs"][1][:2]]),
                                      parts["com"][:2], world_zmp)
        if models is not None:
            extra["models"]["three_mass"].append(models["zmp_three_mass"]
                                                 - models["zmp_measured"])
            extra["models"]["lipm"].append(models["zmp_lipm"] - models["zmp_measured"])
        if predicted is not None:
            extra["predicted"].append(predicted - m.zmp)
        if tel.state in (WalkState.SINGLE_SUPPORT, WalkState.DOUBLE_SUPPORT):
            extra["bias"].append(m.zmp - tel.zmp_reference)
        support, reach = plan.support_polygon(t), plan.reach_polygon(t)
        outside = distance_outside(m.zmp, support)
        capture = true_com + true_vel / plan.omega
        waist_R = quat_to_matrix(obs.true_waist_quat)
        tilt = tilt_of(waist_R)
        wyaw = yaw_of(waist_R)
        self._yaw += math.remainder(wyaw - self._last_yaw, 2 * math.pi)
        self._last_yaw = wyaw
        joint_torques = self.backend.joint_torques
        magnitudes = np.abs(joint_torques)
        torque = float(magnitudes.max())
        saturated = int(np.count_nonzero(
            magnitudes >= SATURATION * self.setup.description.torque_limit))
        self._saturated_cycles += saturated > 0
        kin = self.setup.kinematics
        foot_cops = self._feet.cops  # measured this cycle by the foot stabilizers
        lean = rotate(-wyaw, waist_R[:2, 2])  # its up axis, in its heading frame
        self._failures.add(t, tilt, lean, -obs.ankle_forces[:, 2], foot_cops,
                           lambda: sliding_speeds(obs, foot_cops, kin.ft_height), joint_torques)
        torques = self._torques
        self.clock.mark(TRUTH)
        log.cycle(tel, {
            "true_com": obs.true_com, "true_com_velocity": obs.true_com_velocity,
            "waist_position": obs.true_waist_position,
            "waist_quat": obs.true_waist_quat, "waist_tilt_rad": tilt,
            "waist_yaw_rad": self._start_yaw + self._yaw,
            "sole_positions": obs.true_sole_positions,
            "zmp_measured": m.zmp, "zmp_measured_world": world_zmp,
            "zmp_predicted": predicted if predicted is not None else m.zmp,
            "zmp_estimated": tel.estimated_zmp,
            "measured_masses": m.masses, "true_masses": true_masses,
            "true_com_plan": true_com, "waist_target": targets.waist[-1],
            "waist_measured": m.waist, "ankle_targets": targets.ankles[-1],
            "joint_positions": obs.joint_positions, "joint_targets": q[-1],
            "ik_exact": exact, "push_force": obs.push_force,
            "plan_frame_yaw_rad": frame.yaw,
            "support_slip": frame.target - frame.anchor,
            "peak_torque_nm": torque,
            "joint_torques": joint_torques, "saturated_joints": saturated,
            "feedforward_torques": (torques if torques is not None
                                    else np.zeros(len(joint_torques))),
            "stiffness_scale": stiffness, "zmp_wanted_shift_m": self._balance.shift,
            **self._feet.telemetry,
        }, models)
        self.clock.mark(RECORDING)
        log.visuals(t, self.backend.data, support, world_zmp, obs.push_force)
        self.clock.mark(VISUALS)
        self._peak_torque = max(self._peak_torque, torque)
        trace.time.append(t)
        trace.zmp.append(m.zmp)  # the F/T sensors' ZMP: the humanoid's only one
        trace.zmp_reference.append(tel.zmp_reference)
        trace.zmp_outside.append(outside)
        trace.solve_ms.append(1e3 * float(tel.solve_time_s.sum()))
        trace.slack.append(float(tel.slack.max()))
        # the masses only: the ZMP's truth here is the measurement itself
        trace.measurement_error.append(m.measured[:, :-1] - true_masses.T)
        trace.com.append(true_com)
        truth = true_masses[[1]] if len(tel.estimated_masses) == 1 else true_masses
        trace.estimate_error.append(tel.estimated_masses - truth)
        trace.capture_outside.append(distance_outside(capture, reach))
        self._predicted = tel.predicted_outputs[:, 0, self._zmp_row].copy()

    def step(self, q: np.ndarray) -> HumanoidObservation:
        """The joint targets, one per equal slice of the control period."""
        self.clock.mark(TRUTH)
        obs = self.backend.step_ramp(q, self._dt, self._torques)
        self.clock.mark(PHYSICS)
        self._world_com.append(obs.true_com[:2].copy())
        self._world_soles.append(self._sole_corners(obs))
        self.clock.mark(TRUTH)
        return obs

    def judge(self, obs: HumanoidObservation) -> str | None:
        """The cycle is recorded before the step; the robot judges its own fall."""
        return self.backend.fallen()

    def path(self) -> tuple[np.ndarray, np.ndarray]:
        """The true COM's ground track and the soles' corners, world frame."""
        return np.asarray(self._world_com), np.asarray(self._world_soles)

    def metrics(self, obs: HumanoidObservation, fell_at: float | None) -> dict:
        """Distance, heading, the ZMP prediction and model errors, the calibration
        bias, IK clipping, peak torque, torque saturation, the real-time factor,
        and how a fall began (``fall_*``, :mod:`walking.robot.failure`)."""
        wall = time.perf_counter() - self._wall
        out = _humanoid_metrics(self.exp, obs, np.asarray(self._world_com), self._yaw, wall,
                                self._extra, self._ik_clipped, self._peak_torque,
                                self._simulated_from)
        out["saturated_cycles"] = int(self._saturated_cycles)
        if fell_at is not None:
            out.update({f"fall_{k}": v for k, v in self._failures.diagnose(fell_at).items()})
        return out


def _humanoid_metrics(exp: Experiment, obs: HumanoidObservation, com: np.ndarray,
                      heading: float, wall: float, extra: dict, ik_clipped: int,
                      peak_torque: float, simulated_from: float = 0.0) -> dict:
    """``com``: the true COM's ground projection every control cycle, (N, 2) [m];
    the real-time factor counts the seconds simulated from ``simulated_from`` [s]
    (a trial resumed from a kept past, :mod:`harness.run.prefix`) in ``wall`` [s]."""
    distance = float(np.linalg.norm(np.diff(com, axis=0), axis=1).sum())
    offsets = np.asarray(extra["bias"], dtype=float).reshape(-1, 2)
    offsets = offsets[np.all(np.isfinite(offsets), axis=1)]
    bias = offsets.mean(axis=0) if len(offsets) else np.zeros(2)
    walking = max(obs.time - exp.gait.start_s, 1e-9)
    return {
        "distance_walked_m": distance,
        "net_displacement_m": float(np.linalg.norm(com[-1] - com[0])),
        "mean_speed_mps": distance / walking,
        "heading_change_rad": float(heading),
        "zmp_prediction_rms_error_m": _rms(extra["predicted"]),
        # the static calibration check: the F/T ZMP's mean offset from the plan's
        # ZMP reference while stepping, sagittal and lateral
        "zmp_reference_bias_m": float(bias[0]),
        "zmp_reference_bias_y_m": float(bias[1]),
        "zmp_model_rms_error_three_mass_m": _rms(extra["models"]["three_mass"]),
        "zmp_model_rms_error_lipm_m": _rms(extra["models"]["lipm"]),
        "realtime_factor": float((obs.time - simulated_from) / wall) if wall > 0 else 0.0,
        "simulated_s": float(obs.time),
        "wall_time_s": float(wall),
        "ik_clipped_cycles": int(ik_clipped),
        "peak_joint_torque_nm": float(peak_torque),
    }
