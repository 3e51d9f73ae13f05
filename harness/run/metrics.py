"""Per-trial metrics, computed in the worker right after the trial from its trace.

Units are in the key names. Every metric here is a function of what the trial
recorded; nothing is typed in.
"""

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np


@dataclass
class TrialTrace:
    """Per-cycle arrays collected during a trial (appended, then stacked).

    Attributes:
        time: Cycle end times, (N,) [s].
        zmp: The ZMP the metrics judge, (N, 2) [m]: on the model plant its true ZMP
            (eq. (4) on the true accelerations); on the humanoid the ZMP its ankle
            force/torque sensors measure, in the plan frame (the robot has no
            other truth for it).
        zmp_reference: ZMP reference, (N, 2) [m].
        zmp_outside: Distance of that ZMP outside the support polygon, (N,) [m].
        solve_ms: MPC wall time of both planes, (N,) [ms].
        slack: Largest ZMP slack of the two planes, (N,) [m].
        measurement_error: Measured minus true outputs, (N, 2, k) [m].
        estimate_error: Estimated minus true positions of the model's masses,
            (N, n_masses, 2) [m].
        com: Plant whole-body COM, (N, 2) [m].
        capture_outside: Distance of the capture point beyond the feet, (N,) [m].
    """

    time: list = field(default_factory=list)
    zmp: list = field(default_factory=list)
    zmp_reference: list = field(default_factory=list)
    zmp_outside: list = field(default_factory=list)
    solve_ms: list = field(default_factory=list)
    slack: list = field(default_factory=list)
    measurement_error: list = field(default_factory=list)
    estimate_error: list = field(default_factory=list)
    com: list = field(default_factory=list)
    capture_outside: list = field(default_factory=list)

    def arrays(self) -> dict[str, np.ndarray]:
        """The trace as stacked arrays."""
        return {k: np.asarray(v, dtype=float) for k, v in vars(self).items()}


def _rms(values: np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.square(values)))) if values.size else 0.0


def trial_metrics(trace: TrialTrace, fell: bool, fall_reason: str | None,
                  duration_s: float | None = None) -> dict:
    """The metrics every trial reports (see the README for their definitions);
    ``duration_s``: the simulated time at the end or the fall [s] (default: the
    trace's last time)."""
    a = trace.arrays()
    n = a["time"].size
    if duration_s is None:
        duration_s = float(a["time"][-1]) if n else 0.0
    return {
        "fell": bool(fell),
        "fall_reason": fall_reason,
        "duration_s": float(duration_s),
        "zmp_max_violation_m": float(a["zmp_outside"].max()) if n else 0.0,
        "capture_point_max_outside_m": float(a["capture_outside"].max()) if n else 0.0,
        "zmp_rms_error_m": _rms(np.linalg.norm(a["zmp"] - a["zmp_reference"], axis=-1)),
        "mpc_solve_ms_median": float(np.median(a["solve_ms"])) if n else 0.0,
        "mpc_solve_ms_p99": float(np.percentile(a["solve_ms"], 99)) if n else 0.0,
        "mpc_slack_active_cycles": int(np.sum(a["slack"] > 1e-6)),
        "measurement_noise_rms_m": _rms(a["measurement_error"]),
        "estimate_rms_error_m": _rms(a["estimate_error"]),
    }


def push_ramp_metrics(pushes: Sequence, stopped_s: float, fell_at_s: float | None,
                      total_mass_kg: float) -> dict:
    """What a push ramp (``scenario.push_ramp``) measures, on either backend.

    A push is withstood when the robot has not fallen before the next push starts
    (for the last push: by the end of the trial), and it was applied in full.
    The fall is charged to the last push that started at or before it.

    Args:
        pushes: The ramp's pushes in time order (``start_s``, ``duration_s``,
            ``force_n`` as (x, y) [N], e.g. ``walking.sim.model_plant.Push``).
        stopped_s: When the trial stopped (its end, or the fall) [s].
        fell_at_s: When the robot fell (or the controller failed) [s]; None if not.
        total_mass_kg: The robot's (or plant's) total mass, for the velocity change.

    Returns:
        ``pushes_applied`` (pushes started before the trial stopped),
        ``max_withstood_force_n``, ``max_withstood_impulse_ns`` (force x duration),
        ``max_withstood_velocity_change_mps`` (impulse / total mass), all None if
        the first push already failed (or none was applied), and
        ``fall_push_force_n``: the force of the push during or after which the
        robot fell (None without a fall after a push).
    """
    eps = 1e-9
    pushes = sorted(pushes, key=lambda p: p.start_s)
    applied = [p for p in pushes if p.start_s < stopped_s - eps]
    best = None
    for k, p in enumerate(applied):
        next_start = pushes[k + 1].start_s if k + 1 < len(pushes) else math.inf
        complete = p.start_s + p.duration_s <= stopped_s + eps
        survived = fell_at_s is None or fell_at_s >= next_start - eps
        force = float(np.hypot(*p.force_n))
        if complete and survived and (best is None or force > best[0]):
            best = (force, p.duration_s)
    failed = None
    if fell_at_s is not None:
        before = [p for p in applied if p.start_s <= fell_at_s + eps]
        failed = float(np.hypot(*before[-1].force_n)) if before else None
    impulse = None if best is None else best[0] * best[1]
    return {
        "pushes_applied": len(applied),
        "max_withstood_force_n": None if best is None else best[0],
        "max_withstood_impulse_ns": impulse,
        "max_withstood_velocity_change_mps": (None if impulse is None
                                              else impulse / float(total_mass_kg)),
        "fall_push_force_n": failed,
    }
