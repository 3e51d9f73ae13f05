"""One trial of ``step_up.py``, traced: where the feet land and how the body answers.

Runs one model onto step_up.py's block (25 mm high, 1 m long), its near edge at
``--edge`` metres, with recording on, and prints per control cycle (20 ms) from
the first step until the end or the fall:

- each sole's centre x and height z [m] (ground truth, world) and its pitch
  [rad] (encoders and IMU; negative: toe up, heel down);
- the swing sole's target at the same instant (the period-end target of the
  previous cycle, moved from the plan frame into the world by the stance foot's
  offset) and how far the sole trails it [m];
- the COM's x [m] and forward velocity [m/s].

Then a summary: the largest same-instant swing lag, the peak applied joint
torque and the peak feed-forward before the block, and each
landing (the sole's x 0.1 s after the plan ends its horizontal travel, its
target, and how much of the sole lies on the block). Run from the repository
root (a few seconds), with any overrides of terrain.toml (as for ``--set``)
after the options:

    python benchmarks/step_trace.py [--model lipm] [--edge 0.35] [KEY=VALUE ...]
"""

import harness  # noqa: F401  (pins NumPy's and OpenBLAS's kernels, as tmh does, before NumPy)

# isort: split

import argparse
import glob
import sys
import tempfile
from pathlib import Path

import numpy as np
from step_up import block

from harness.config.files import load_experiment
from harness.config.schema import ConfigError
from harness.log.reader import read_log
from harness.run.runner import run_experiments
from walking.robot.description import load_description
from walking.robot.kinematics import kinematics
from walking.robot.landing_compliance import sole_slopes
from walking.robot.rotations import quat_to_matrix

ROOT = Path(__file__).resolve().parents[1]
BLOCK_M = 1.0  # the block's length (step_up.block)
SETTLE_ROWS = 5  # a landed sole's x is read 0.1 s after its travel ended (5 cycles)


def trace(log: Path, edge: float) -> None:
    """Print the trace and summary of one recorded trial (module docstring)."""
    r = read_log(log, "/robot")
    t = r.log_time_s.to_numpy()
    soles = np.stack(r.sole_positions.to_numpy())  # (n, 2, 3) world
    targets = np.stack(r.ankle_targets.to_numpy())  # (n, 2, 3) plan frame, period end
    com = np.stack(r.true_com.to_numpy())
    com_v = np.stack(r.true_com_velocity.to_numpy())
    q = np.stack(r.joint_positions.to_numpy())
    waist = np.stack(r.waist_quat.to_numpy())
    kin = kinematics(load_description(ROOT / "walking" / "robots" / "coman"))
    half = float(kin.legs[0].sole_half[0])  # half the sole's length [m]
    # row i's target is where the sole should be at row i + 1
    now, target = soles[1:], targets[:-1]
    moving = np.linalg.norm(np.diff(targets[:, :, :2], axis=0), axis=2) > 1e-4  # (n-1, 2)
    start = int(np.argmax(moving.any(axis=1)))
    print(f"{'t [s]':>6} | {'left x     z  pitch':>20} | {'right x    z  pitch':>20} | "
          f"{'swing target  lag':>17} | {'COM x    vx':>12}")
    lags, landings = [], []
    for i in range(start, len(now)):
        pitch = sole_slopes(kin, q[i + 1], quat_to_matrix(waist[i + 1]))[:, 1]
        swing = np.flatnonzero(moving[i])
        cells = [f"{now[i, k, 0]:6.3f} {now[i, k, 2]:6.3f} {pitch[k]:+6.3f}" for k in (0, 1)]
        text = " " * 17
        if len(swing) == 1:
            k, other = int(swing[0]), 1 - int(swing[0])
            offset = target[i, other] - now[i, other]  # plan frame -> world
            aim = target[i, k] - offset
            lag = aim[0] - now[i, k, 0]
            text = f"{'LR'[k]} {aim[0]:6.3f} {lag:+7.3f}"
            if now[i, k, 0] + half < edge:
                lags.append(lag)
            if i + 1 < len(moving) and not moving[i + 1, k]:  # its travel ends
                later = min(i + SETTLE_ROWS, len(now) - 1)
                landings.append((t[i + 1], "LR"[k], now[later, k, 0], aim[0]))
        print(f"{t[i + 1]:6.2f} | {cells[0]:>20} | {cells[1]:>20} | {text} | "
              f"{com[i + 1, 0]:6.3f} {com_v[i + 1, 0]:+6.3f}")
    if lags:
        print(f"largest same-instant swing lag before the block: {max(lags):.3f} m")
    on_block = [time for time, _, x, _ in landings if x + half > edge]
    before = t < on_block[0] if on_block else np.ones(len(t), dtype=bool)
    feedforward = np.abs(np.stack(r.feedforward_torques.to_numpy())[before]).max()
    applied = r.peak_torque_nm.to_numpy()
    peak = int(np.argmax(np.where(before, applied, -np.inf)))
    print(f"before the block: peak applied joint torque {applied[peak]:.0f} N m "
          f"(at {t[peak]:.2f} s), peak feed-forward "
          f"{feedforward:.0f} N m (it holds the damping kv qd about the planned joint "
          f"velocity, which the servo's own damping takes back)")
    for time, side, x, aim in landings:
        on = max(0.0, min(x + half, edge + BLOCK_M) - max(x - half, edge))
        print(f"{time:5.2f} s: {side}'s travel ends; 0.1 s later its sole is at x {x:.3f} m "
              f"(target {aim:.3f}, {aim - x:+.3f} short), {100 * on:.1f} cm of it on the block")
    events = read_log(log, "/events").message.to_numpy()
    print("end:", events[-1])


def main(argv: list[str]) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--model", default="lipm")
    parser.add_argument("--edge", type=float, default=0.35, help="the block's near edge [m]")
    parser.add_argument("overrides", nargs="*", help="--set overrides of terrain.toml")
    args = parser.parse_args(argv)
    path = ROOT / "experiments" / "terrain.toml"
    exp, data = load_experiment(path, [*block([args.edge], (args.model,), recording=True),
                                       *args.overrides])
    out = Path(tempfile.mkdtemp(prefix="tmh-step-trace-"))
    run_experiments([(exp, data, path.read_text())], out)
    log, = glob.glob(str(out / "_trials" / "*" / "log.mcap"))
    trace(Path(log), args.edge)


if __name__ == "__main__":
    try:
        main(sys.argv[1:])
    except ConfigError as error:
        sys.exit(f"error: {error}")
