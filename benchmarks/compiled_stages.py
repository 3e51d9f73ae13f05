"""What the compiled stages buy: ``tmh bench humanoid --json`` with every stage on
numpy, with some compiled, and with all compiled, alternated back to back.

    python benchmarks/compiled_stages.py [--rounds 5] [--arms 0,IK,1] [--seconds 10]

Each arm is a ``TMH_COMPILED`` value (``walking.robot.compiled.STAGES``: ``0``
every stage on numpy, ``1`` all compiled, or a comma-separated list of stages;
arms are separated by ``;`` when a list has commas). Every round runs each arm once,
in a fresh process, so the host's drift, which moves the speed by up to a factor
of two within an hour, falls on every arm alike; the cycle is given in units of
its own physics (``cycle_over_physics``), steadier than the host. It prints each
run's cycle and its parts, then each arm's median and the medians' ratios to the
first arm. Needs numba (``pip install -e ".[compiled]"``) for the compiled arms;
without it they run numpy, as ``compiled_stages`` in each run says.
"""

import argparse
import json
import os
import statistics
import subprocess
import sys

PARTS = {"sensing": "sensing (encoders, IMU, F/T)", "stabilizers": "stabilizers and IK",
         "framework": "framework: state machine, plan, estimator",
         "truth": "ground truth and metrics"}


def bench(arm: str, seconds: float) -> dict:
    """One ``tmh bench humanoid --json`` under ``TMH_COMPILED=arm``."""
    env = {**os.environ, "TMH_COMPILED": arm}
    out = subprocess.run([sys.executable, "-m", "harness.cli", "bench", "humanoid", "--json",
                          "--seconds", str(seconds)], env=env, check=True,
                         capture_output=True, text=True).stdout
    return json.loads(out)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--rounds", type=int, default=5, help="runs of each arm")
    parser.add_argument("--arms", default="0;IK;1",
                        help="TMH_COMPILED values, separated by ';' (default 0;IK;1)")
    parser.add_argument("--seconds", type=float, default=10.0, help="simulated per run")
    args = parser.parse_args()
    arms = [a.strip() for a in args.arms.split(";") if a.strip()]
    cycles: dict[str, list[float]] = {arm: [] for arm in arms}
    for r in range(args.rounds):
        for arm in arms:
            result = bench(arm, args.seconds)
            parts = result["breakdown_us_per_cycle"]
            physics = parts["physics"]
            cycles[arm].append(result["cycle_over_physics"])
            compiled = sum(v == "compiled" for v in result["compiled_stages"].values())
            print(f"round {r + 1} TMH_COMPILED={arm:<22} {compiled} stages compiled: cycle "
                  f"{result['cycle_over_physics']:.2f} x physics ("
                  + ", ".join(f"{k} {parts[v] / physics:.2f}" for k, v in PARTS.items())
                  + f"), {result['realtime_factor_cpu']:.1f}x real time", flush=True)
    first = statistics.median(cycles[arms[0]])
    print("medians, in units of the physics:")
    for arm in arms:
        median = statistics.median(cycles[arm])
        print(f"  TMH_COMPILED={arm:<22} {median:.2f}  ({100 * (median / first - 1):+.1f} % "
              f"against TMH_COMPILED={arms[0]})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
