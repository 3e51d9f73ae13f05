"""The last second before a fall, cycle by cycle, from a recorded humanoid trial.

Picks a fallen trial of a finished run (``tmh run``; recording on, the default)
and prints, from its log, every other control cycle from ``--before`` seconds
ahead of the fall's onset (``fall_onset_s`` of :mod:`walking.robot.failure`) to
just after it:

- each sole's world y and z [m] and its roll and pitch [rad] (the encoders' leg
  chain under the IMU's waist attitude, as the landing compliance sees it);
- the true COM's world y [m], its y velocity [m/s] and its DCM's y, ``y + vy /
  omega`` [m] (``omega`` of a 0.5 m pendulum);
- the F/T ZMP's world y [m], each foot's CoP error (measured less wanted, y, in
  its sole's frame; blank when the foot is not loaded) and the landing
  compliance's mode per foot (0 stiff, 1 soft in the air, 2 landed and soft, 3
  stiffening);
- the waist's tilt [rad].

Trials are filtered by ``--model``, ``--foot`` (the foot that carried the fall's
onset) and ``--direction`` (``fall_direction``), then ``--index`` picks one.

With ``--landings`` it reads every trial of the run instead and prints, per
model, where the DCM was 0.1 s after each touchdown (landing compliance mode 2),
sideways from the landed sole's centre in the waist's heading frame, positive
outward (to the left of a left foot): over the landings of the trials that did
not fall, and at the last landing before the onset of the foot that carried an
outward fall (``fall_direction`` the side of ``fall_foot``). The sole reaches 0.05
m outward of its centre.

With ``--liftoffs`` it reads every trial of the run and bins, per model, each
lift-off (double to single support) by how far the DCM still lags inside the new
stance sole, towards the foot that lifts [m] (sideways in the waist's heading
frame; negative: already outward of the stance sole), with the share of the
lift-offs after which a fall's onset came within ``FOLLOW_S``.

With ``--ground`` it reads every trial of a terrain run and bins, per model, each
touchdown on the square (landing compliance mode 2) by the true tiles under the landed sole
0.1 s later (the trial's seed and tile size give them; the sole's footprint from
its true position and the waist's heading): the height step under it (the
highest tile less the lowest, 0 on one tile) and the share of the sole over its
highest tile, with the share of the touchdowns after which a fall's onset came
within ``FOLLOW_S``; and every lift-off by the height step under the new stance
sole, with the DCM's lag inside it (as ``--liftoffs``) and how many a fall
followed.

With ``--rocking`` it bins every single support of every trial by how far the
stance sole turned (roll and pitch, true) in its first ``ROCK_WINDOW_S``, with
how many a fall's onset followed within ``FOLLOW_S`` of the lift-off and, per
bin, the medians of the waist's tilt over the same window, the stance ankle's
tracking error and peak torque, and the share of the window its landing
compliance was not stiff. Run from the repository root (a second or two; about a
minute with ``--landings``, ``--liftoffs``, ``--ground`` or ``--rocking`` on the
terrain run of Table 2):

    python benchmarks/fall_trace.py runs/terrain/<run> [--model three_mass]
        [--foot right] [--direction right] [--index 0] [--before 1.3]
    python benchmarks/fall_trace.py runs/terrain/<run> --landings
    python benchmarks/fall_trace.py runs/terrain/<run> --liftoffs
    python benchmarks/fall_trace.py runs/terrain/<run> --ground
    python benchmarks/fall_trace.py runs/terrain/<run> --rocking
"""

import harness  # noqa: F401  (pins NumPy's and OpenBLAS's kernels, as tmh does, before NumPy)

# isort: split

import argparse
from pathlib import Path

import numpy as np

from harness.config.files import validate_experiment
from harness.log.reader import read_log
from harness.report.runs import Run, all_trials
from harness.report.table2 import MODELS
from harness.run.humanoid_setup import terrain_field
from walking.robot.description import load_description
from walking.robot.ik import roll_pitch
from walking.robot.kinematics import kinematics
from walking.robot.landing_compliance import sole_slopes
from walking.robot.rotations import quat_to_matrix
from walking.state_machine import WalkState

ROOT = Path(__file__).resolve().parents[1]
OMEGA = float(np.sqrt(9.81 / 0.5))  # [1/s], the DCM's pendulum
SETTLE_ROWS = 5  # the DCM is read 0.1 s (5 cycles) after a touchdown
FOLLOW_S = 1.5  # --liftoffs: a fall's onset this soon after a lift-off follows it [s]
LAG_BINS_M = (-np.inf, 0.0, 0.04, 0.07, 0.10, 0.15, np.inf)  # --liftoffs' bins [m]
# --ground's bins: the height step under a sole [m], the share of it on its highest tile
STEP_BINS_M = (0.0, 1e-9, 0.005, 0.010, 0.015, 0.020, np.inf)
STEP_LABELS = ("0 mm (one tile)", "0-5 mm", "5-10 mm", "10-15 mm", "15-20 mm", ">= 20 mm")
SHARE_BINS = (0.0, 0.25, 0.5, 0.75, 1.0 - 1e-9, np.inf)
SHARE_LABELS = ("0-25 %", "25-50 %", "50-75 %", "75-100 %", "all (one tile)")
LIFT_STEP_BINS_M = (0.0, 1e-9, 0.01, 0.02, np.inf)  # ... and the lift-offs' coarser ones
LIFT_STEP_LABELS = ("0 mm (one tile)", "0-10 mm", "10-20 mm", ">= 20 mm")
ROCK_WINDOW_S = 0.12  # --rocking: the first part of each single support [s]
ROCK_BINS_RAD = (0.0, 0.02, 0.05, 0.10, np.inf)  # --rocking: how far the stance sole turned


def _followed(onset: float | None, time: float) -> bool:
    """Whether a fall's onset (None: the trial did not fall) came within
    ``FOLLOW_S`` after ``time`` [s]."""
    return onset is not None and 0.0 <= onset - time < FOLLOW_S


def _coman():
    """The packaged COMAN's kinematics."""
    return kinematics(load_description(ROOT / "walking" / "robots" / "coman"))


def _floats(column) -> np.ndarray:
    """A logged column of nested lists with None (not loaded) as NaN."""
    def clean(v):
        return np.nan if v is None else [clean(x) for x in v] if isinstance(v, list) else v
    return np.array([clean(list(row)) for row in column], dtype=float)


def _dcm(r) -> np.ndarray:
    """The true COM's DCM on the ground (N, 2) [m] of a /robot table."""
    return (np.stack(r.true_com.to_numpy())[:, :2]
            + np.stack(r.true_com_velocity.to_numpy())[:, :2] / OMEGA)


def _outward(dcm: np.ndarray, soles: np.ndarray, yaw: np.ndarray, i: int, foot: int) -> float:
    """How far the DCM of row ``i`` lies outward of ``foot``'s sole (0 left, 1 right)
    [m], sideways in the waist's heading frame (to the left of a left foot)."""
    dx, dy = dcm[i] - soles[i, foot, :2]
    sideways = -np.sin(yaw[i]) * dx + np.cos(yaw[i]) * dy  # left of the heading
    return sideways if foot == 0 else -sideways


def landing_offsets(run: Run, trial: dict) -> list[tuple[int, bool, float]]:
    """Per touchdown of ``trial`` before its fall's onset (or its end): the foot
    (0 left, 1 right), whether it is that foot's last touchdown before the onset,
    and the DCM's outward offset [m] from the sole's centre 0.1 s later."""
    r = read_log(run.trial_file(trial["path"], "log.mcap"), "/robot")
    t, yaw = r.log_time_s.to_numpy(), r.waist_yaw_rad.to_numpy()
    soles, mode = np.stack(r.sole_positions.to_numpy()), np.stack(r.landing_mode.to_numpy())
    dcm = _dcm(r)
    end = trial["fall_onset_s"] if trial.get("fell") else t[-1]
    out = []
    for foot in (0, 1):
        touchdowns = [i for i in np.flatnonzero((mode[1:, foot] == 2)
                                                & (mode[:-1, foot] != 2)) + 1
                      if i + SETTLE_ROWS < len(t) and t[i + SETTLE_ROWS] <= end]
        for n, i in enumerate(touchdowns):
            out.append((foot, n == len(touchdowns) - 1,
                        _outward(dcm, soles, yaw, i + SETTLE_ROWS, foot)))
    return out


def landings(run: Run) -> None:
    """The ``--landings`` table (module docstring)."""
    print(f"{'model':22} | {'landings (no fall): median, max, beyond 0.05 m':>47} | "
          f"{'outward falls, last landing: median, max, beyond':>50}")
    for model in MODELS:
        kept, fallen = [], []
        for trial in all_trials(run, model):
            offsets = landing_offsets(run, trial)
            if not trial.get("fell"):
                kept += [off for _, _, off in offsets]
            elif trial.get("fall_direction") == trial.get("fall_foot"):  # outward
                side = ("left", "right").index(trial["fall_foot"])
                fallen += [off for foot, last, off in offsets if foot == side and last]
        cells = [f"{len(v)}: {np.median(v):+.3f}, {np.max(v):+.3f}, {np.sum(np.array(v) > 0.05)}"
                 if v else "-" for v in (kept, fallen)]
        print(f"{model:22} | {cells[0]:>47} | {cells[1]:>50}")


def liftoff_lags(run: Run, trial: dict) -> list[tuple[float, float, int]]:
    """Per lift-off of ``trial``: its time [s], how far the DCM lags inside the
    new stance sole, towards the lifting foot [m] (see the module docstring), and
    the stance foot (0 left, 1 right)."""
    path = run.trial_file(trial["path"], "log.mcap")
    r, c = read_log(path, "/robot"), read_log(path, "/control")
    t, yaw = r.log_time_s.to_numpy(), r.waist_yaw_rad.to_numpy()
    soles, dcm = np.stack(r.sole_positions.to_numpy()), _dcm(r)
    state, stance = c.state.to_numpy(), c.stance_side.to_numpy()
    rows = np.searchsorted(t, c.log_time_s.to_numpy())
    out = []
    for k in np.flatnonzero((state[1:] == WalkState.SINGLE_SUPPORT)
                            & (state[:-1] == WalkState.DOUBLE_SUPPORT)) + 1:
        i, foot = rows[k], int(stance[k])
        if i < len(t):  # inside the stance sole: the negative of outward
            out.append((float(t[i]), -_outward(dcm, soles, yaw, i, foot), foot))
    return out


def liftoffs(run: Run) -> None:
    """The ``--liftoffs`` table (module docstring)."""
    edges = LAG_BINS_M
    inner = zip(edges[1:-2], edges[2:-1], strict=True)
    labels = [f"< {edges[1]:+.2f} m", *(f"{lo:+.2f}..{hi:+.2f} m" for lo, hi in inner),
              f"> {edges[-2]:+.2f} m"]
    print(f"lift-offs by the DCM's lag inside the stance sole, and how many a fall's onset "
          f"followed within {FOLLOW_S:g} s")
    print(f"{'model':22} | " + " | ".join(f"{label:>14}" for label in labels))
    for model in MODELS:
        counts = np.zeros((2, len(edges) - 1), dtype=int)  # lift-offs, then a fall
        for trial in all_trials(run, model):
            onset = trial.get("fall_onset_s") if trial.get("fell") else None
            for time, lag, _ in liftoff_lags(run, trial):
                b = int(np.searchsorted(edges, lag, side="right")) - 1
                counts[0, b] += 1
                counts[1, b] += _followed(onset, time)
        cells = [f"{f}/{n} ({100 * f / n:.0f} %)" if n else "-" for n, f in counts.T]
        print(f"{model:22} | " + " | ".join(f"{cell:>14}" for cell in cells))


def ground_under(field, centre: np.ndarray, yaw: float, half: np.ndarray
                 ) -> tuple[float, float] | None:
    """The height step [m] under a sole (centre (2,), heading, half sizes (2,)) and
    the share of it over its highest tile, from a 9 x 5 grid of points on it; None
    if no point of it is over the square."""
    u, v = np.meshgrid(np.linspace(-1.0, 1.0, 9), np.linspace(-1.0, 1.0, 5), indexing="ij")
    local = np.stack([u.ravel() * half[0], v.ravel() * half[1]], axis=1)
    c, s = np.cos(yaw), np.sin(yaw)
    points = centre + local @ np.array([[c, s], [-s, c]])
    ij = np.floor((points - field.origin) / field.tile).astype(int)
    n = field.heights.shape[0]
    inside = np.all((ij >= 0) & (ij < n), axis=1)
    if not inside.any():
        return None
    h = np.zeros(len(points))
    h[inside] = field.heights[ij[inside, 0], ij[inside, 1]]
    return float(h.max() - h.min()), float(np.mean(h >= h.max() - 1e-12))


def touchdown_grounds(run: Run, trial: dict, kin) -> list[tuple[float, float, float, int]]:
    """Per touchdown on the square of ``trial`` before its fall's onset (or its
    end): its time [s], the height step under the landed sole [m], the share of it
    on its highest tile, 0.1 s later (see the module docstring), and the foot."""
    exp = validate_experiment(run.trial_json(trial["path"], "trial.json"), trial["path"])
    field = terrain_field(exp)
    r = read_log(run.trial_file(trial["path"], "log.mcap"), "/robot")
    t, yaw = r.log_time_s.to_numpy(), r.waist_yaw_rad.to_numpy()
    soles, mode = np.stack(r.sole_positions.to_numpy()), np.stack(r.landing_mode.to_numpy())
    end = trial["fall_onset_s"] if trial.get("fell") else t[-1]
    out = []
    for foot, leg in enumerate(kin.legs):
        for i in np.flatnonzero((mode[1:, foot] == 2) & (mode[:-1, foot] != 2)) + 1:
            k = i + SETTLE_ROWS
            if k >= len(t) or t[k] > end:
                continue
            c, s = np.cos(yaw[k]), np.sin(yaw[k])
            centre = soles[k, foot, :2] + np.array([[c, -s], [s, c]]) @ leg.sole_centre[:2]
            ground = ground_under(field, centre, yaw[k], leg.sole_half[:2])
            if ground is not None:  # on the square
                out.append((float(t[i]), *ground, foot))
    return out


def grounds(run: Run) -> None:
    """The ``--ground`` tables (module docstring)."""
    kin = _coman()
    tables = {"height step under the sole": (STEP_BINS_M, STEP_LABELS, 1),
              "share of the sole on its highest tile": (SHARE_BINS, SHARE_LABELS, 2)}
    rows = {model: [(trial.get("fall_onset_s") if trial.get("fell") else None,
                     touchdown_grounds(run, trial, kin), liftoff_lags(run, trial))
                    for trial in all_trials(run, model)] for model in MODELS}
    for title, (edges, labels, column) in tables.items():
        print(f"touchdowns by the {title}, and how many a fall's onset followed within "
              f"{FOLLOW_S:g} s")
        print(f"{'model':22} | " + " | ".join(f"{label:>14}" for label in labels))
        for model in MODELS:
            counts = np.zeros((2, len(edges) - 1), dtype=int)
            for onset, touchdowns, _ in rows[model]:
                for time, *values, _ in touchdowns:
                    b = int(np.searchsorted(edges, values[column - 1], side="right")) - 1
                    counts[0, b] += 1
                    counts[1, b] += _followed(onset, time)
            cells = [f"{f}/{n} ({100 * f / n:.0f} %)" if n else "-" for n, f in counts.T]
            print(f"{model:22} | " + " | ".join(f"{cell:>14}" for cell in cells))
    edges, labels = LIFT_STEP_BINS_M, LIFT_STEP_LABELS
    print(f"lift-offs by the height step under the new stance sole (its last touchdown): "
          f"the DCM's lag inside it, median and 90th percentile [m], and the share a "
          f"fall's onset followed within {FOLLOW_S:g} s")
    print(f"{'model':22} | " + " | ".join(f"{label:>24}" for label in labels))
    for model in MODELS:
        cells = [[] for _ in labels]
        for onset, touchdowns, lifts in rows[model]:
            for time, lag, foot in lifts:
                steps = [step for t, step, _, f in touchdowns if f == foot and t < time]
                if not steps or (onset is not None and time > onset):
                    continue
                b = int(np.searchsorted(edges, steps[-1], side="right")) - 1
                cells[b].append((lag, _followed(onset, time)))
        text = [f"{len(c)}: {np.median([x[0] for x in c]):+.3f} "
                f"{np.percentile([x[0] for x in c], 90):+.3f} "
                f"{100 * np.mean([x[1] for x in c]):.0f} %" if c else "-" for c in cells]
        print(f"{model:22} | " + " | ".join(f"{cell:>24}" for cell in text))


def early_rocking(run: Run, trial: dict, kin) -> list[tuple]:
    """Per single support of ``trial`` before its fall's onset: its start [s]; over
    its first ``ROCK_WINDOW_S`` (up to the onset): how far the stance sole turned
    (the largest change of its roll and pitch from the lift-off, as a norm [rad]:
    the true waist attitude and joints), the waist's tilt likewise [rad], the
    stance ankle's largest tracking error (its roll and pitch joints' targets less
    their positions, as a norm [rad]) and peak torque [N m]; the share of the
    window its landing compliance was not stiff (mode not 0); and whether a fall's
    onset followed the lift-off within ``FOLLOW_S``."""
    path = run.trial_file(trial["path"], "log.mcap")
    r, c = read_log(path, "/robot"), read_log(path, "/control")
    t = r.log_time_s.to_numpy()
    q, quats = np.stack(r.joint_positions.to_numpy()), np.stack(r.waist_quat.to_numpy())
    targets, torques = np.stack(r.joint_targets.to_numpy()), np.stack(r.joint_torques.to_numpy())
    mode = np.stack(r.landing_mode.to_numpy())
    state, stance, ct = c.state.to_numpy(), c.stance_side.to_numpy(), c.log_time_s.to_numpy()
    onset = trial.get("fall_onset_s") if trial.get("fell") else None
    ankles = kin.ankle_joints()[0]
    out = []
    for k in np.flatnonzero((state[1:] == WalkState.SINGLE_SUPPORT)
                            & (state[:-1] == WalkState.DOUBLE_SUPPORT)) + 1:
        foot, t0 = int(stance[k]), float(ct[k])
        t1 = t0 + ROCK_WINDOW_S if onset is None else min(t0 + ROCK_WINDOW_S, onset)
        i0, i1 = np.searchsorted(t, [t0, t1])
        if t1 <= t0 or i1 <= i0 or i1 >= len(t):
            continue
        rows = range(i0, i1 + 1)
        rotations = [quat_to_matrix(quats[i]) for i in rows]
        soles = np.array([sole_slopes(kin, q[i], R)[foot] for i, R in zip(rows, rotations,
                                                                           strict=True)])
        waist = np.array([roll_pitch(R) for R in rotations])
        joints = ankles[2 * foot:2 * foot + 2]
        error = targets[i0:i1 + 1][:, joints] - q[i0:i1 + 1][:, joints]
        out.append((t0, float(np.max(np.linalg.norm(soles - soles[0], axis=1))),
                    float(np.max(np.linalg.norm(waist - waist[0], axis=1))),
                    float(np.max(np.linalg.norm(error, axis=1))),
                    float(np.max(np.abs(torques[i0:i1 + 1][:, joints]))),
                    float(np.mean(mode[i0:i1 + 1, foot] != 0)),
                    _followed(onset, t0)))
    return out


def rocking(run: Run) -> None:
    """The ``--rocking`` table (module docstring)."""
    edges = ROCK_BINS_RAD
    labels = [f"{lo:.2f}-{hi:.2f} rad" if np.isfinite(hi) else f">= {lo:.2f} rad"
              for lo, hi in zip(edges[:-1], edges[1:], strict=True)]
    kin = _coman()
    print(f"single supports by how far the stance sole turned in their first "
          f"{ROCK_WINDOW_S:g} s: how many, a fall's onset within {FOLLOW_S:g} s, and "
          "medians of the waist's tilt [rad], the stance ankle's tracking error [rad] "
          "and peak torque [N m], the share of the window it was not stiff")
    for model in MODELS:
        rows = [row for trial in all_trials(run, model)
                for row in early_rocking(run, trial, kin)]
        print(model)
        for label, lo, hi in zip(labels, edges[:-1], edges[1:], strict=True):
            sel = [row for row in rows if lo <= row[1] < hi]
            if not sel:
                continue
            a = np.array([row[2:6] for row in sel])
            falls = sum(row[6] for row in sel)
            share = 100 * falls / len(sel)
            print(f"  {label:>14}: {len(sel):4d}, falls {falls:3d} ({share:3.0f} %);"
                  f" waist {np.median(a[:, 0]):.3f}, ankle error {np.median(a[:, 1]):.3f},"
                  f" torque {np.median(a[:, 2]):3.0f}, not stiff {100 * np.median(a[:, 3]):3.0f} %")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run", type=Path)
    parser.add_argument("--model", default="three_mass")
    parser.add_argument("--foot", choices=("left", "right", "both"))
    parser.add_argument("--direction", choices=("forward", "backward", "left", "right"))
    parser.add_argument("--index", type=int, default=0)
    parser.add_argument("--before", type=float, default=1.3, help="seconds before the onset")
    parser.add_argument("--landings", action="store_true",
                        help="the DCM at every touchdown instead (module docstring)")
    parser.add_argument("--liftoffs", action="store_true",
                        help="the DCM's lag at every lift-off instead (module docstring)")
    parser.add_argument("--ground", action="store_true",
                        help="the tiles under every touchdown instead (module docstring)")
    parser.add_argument("--rocking", action="store_true",
                        help="the stance sole early in every single support instead")
    args = parser.parse_args()
    run = Run.load(args.run)
    tables = {"landings": landings, "liftoffs": liftoffs, "ground": grounds,
              "rocking": rocking}
    for name, table in tables.items():
        if getattr(args, name):
            table(run)
            return
    fallen = [t for t in all_trials(run, args.model) if t.get("fell")
              and t.get("fall_onset_s") is not None
              and args.foot in (None, t.get("fall_foot"))
              and args.direction in (None, t.get("fall_direction"))]
    if not fallen:
        raise SystemExit(f"{args.run}: no fallen {args.model} trial with a diagnosis matches")
    trial = fallen[min(args.index, len(fallen) - 1)]
    onset = trial["fall_onset_s"]
    distance = trial.get("distance_before_fall_m", 0.0)
    print(f"{trial['path']} {trial['point']}: fell at {distance:.2f} m, "
          f"onset {onset:.2f} s, foot {trial.get('fall_foot')}, "
          f"direction {trial.get('fall_direction')} ({len(fallen)} such trials)")
    r = read_log(run.trial_file(trial["path"], "log.mcap"), "/robot")
    t = r.log_time_s.to_numpy()
    soles, com = np.stack(r.sole_positions.to_numpy()), np.stack(r.true_com.to_numpy())
    vel, q = np.stack(r.true_com_velocity.to_numpy()), np.stack(r.joint_positions.to_numpy())
    waist, tilt = np.stack(r.waist_quat.to_numpy()), r.waist_tilt_rad.to_numpy()
    zmp, cop_error = _floats(r.zmp_measured_world), _floats(r.cop_error_m)
    mode = np.stack(r.landing_mode.to_numpy())
    kin = _coman()
    print(f"{'t [s]':>6} | {'left y     z   roll pitch':>25} | {'right y    z   roll pitch':>25} | "
          f"{'COM y    vy  DCM y':>19} | {'ZMP y':>6} | {'CoP err L  R':>13} | mode | tilt")
    for i in np.flatnonzero((t > onset - args.before) & (t < onset + 0.1))[::2]:
        slope = sole_slopes(kin, q[i], quat_to_matrix(waist[i]))
        feet = [f"{soles[i, k, 1]:+.3f} {soles[i, k, 2]:.3f} {slope[k, 0]:+.2f} {slope[k, 1]:+.2f}"
                for k in (0, 1)]
        errors = " ".join(" " * 6 if np.isnan(e) else f"{e:+.3f}" for e in cop_error[i, :, 1])
        print(f"{t[i]:6.2f} | {feet[0]:>25} | {feet[1]:>25} | {com[i, 1]:+.3f} {vel[i, 1]:+.2f} "
              f"{com[i, 1] + vel[i, 1] / OMEGA:+.3f} | {zmp[i, 1]:+.3f} | {errors} | "
              f"{mode[i, 0]} {mode[i, 1]}  | {tilt[i]:.2f}")


if __name__ == "__main__":
    main()
