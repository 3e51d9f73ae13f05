"""The capture step of one terrain trial, step by step.

Runs one trial of terrain.toml (recording off) and prints, for every single
support, the swinging foot, the DCM's overshoot beyond the landing sole's centre
predicted to the touchdown (outward positive; the last prediction before the
swing's horizontal travel ends) and the outward shift the foot landed with
(:mod:`walking.robot.capture_step`), then how the trial ended. A fall that grows
over several steps shows as overshoots of alternating sign and growing size.
Run from the repository root (a few seconds):

    python benchmarks/capture_trace.py [--model three_mass] [--seed 1022]
        [--tile 0.25] [KEY=VALUE ...]
"""

import harness  # noqa: F401  (pins NumPy's and OpenBLAS's kernels, as tmh does, before NumPy)

# isort: split

import argparse
import sys
import tempfile
from pathlib import Path

import numpy as np

from harness.config.files import load_experiment
from harness.config.schema import ConfigError
from harness.run.trial import run_trial
from walking.robot.capture_step import CaptureStep

ROOT = Path(__file__).resolve().parents[1]


def main(argv: list[str]) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--model", default="three_mass")
    parser.add_argument("--seed", type=int, default=1022)
    parser.add_argument("--tile", type=float, default=0.25, help="tile side [m]")
    parser.add_argument("overrides", nargs="*", help="--set overrides of terrain.toml")
    args = parser.parse_args(argv)
    path = ROOT / "experiments" / "terrain.toml"
    exp, _ = load_experiment(path, [
        "sweep={}", "recording.enabled=false", f"model={args.model}", f"seed={args.seed}",
        f"scenario.terrain.tile_m={args.tile}", *args.overrides])
    steps: dict[int, tuple[int, float, float]] = {}  # step -> foot, overshoot, shift
    update = CaptureStep.update

    def traced(self, step, foot, com, stance_zmp, landing, yaw, t_left_s, travel_left_s):
        shift = update(self, step, foot, com, stance_zmp, landing, yaw, t_left_s,
                       travel_left_s)
        if travel_left_s > 0.0:
            steps[step] = (foot, self.overshoot, float(np.hypot(*shift)))
        return shift

    CaptureStep.update = traced
    try:
        metrics = run_trial(exp, Path(tempfile.mkdtemp(prefix="tmh-capture-"))).metrics
    finally:
        CaptureStep.update = update
    print(f"terrain.toml, {args.model}, seed {args.seed}, {args.tile} m tiles")
    print(" step | foot | overshoot [cm] | shift [cm]")
    for step, (foot, overshoot, shift) in sorted(steps.items()):
        print(f" {step:4d} | {'LR'[foot]:>4} | {100 * overshoot:+14.1f} | {100 * shift:10.1f}")
    if metrics["fell"]:
        print(f"fell at {metrics['distance_before_fall_m']:.2f} m into the square, onset "
              f"{metrics['fall_onset_s']:.2f} s, foot {metrics['fall_foot']}, direction "
              f"{metrics['fall_direction']}")
    else:
        print(f"did not fall; crossed: {metrics['succeeded']}")


if __name__ == "__main__":
    try:
        main(sys.argv[1:])
    except ConfigError as error:
        sys.exit(str(error))
