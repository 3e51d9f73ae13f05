"""Per-trial metrics, computed in the worker right after the trial from its trace.

Units are in the key names. Every metric here is a function of what the trial
recorded; nothing is typed in.
"""

from dataclasses import dataclass, field

import numpy as np


@dataclass
class TrialTrace:
    """Per-cycle arrays collected during a trial (appended, then stacked).

    Attributes:
        time: Cycle end times, (N,) [s].
        true_zmp: Plant ZMP, (N, 2) [m].
        zmp_reference: ZMP reference, (N, 2) [m].
        zmp_outside: Distance of the true ZMP outside the support polygon, (N,) [m].
        solve_ms: MPC wall time of both planes, (N,) [ms].
        slack: Largest ZMP slack of the two planes, (N,) [m].
        measurement_error: Measured minus true outputs, (N, 2, k) [m].
        estimate_error: Estimated minus true positions of the model's masses,
            (N, n_masses, 2) [m].
        com: Plant whole-body COM, (N, 2) [m].
        capture_outside: Distance of the capture point beyond the feet, (N,) [m].
    """

    time: list = field(default_factory=list)
    true_zmp: list = field(default_factory=list)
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


def trial_metrics(trace: TrialTrace, fell: bool, fall_reason: str | None) -> dict:
    """The metrics every trial reports (see the README for their definitions)."""
    a = trace.arrays()
    n = a["time"].size
    return {
        "fell": bool(fell),
        "fall_reason": fall_reason,
        "duration_s": float(a["time"][-1]) if n else 0.0,
        "zmp_max_violation_m": float(a["zmp_outside"].max()) if n else 0.0,
        "capture_point_max_outside_m": float(a["capture_outside"].max()) if n else 0.0,
        "zmp_rms_error_m": _rms(np.linalg.norm(a["true_zmp"] - a["zmp_reference"], axis=-1)),
        "mpc_solve_ms_median": float(np.median(a["solve_ms"])) if n else 0.0,
        "mpc_solve_ms_p99": float(np.percentile(a["solve_ms"], 99)) if n else 0.0,
        "mpc_slack_active_cycles": int(np.sum(a["slack"] > 1e-6)),
        "measurement_noise_rms_m": _rms(a["measurement_error"]),
        "estimate_rms_error_m": _rms(a["estimate_error"]),
    }
