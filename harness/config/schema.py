"""The experiment schema: one pydantic model per config section, validated before any work.

One file describes one experiment: the controller's model (``model``), the shared
controller, estimator and gait settings, the plant, and the scenario (a
discriminated union on ``kind``). Unknown keys are errors, values are never
converted (``"yes"`` is not a boolean, ``"0.3"`` not a number, ``nan`` and ``inf``
are refused), and every error names the file, the dotted key, the value and what
is allowed. Files and overrides become an :class:`Experiment` in
:mod:`harness.config.files`.
"""

import math
from functools import lru_cache
from typing import Annotated, Any, Literal

from pydantic import (
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Discriminator,
    Field,
    StrictBool,
    Tag,
    ValidationError,
    field_validator,
    model_serializer,
    model_validator,
)

from walking.control.qp import available_solvers, is_known_solver
from walking.exceptions import ModelDefinitionError
from walking.planning.gait import FootGeometry
from walking.robot.description import RobotDescription, load_description
from walking.robot.kinematics import kinematics
from walking.robot.scaling import scaled


def _no_text(expected: str) -> BeforeValidator:
    """Numbers must be TOML numbers: text or a boolean is an error, not a conversion."""
    def check(value: Any) -> Any:
        if isinstance(value, str | bool):
            kind = "a boolean" if isinstance(value, bool) else "text"
            raise ValueError(f"must be {expected}, not {kind}")
        return value

    return BeforeValidator(check)


Float = Annotated[float, _no_text("a number"), Field(allow_inf_nan=False)]  # any finite
PositiveFloat = Annotated[Float, Field(gt=0)]
NonNegativeFloat = Annotated[Float, Field(ge=0)]
Int = Annotated[int, _no_text("an integer")]
Point = tuple[Float, Float]


class ConfigError(Exception):
    """A configuration file or override is invalid; the message says where and why."""


class Strict(BaseModel):
    """Base of every config section: unknown keys are errors, values are frozen."""

    model_config = ConfigDict(extra="forbid", frozen=True)


class WeightsConfig(Strict):
    """The six gains of eq. (9) (Table 1: 20 on outputs, 0.1 on jerks)."""

    zmp: NonNegativeFloat = 20.0
    stance: NonNegativeFloat = 20.0
    swing: NonNegativeFloat = 20.0
    stance_jerk: PositiveFloat = 0.1
    torso_jerk: PositiveFloat = 0.1
    swing_jerk: PositiveFloat = 0.1


class ControllerConfig(Strict):
    """The MPC of Sect. 6, shared by every model (Table 1 defaults)."""

    control_dt_s: PositiveFloat = 0.02
    horizon: Annotated[Int, Field(ge=1, le=1000)] = 80
    control_moves: Annotated[Int, Field(ge=1)] = 20
    weights: WeightsConfig = WeightsConfig()
    soft_zmp: StrictBool = True
    slack_weight: PositiveFloat = 1e6
    slack_linear_weight: NonNegativeFloat = 1e4
    solver: str = "daqp"

    @model_validator(mode="after")
    def _check(self) -> "ControllerConfig":
        if self.control_moves > self.horizon:
            raise ValueError(
                f"controller.control_moves (N_c = {self.control_moves}) must not exceed "
                f"controller.horizon (N_p = {self.horizon})"
            )
        if not is_known_solver(self.solver):
            raise ValueError(
                f"controller.solver {self.solver!r} is not installed; available: "
                f"{available_solvers()} (prefix 'qpsolvers:' to force the qpsolvers path)"
            )
        return self


class EstimatorConfig(Strict):
    """Noise model of the Kalman filter, shared by every model."""

    measurement_std_m: PositiveFloat = 0.02
    jerk_std: PositiveFloat = 0.001  # chosen by benchmarks/estimator_grid.py
    measure_zmp: StrictBool = True


class GaitConfig(Strict):
    """Step timing, feet and swing, shared by every model.

    On the humanoid, ``half_width_m``, ``foot_length_m`` and ``foot_width_m`` not
    set default to the robot's own (:data:`ROBOT_GAIT_KEYS`): each foot under its
    hip centre, the plan's sole the robot's sole box (so a scaled robot walks on
    its own feet). The defaults below are the model plant's (Table 1).
    """

    start_s: NonNegativeFloat = 0.5
    initialize_s: PositiveFloat = 1.0
    single_support_s: PositiveFloat = 0.6
    double_support_s: PositiveFloat = 0.4
    half_width_m: PositiveFloat = 0.1
    foot_length_m: PositiveFloat = 0.1
    foot_width_m: PositiveFloat = 0.05
    zmp_scale: Annotated[Float, Field(gt=0, le=1)] = 0.9
    swing_height_m: NonNegativeFloat = 0.05
    # The swing's shape (walking/planning/swing.py; the paper's Bezier curves by
    # default): the foot rises to its apex over the first swing_rise of the swing,
    # comes down over its last swing_fall and travels horizontally over its first
    # swing_travel_end.
    swing_rise: Annotated[Float, Field(gt=0, le=0.5)] = 0.5
    swing_fall: Annotated[Float, Field(gt=0, le=0.5)] = 0.5
    swing_travel_end: Annotated[Float, Field(gt=0, le=1)] = 1.0
    com_height_m: PositiveFloat | None = None  # default: the plant's mass-weighted height

    def foot_geometry(self) -> FootGeometry:
        """The plan's feet and swing from these settings."""
        return FootGeometry(self.foot_length_m, self.foot_width_m, self.zmp_scale,
                            self.swing_height_m, self.swing_rise, self.swing_fall,
                            self.swing_travel_end)


class FallConfig(Strict):
    """When the model plant counts as fallen (applied identically to every model)."""

    zmp_margin_m: PositiveFloat = 0.02
    capture_margin_m: PositiveFloat = 0.2


class ModelPlantConfig(Strict):
    """The paper's Sect. 7.1 plant: the three-mass model itself (Table 1 defaults)."""

    kind: Literal["model"] = "model"
    leg_mass_kg: PositiveFloat = 15.0
    torso_mass_kg: PositiveFloat = 50.0
    leg_height_m: PositiveFloat = 0.5
    torso_height_m: PositiveFloat = 1.2
    physics_dt_s: PositiveFloat = 0.001
    noise_std_m: NonNegativeFloat = 0.0
    noise_clip_m: PositiveFloat = 0.05
    # The paper's MATLAB plant: the leg masses are actuators of their own, driven by
    # the free three-mass model's jerks (eq. 5). By default every model's legs
    # follow the same kinematic rule, each mass midway between its foot and the
    # torso; a model without leg jerks (the LIPM, the prescribed legs) keeps them
    # that way here too.
    free_legs: bool = False
    fall: FallConfig = FallConfig()


class AnkleComplianceConfig(Strict):
    """Gains of the ankle foot-damping control (``walking.robot.ankle_compliance``)."""

    damping_nms: PositiveFloat = 120.0  # D: offset rate = torque error / D [N m s/rad]
    # the offsets' return to zero in contact [s]: over ten stances, so that a slope
    # under the foot is held through its stance (0.5 s left 8 cm of CoP error on a
    # 3 degree slope); a foot in the air returns to flat in air_leak_s
    leak_s: PositiveFloat = 5.0
    air_leak_s: PositiveFloat = 0.05  # ... and for a foot in the air [s]
    contact_n: NonNegativeFloat = 30.0  # normal force above which a foot is loaded [N]
    max_rad: PositiveFloat = 0.1  # clip of each ankle offset [rad]


class LandingComplianceConfig(Strict):
    """Settings of the landing compliance (``walking.robot.landing_compliance``)."""

    soft_scale: Annotated[float, Field(gt=0, le=1)] = 0.05  # soft ankle kp / nominal kp
    soften_at: Annotated[float, Field(ge=0, le=1)] = 0.6  # swing fraction where it softens
    hold_s: NonNegativeFloat = 0.08  # soft this long after touchdown [s]
    stiffen_s: NonNegativeFloat = 0.06  # then back to nominal over this [s]
    release_s: PositiveFloat = 0.04  # the held offset's return to zero in the air [s]
    contact_n: NonNegativeFloat = 30.0  # normal force of a touchdown [N]
    leg: StrictBool = False  # the whole leg goes soft at touchdown (else the ankle alone)
    # ... and stays soft past hold_s while its CoP is on its sole's border (on an edge),
    # up to this long after touchdown [s]; default: the gait's double support (the
    # other foot still carries the robot)
    max_hold_s: NonNegativeFloat | None = None
    max_slope_rad: PositiveFloat = 0.25  # the steepest slope a sole follows and holds
    # the next swing waits, one control period at a time, while this foot is still
    # in its hold, up to this long after its single support's start [s] (0: never)
    max_lift_wait_s: NonNegativeFloat = 0.0


class ForceDifferenceConfig(Strict):
    """Settings of the foot force difference control (``walking.robot.force_difference``)."""

    # K [m/(N s)]; default: its rule, half the loop gain on the standing robot's
    # measured force-difference stiffness (walking.sim.mujoco.statics)
    gain_mpns: PositiveFloat | None = None
    leak_s: PositiveFloat = 1.0  # the height difference's return to zero [s]
    max_m: PositiveFloat = 0.03  # clip of the height difference [m]
    contact_n: NonNegativeFloat = 30.0  # both feet above this: double support [N]


class HumanoidConfig(Strict):
    """A humanoid in MuJoCo (COMAN by default, Sect. 7.2), its pose and the
    robot-level stabilizers.

    The robot is the experiment's ``[robot]`` (:class:`RobotConfig`): joint gains,
    armature, friction and the fall criterion are its description's
    (``robot.toml``). The three-mass parameters and the LIPM's COM height are
    derived from the compiled model in the walking pose, never set here. The plan's
    feet are sole centres; the robot starts standing on the plan's first pair
    (``gait.half_width_m`` apart from the centre line). Every setting here is
    shared by every model.
    """

    kind: Literal["humanoid"]
    physics_dt_s: PositiveFloat = 0.001
    # default: the robot's standing pose (COMAN: 0.48 m, times robot.scale)
    waist_height_m: PositiveFloat | None = None
    # Joint targets per control period: the IK's rate; MuJoCo ramps the servos'
    # targets linearly between them (walking.sim.mujoco.humanoid.step_ramp).
    ik_substeps: Annotated[Int, Field(ge=1, le=100)] = 1
    # Waist roll/pitch reference = -tilt_gain * the IMU's (the legs turn the trunk upright).
    tilt_gain: NonNegativeFloat = 1.0
    # Feed-forward torque of every joint, on top of its impedance, counted against
    # the torque limit (walking.sim.mujoco.feedforward): "dynamics", the inverse
    # dynamics of the planned motion (gravity, the planned joint and waist
    # accelerations) under the planned foot loads; "static", gravity and the loads
    # alone; "none", the impedance alone.
    feedforward: Literal["dynamics", "static", "none"] = "dynamics"
    # The ZMP by which the planned loads are shared between the feet and placed on
    # them (the feed-forward's loads, the foot stabilizers' wanted CoPs and shares):
    # "reference", the plan's ZMP reference: the stabilizers' set points are the
    # plan, and the MPC's feedback reaches the robot through the waist alone;
    # "mpc", the ZMP the MPC plans for the period's end (its feedback included),
    # which closes a second loop on the measured ZMP through the feet. Chosen on
    # flat ground and off the Table 2 trials, the same for every model: with "mpc"
    # the three-mass models fell a blind 25 mm step down (the LIPM walked it) and
    # the prescribed one held 130 N on the push ramp; with "reference" every model
    # walks the step down at two of three edge positions or more and holds 140 N,
    # and on dev terrain seeds (1000-1009) both models go further.
    feedforward_zmp: Literal["mpc", "reference"] = "reference"
    # Whole-body balance feedback (walking.robot.balance): that ZMP moves by dcm_gain
    # times the waist's DCM error (measured less commanded, plan frame). The rule
    # that sets it: 1, the smallest gain that stops a DCM error from diverging (the
    # LIPM's e_dot = omega (1 - gain) e); 0 is off. Checked on flat ground and dev
    # terrain seeds (1005-1014), never on Table 2 trials.
    dcm_gain: NonNegativeFloat = 1.0
    # The capture step (walking.robot.capture_step): in single support the swing
    # foot lands outward, by at most half the sole's width, when the measured COM's
    # DCM predicted to the touchdown is beyond the landing sole's centre.
    capture_step: StrictBool = True
    # Where a landed footstep is, from the middle of its double support on:
    # "planned", where the command put the foot (walking.framework); "measured",
    # where the encoders' leg chain from the support foot puts its sole (leg
    # odometry), so the next step makes up for a landing short or aside.
    footholds: Literal["planned", "measured"] = "planned"
    # Measure the masses and ZMP from true poses in the world frame instead of the
    # sensors in the plan frame (a diagnostic; the log records it).
    ground_truth_state: StrictBool = False
    # Adapt the waist and ankle heights to the ground the feet meet, from the ankle
    # F/T sensors and the encoders (blind: early/late touchdown, the feet's ground
    # heights carried into the targets; walking.robot.touchdown).
    terrain_adaptation: StrictBool = True
    # Foot damping control (Kajita et al. 2010): the ankle roll and pitch targets yield
    # to the torque error the ankle F/T sensors measure about the plan's centre of
    # pressure (walking.robot.ankle_compliance).
    ankle_compliance: StrictBool = True
    ankle_compliance_gains: AnkleComplianceConfig = AnkleComplianceConfig()
    # Landing compliance: the landing ankle's impedance drops late in the swing so the
    # sole settles on the ground it meets, then holds the slope it settled on
    # (walking.robot.landing_compliance).
    landing_compliance: StrictBool = True
    landing_compliance_settings: LandingComplianceConfig = LandingComplianceConfig()
    # Foot force difference control in double support (Kajita et al. 2010): the feet's
    # height difference follows the error of their normal forces' difference
    # (walking.robot.force_difference).
    force_difference: StrictBool = True
    force_difference_settings: ForceDifferenceConfig = ForceDifferenceConfig()


#: The gait keys that default to the robot's own on the humanoid.
ROBOT_GAIT_KEYS = ("half_width_m", "foot_length_m", "foot_width_m")


class RobotConfig(Strict):
    """The humanoid's robot (``plant.kind = "humanoid"`` only): a description, scaled.

    ``description`` is a robot description folder (``robot.toml``, ``joints.csv``,
    ``links.csv``; README: "A second robot"), by default the packaged COMAN
    (``walking/robots/coman/``). A relative path in an experiment file is relative
    to the file that sets it (as ``extends`` is); one given with ``--set`` or in a
    sweep, relative to the current directory. ``scale`` is a uniform geometric
    scale and ``leg_mass_scale`` multiplies the legs' links' masses and inertias;
    what else scales with them (gains, torque limit, armature, the standing pose,
    contact) is the one rule of ``walking.robot.scaling``. The robot's feet and
    standing height become the gait's and the plant's defaults
    (:data:`ROBOT_GAIT_KEYS`, ``plant.waist_height_m``).
    """

    description: str | None = None
    scale: PositiveFloat = 1.0
    leg_mass_scale: PositiveFloat = 1.0

    @model_validator(mode="after")
    def _builds(self) -> "RobotConfig":
        try:
            kinematics(self.build())
        except ModelDefinitionError as error:
            raise ValueError(str(error)) from None
        return self

    def build(self) -> RobotDescription:
        """The robot this section describes (scaled, checked)."""
        return _scaled(load_description(self.description), self.scale, self.leg_mass_scale)


@lru_cache(maxsize=64)
def _scaled(description: RobotDescription, scale: float, leg_mass_scale: float
            ) -> RobotDescription:
    """One object per (description, factors), so the kinematics' cache holds."""
    return scaled(description, scale, leg_mass_scale)


def robot_gait_defaults(robot: RobotConfig) -> dict[str, float]:
    """The gait keys of :data:`ROBOT_GAIT_KEYS` as the robot has them: its left
    hip's lateral offset and its left sole box's length and width [m]."""
    left = kinematics(robot.build()).legs[0]
    return {"half_width_m": float(abs(left.hip[1])),
            "foot_length_m": float(2 * left.sole_half[0]),
            "foot_width_m": float(2 * left.sole_half[1])}


def _plant_kind(value: Any) -> str:
    """The plant's ``kind``; a table without one is the model plant."""
    return value.get("kind", "model") if isinstance(value, dict) else value.kind


PlantConfig = Annotated[
    Annotated[ModelPlantConfig, Tag("model")] | Annotated[HumanoidConfig, Tag("humanoid")],
    Discriminator(_plant_kind),
]


class PushConfig(Strict):
    """A horizontal force on the torso for a time window (Sect. 7.1.3)."""

    start_s: NonNegativeFloat = 1.6
    duration_s: PositiveFloat = 0.1
    force_n: Float = 0.0
    direction: Literal["x", "y"] = "x"  # y: to the robot's left (world y at the start)
    recovery_s: PositiveFloat | None = 3.0  # the trial ends this long after the push
    # Align the push with the gait: it starts at the first such instant at or after
    # start_s (single support's start or middle, double support's start) ...
    phase: Literal["single_support_start", "single_support_mid",
                   "double_support_start"] | None = None
    # ... whose support foot is this one (in double support: the foot that carried
    # the single support before it); any foot when unset.
    stance: Literal["left", "right"] | None = None

    @model_validator(mode="after")
    def _stance_needs_phase(self) -> "PushConfig":
        if self.stance is not None and self.phase is None:
            raise ValueError("stance aligns a push with a gait phase: set phase too")
        return self


class PushRampConfig(Strict):
    """The paper's push-recovery ramp (Sect. 7.2.3): pushes of growing force at the hip.

    Pushes of ``duration_s`` start at ``start_s`` and every ``period_s`` after it;
    the first has ``first_n``, each next one ``coarse_step_n`` more while the last
    was below ``switch_n``, then ``fine_step_n`` more, up to ``max_n`` (paper: 80 N,
    +20 N every 8 s below 120 N, then +10 N, 100 ms each, until the robot falls).
    """

    start_s: PositiveFloat
    period_s: PositiveFloat = 8.0
    duration_s: PositiveFloat = 0.1
    first_n: PositiveFloat = 80.0
    coarse_step_n: PositiveFloat = 20.0
    switch_n: PositiveFloat = 120.0
    fine_step_n: PositiveFloat = 10.0
    max_n: PositiveFloat = 400.0  # the last push has at most this force
    direction: Literal["x", "y", "-x", "-y"] = "x"

    @model_validator(mode="after")
    def _check(self) -> "PushRampConfig":
        if self.switch_n < self.first_n:
            raise ValueError(f"scenario.push_ramp.switch_n ({self.switch_n}) must not be below "
                             f"first_n ({self.first_n})")
        if self.max_n < self.first_n:
            raise ValueError(f"scenario.push_ramp.max_n ({self.max_n}) must not be below first_n "
                             f"({self.first_n})")
        if self.duration_s >= self.period_s:
            raise ValueError(f"scenario.push_ramp.duration_s ({self.duration_s}) must be shorter "
                             f"than period_s ({self.period_s})")
        return self

    def forces(self) -> list[float]:
        """The pushes' forces [N] in order (first_n, ..., at most max_n)."""
        forces, force = [], self.first_n
        while force <= self.max_n + 1e-9:
            forces.append(round(force, 9))
            force += self.coarse_step_n if force < self.switch_n - 1e-9 else self.fine_step_n
        return forces

    def start_times(self) -> list[float]:
        """Each push's start time [s], in the order of :meth:`forces`."""
        return [self.start_s + k * self.period_s for k in range(len(self.forces()))]


class TerrainConfig(Strict):
    """Uneven ground (Sect. 7.2.4): a square of tiles, each at a random height.

    The square spans ``size_m`` ahead of ``start_x_m`` (world x) and ``size_m``
    across, centred on the start line. Tile heights are uniform in
    [``min_height_m``, ``max_height_m``], drawn from the experiment's ``seed``.
    The ground around the square is at ``ground_height_m`` (default: the lowest
    tile height, so the robot meets the tiles' height differences and no step
    onto the square); the robot knows nothing of the terrain.
    """

    tile_m: PositiveFloat = 0.2
    size_m: PositiveFloat = 4.0
    start_x_m: NonNegativeFloat = 0.25
    min_height_m: NonNegativeFloat = 0.025
    max_height_m: NonNegativeFloat = 0.05
    ground_height_m: NonNegativeFloat | None = None

    @model_validator(mode="after")
    def _check(self) -> "TerrainConfig":
        if self.max_height_m < self.min_height_m:
            raise ValueError(f"scenario.terrain.max_height_m ({self.max_height_m}) must not "
                             f"be below min_height_m ({self.min_height_m})")
        if self.ground_height_m is not None and self.ground_height_m > self.min_height_m:
            raise ValueError(f"scenario.terrain.ground_height_m ({self.ground_height_m}) must "
                             f"not be above min_height_m ({self.min_height_m}): the square "
                             f"is a field of tiles on the ground (a step up onto it, or none)")
        if not is_multiple(self.size_m, self.tile_m):
            raise ValueError(f"scenario.terrain.size_m ({self.size_m}) must be a multiple of "
                             f"tile_m ({self.tile_m})")
        return self

    @property
    def ground_m(self) -> float:
        """The height of the ground around the square [m]."""
        return self.min_height_m if self.ground_height_m is None else self.ground_height_m


class WalkScenario(Strict):
    """Walk straight ahead for ``n_steps`` steps and stand (Sect. 7.1.1-7.1.3).

    With ``turn_rad_per_step`` or ``lateral_m`` set, every step is the command
    ``(step_length_m, lateral_m, turn_rad_per_step)`` of command-driven walking
    (``plan_footsteps_from_commands``), followed by a closing step beside the last
    foot. The humanoid trial reads these two keys; the model plant's footsteps
    (``harness.trial.footsteps``) do not yet, so leave them 0 there.
    """

    kind: Literal["walk"]
    n_steps: Annotated[Int, Field(ge=0, le=1000)] = 5
    step_length_m: NonNegativeFloat = 0.8
    settle_s: NonNegativeFloat = 1.0
    push: PushConfig | None = None
    turn_rad_per_step: Annotated[Float, Field(ge=-0.5, le=0.5)] = 0.0
    lateral_m: Annotated[Float, Field(ge=-0.1, le=0.1)] = 0.0
    # The push-recovery ramp (Sect. 7.2.3); walk in place with n_steps enough to last.
    push_ramp: PushRampConfig | None = None
    # Uneven terrain (Sect. 7.2.4, humanoid only): success is leaving its square.
    terrain: TerrainConfig | None = None
    # Steer the straight walk back to its heading from the robot's true support
    # foot (humanoid, straight walks only: the footsteps beyond the MPC's preview
    # are replanned at every step, walking.planning.heading).
    keep_heading: StrictBool = False

    @model_validator(mode="after")
    def _one_push_kind(self) -> "WalkScenario":
        if self.push is not None and self.push_ramp is not None:
            raise ValueError("push and push_ramp cannot both be set (a trial has one push "
                             "or one ramp): remove scenario.push or scenario.push_ramp")
        if self.keep_heading and (self.turn_rad_per_step or self.lateral_m):
            raise ValueError("scenario.keep_heading steers a straight walk: leave "
                             "turn_rad_per_step and lateral_m at 0 with it")
        t = self.terrain
        if t is not None and self.n_steps * self.step_length_m < t.start_x_m + t.size_m:
            raise ValueError(
                f"scenario.n_steps x step_length_m ({self.n_steps} x {self.step_length_m} m) "
                "does not "
                f"reach the terrain's far edge at {t.start_x_m + t.size_m:g} m: the robot "
                "could never leave the square")
        return self


class DiskScenario(Strict):
    """Walk around a disk and back to the start (Sect. 7.2.1).

    The robot starts with the disk's centre ``center_distance_m`` to its left and
    walks counter-clockwise around it with steps of ``step_length_m``, each step's
    turn chosen from the robot's current position so as to keep
    ``keep_distance_m`` from the centre (``walking.planning.circuit``), until it is
    back at the start. Success: no fall, a whole lap (the COM sweeps at least
    0.95 of a turn about the disk's centre), and neither the COM nor a sole ever
    over the disk. How far from its start the loop closes is reported
    (``loop_closure_error_m``), not judged: the feet slip.
    """

    kind: Literal["disk"]
    disk_radius_m: PositiveFloat = 1.35
    center_distance_m: PositiveFloat = 1.8
    keep_distance_m: PositiveFloat = 2.0
    step_length_m: PositiveFloat = 0.15
    lookahead_m: PositiveFloat = 0.5
    max_turn_rad: Annotated[Float, Field(gt=0, le=0.5)] = 0.3
    # Steer each step by the robot's true position (humanoid; the footsteps beyond
    # the MPC's preview are replanned at every step), not only the planned one.
    steer_by_position: StrictBool = True
    settle_s: NonNegativeFloat = 1.0

    @model_validator(mode="after")
    def _check(self) -> "DiskScenario":
        if not self.disk_radius_m < self.center_distance_m:
            raise ValueError(f"scenario.disk_radius_m ({self.disk_radius_m}) must be below "
                             f"center_distance_m ({self.center_distance_m}): the robot "
                             "would start on the disk")
        if not self.disk_radius_m < self.keep_distance_m:
            raise ValueError(f"scenario.keep_distance_m ({self.keep_distance_m}) must exceed "
                             f"disk_radius_m ({self.disk_radius_m})")
        return self


class CommandSegment(Strict):
    """From ``start_s`` on, every step takes the command (X, Y, alpha per step)."""

    start_s: NonNegativeFloat
    x_m: Float = 0.0
    y_m: Float = 0.0
    yaw_rate_rad_s: Float = 0.0


#: Sect. 7.2.2: in place, forward, diagonal, diagonal while turning right, in place.
PAPER_OMNI_SCHEDULE = (
    CommandSegment(start_s=0.0),
    CommandSegment(start_s=2.0, x_m=0.1),
    CommandSegment(start_s=10.0, x_m=0.1, y_m=0.05),
    CommandSegment(start_s=20.0, x_m=0.2, y_m=0.05, yaw_rate_rad_s=-math.radians(15.0)),
    CommandSegment(start_s=32.0),
)


class OmniScenario(Strict):
    """Omnidirectional walking on a command schedule (Sect. 7.2.2).

    Each step takes the command of the segment in force when it starts, times
    ``scale_factor``, through the first-order lag of ``filter_gain`` per step
    (``walking.planning.footsteps.CommandFilter``); X and Y are per step, the yaw
    rate becomes a turn of ``yaw_rate_rad_s x`` the step time per step. Steps run
    until ``end_s``, then the feet close. ``part = "last"`` runs the schedule's
    last moving segment alone: in place until the first segment's end, that
    command for as long as it lasts in the schedule, then in place again.
    Success: the schedule walked without a fall.
    """

    kind: Literal["omni"]
    schedule: list[CommandSegment] = list(PAPER_OMNI_SCHEDULE)
    end_s: PositiveFloat = 36.0
    scale_factor: Annotated[Float, Field(ge=0, le=5)] = 1.0
    filter_gain: Annotated[Float, Field(gt=0, le=1)] = 0.5
    part: Literal["all", "last"] = "all"
    settle_s: NonNegativeFloat = 1.0

    @model_validator(mode="after")
    def _check(self) -> "OmniScenario":
        starts = [s.start_s for s in self.schedule]
        if not starts or starts != sorted(starts) or len(set(starts)) != len(starts):
            raise ValueError(f"scenario.schedule start_s must be strictly increasing, got {starts}")
        if starts[-1] >= self.end_s:
            raise ValueError(f"scenario.end_s ({self.end_s}) must come after the last segment's "
                             f"start ({starts[-1]})")
        return self

    def segments(self) -> list[CommandSegment]:
        """The schedule this trial walks (all of it, or its last moving segment)."""
        if self.part == "all":
            return list(self.schedule)
        moving = [k for k, s in enumerate(self.schedule)
                  if (s.x_m, s.y_m, s.yaw_rate_rad_s) != (0.0, 0.0, 0.0)]
        if not moving:
            return list(self.schedule)
        k = moving[-1]
        end = self.schedule[k + 1].start_s if k + 1 < len(self.schedule) else self.end_s
        first = self.schedule[1].start_s if len(self.schedule) > 1 else 0.0
        last = self.schedule[k]
        return [CommandSegment(start_s=0.0),
                last.model_copy(update={"start_s": first}),
                CommandSegment(start_s=first + end - last.start_s)]

    def duration_s(self) -> float:
        """When stepping stops [s from the first step's start]."""
        if self.part == "all":
            return self.end_s
        return self.segments()[-1].start_s + (self.end_s - self.schedule[-1].start_s)


class Obstacle(Strict):
    """An axis-aligned box (``size``) or a disk (``radius``) on the grid map."""

    center: Point
    size: Point | None = None
    radius: PositiveFloat | None = None

    @model_validator(mode="after")
    def _one_shape(self) -> "Obstacle":
        if (self.size is None) == (self.radius is None):
            raise ValueError("an obstacle has either size = [sx, sy] or radius (not both, "
                             "not neither)")
        return self


class PathScenario(Strict):
    """A* from start to goal on a grid map, then walk the footsteps (Sect. 7.1.4)."""

    kind: Literal["path"]
    bounds: tuple[Float, Float, Float, Float]
    start: Point
    goal: Point
    obstacles: list[Obstacle] = []
    cell_size_m: PositiveFloat = 0.1
    inflation: Annotated[Float, Field(ge=1)] = 1.1
    step_length_m: PositiveFloat = 0.1
    clearance_m: NonNegativeFloat | None = None  # default: half_width + foot_width
    goal_tolerance_m: PositiveFloat = 0.1
    settle_s: NonNegativeFloat = 1.0

    @model_validator(mode="after")
    def _check(self) -> "PathScenario":
        x_min, y_min, x_max, y_max = self.bounds
        if not (x_max > x_min and y_max > y_min):
            raise ValueError(f"scenario.bounds [x_min, y_min, x_max, y_max] must span a "
                             f"rectangle, got {list(self.bounds)}")
        return self


Scenario = Annotated[WalkScenario | PathScenario | DiskScenario | OmniScenario,
                     Field(discriminator="kind")]

SCENARIO_KINDS = ("walk", "path", "disk", "omni")
UNION_TAGS = {"scenario": SCENARIO_KINDS, "plant": ("model", "humanoid")}
#: The controllers' models: the baseline, the paper's three-mass realization and the
#: three-mass model with the legs as known inputs (``harness.run.controller.build_controller``).
MODELS = ("lipm", "three_mass", "three_mass_prescribed")
Model = Literal["lipm", "three_mass", "three_mass_prescribed"]


class SearchConfig(Strict):
    """Bisection for the largest magnitude of a scalar key that a trial survives.

    The search goes from ``low`` (which must survive) towards ``high`` (either
    side of ``low``) until the bracket is narrower than ``resolution``; the result
    is stored in the experiment's metrics under ``metric``.
    """

    metric: Annotated[str, Field(pattern=r"^[a-z0-9_]+$")]
    key: str
    low: Float
    high: Float
    resolution: PositiveFloat

    @model_validator(mode="after")
    def _range(self) -> "SearchConfig":
        if self.low == self.high:
            raise ValueError(f"low and high must differ (both {self.low})")
        return self


class RecordingConfig(Strict):
    """What goes into each trial's MCAP log."""

    enabled: StrictBool = True
    plant_decimation: Annotated[Int, Field(ge=1)] = 10  # physics samples per /plant message
    flush_every_s: PositiveFloat = 1.0
    visual: StrictBool = True  # foxglove.SceneUpdate and FrameTransforms topics


class Experiment(Strict):
    """One experiment: which model controls which plant through which scenario."""

    name: Annotated[str, Field(pattern=r"^[A-Za-z0-9_.-]+$")]
    description: str = ""
    model: Model = "three_mass"
    compare: list[Model] | None = None  # run every listed model on identical trials
    seed: Annotated[Int, Field(ge=0)] = 0
    controller: ControllerConfig = ControllerConfig()
    estimator: EstimatorConfig = EstimatorConfig()
    gait: GaitConfig = GaitConfig()
    plant: PlantConfig = ModelPlantConfig()
    # The humanoid's robot; left out of dumps and hashes when it is the default (COMAN
    # unscaled), so every config without [robot] hashes as before the section existed.
    robot: RobotConfig = RobotConfig()
    scenario: Scenario
    search: list[SearchConfig] = []
    # dotted key -> values; the grid is their product. A table as a value is merged
    # into the table at its key, so one key can vary several settings together (an
    # ablation: plant = [{}, {landing_compliance = false}, ...]).
    sweep: dict[str, list[Any]] = {}
    recording: RecordingConfig = RecordingConfig()

    @model_validator(mode="before")
    @classmethod
    def _robot_gait_defaults(cls, data: Any) -> Any:
        """On the humanoid, the gait's feet not set are the robot's own."""
        if not isinstance(data, dict):
            return data
        plant, gait = data.get("plant"), data.get("gait", {})
        if not (isinstance(plant, dict) and plant.get("kind") == "humanoid"
                and isinstance(gait, dict)):
            return data
        missing = [k for k in ROBOT_GAIT_KEYS if k not in gait]
        if not missing:
            return data
        try:
            robot = RobotConfig.model_validate(data.get("robot", {}))
            defaults = robot_gait_defaults(robot)
        except (ValidationError, ModelDefinitionError, TypeError):
            return data  # the robot section's own validation says what is wrong
        return {**data, "gait": {**gait, **{k: defaults[k] for k in missing}}}

    @model_serializer(mode="wrap")
    def _drop_default_robot(self, handler: Any) -> Any:
        data = handler(self)
        if isinstance(data, dict) and self.robot == RobotConfig():
            data.pop("robot", None)
        return data

    @field_validator("sweep")
    @classmethod
    def _no_empty_sweep(cls, sweep: dict[str, list[Any]]) -> dict[str, list[Any]]:
        for key, values in sweep.items():
            if not values:
                raise ValueError(f"sweep.{key} has no values: the sweep would run no trial "
                                 "(remove the key, or give it values)")
        return sweep

    @model_validator(mode="after")
    def _check_periods(self) -> "Experiment":
        dt = self.controller.control_dt_s
        if not (is_multiple(dt, self.plant.physics_dt_s) and dt >= self.plant.physics_dt_s):
            raise ValueError(
                f"controller.control_dt_s ({self.controller.control_dt_s}) must be a "
                f"multiple of plant.physics_dt_s ({self.plant.physics_dt_s})"
            )
        for name in ("initialize_s", "single_support_s", "double_support_s", "start_s"):
            if not is_multiple(getattr(self.gait, name), dt):
                raise ValueError(
                    f"gait.{name} ({getattr(self.gait, name)}) must be a multiple of "
                    f"controller.control_dt_s ({dt})"
                )
        return self

    @model_validator(mode="after")
    def _check_scenario(self) -> "Experiment":
        s = self.scenario
        if self.plant.kind != "humanoid" and self.robot != RobotConfig():
            raise ValueError("robot: the [robot] section describes the humanoid's robot; "
                             "it needs plant.kind = \"humanoid\" (the model plant's masses "
                             "are plant.leg_mass_kg and plant.torso_mass_kg)")
        if getattr(s, "terrain", None) is not None and self.plant.kind != "humanoid":
            raise ValueError("scenario.terrain needs plant.kind = \"humanoid\" (the model "
                             "plant has no ground to be uneven)")
        if getattr(s, "keep_heading", False) and self.plant.kind != "humanoid":
            raise ValueError("scenario.keep_heading needs plant.kind = \"humanoid\" (the "
                             "model plant walks its plan, it has no heading to lose)")
        if isinstance(s, OmniScenario):
            widest = s.scale_factor * max(abs(g.y_m) for g in s.schedule)
            if widest >= 2 * self.gait.half_width_m:
                raise ValueError(
                    f"scenario.scale_factor x the widest y_m ({widest:g} m) must stay below "
                    f"2 x gait.half_width_m ({2 * self.gait.half_width_m:g} m), or a foot "
                    "would land on or across the other")
        return self


def is_multiple(value: float, period: float) -> bool:
    """Whether ``value`` is an integer multiple of ``period`` (within rounding)."""
    ratio = value / period
    return math.isclose(ratio, round(ratio), abs_tol=1e-9)
