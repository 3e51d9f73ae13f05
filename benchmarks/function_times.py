"""Where a trial's time goes, by function: wall time in each named function over one trial.

    python benchmarks/function_times.py EXPERIMENT.toml MODULE:QUALNAME... [--set KEY=VALUE]

e.g. ``python benchmarks/function_times.py experiments/disk.toml
harness.run.humanoid:StepSteering.update walking.planning.gait:GaitPlan.zmp_boxes``.
It runs the trial once untimed (what a process pays once: the compiled stages'
check, imports), then again with each named function wrapped in a timer, and prints
per function its calls a control cycle, its mean time a call, its time a cycle and
its share of the trial. Nested functions are each timed whole, so their shares
overlap. Plain methods and functions only (not static or class methods).
"""

import harness  # noqa: F401  (pins NumPy's and OpenBLAS's kernels, as tmh does, before NumPy)

# isort: split

import argparse
import importlib
import tempfile
import time
from pathlib import Path

import numpy as np

from harness.config.files import load_experiment
from harness.run.trial import run_trial


def _wrap(spec: str, calls: list[float]) -> None:
    """Replace ``module:Qual.name`` by a wrapper that appends each call's wall time."""
    module, _, qualname = spec.partition(":")
    owner = importlib.import_module(module)
    *path, name = qualname.split(".")
    for part in path:
        owner = getattr(owner, part)
    function = getattr(owner, name)

    def timed(*args, **kwargs):
        start = time.perf_counter()
        try:
            return function(*args, **kwargs)
        finally:
            calls.append(time.perf_counter() - start)

    setattr(owner, name, timed)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("experiment", type=Path)
    parser.add_argument("functions", nargs="+", help="module:Qual.name")
    parser.add_argument("--set", action="append", default=[], help="override KEY=VALUE")
    args = parser.parse_args()
    exp, _ = load_experiment(args.experiment, args.set)
    times: dict[str, list[float]] = {spec: [] for spec in args.functions}
    with tempfile.TemporaryDirectory() as tmp:
        run_trial(exp, Path(tmp) / "warm-up")
        for spec, calls in times.items():
            _wrap(spec, calls)
        start = time.perf_counter()
        result = run_trial(exp, Path(tmp) / "timed")
        total = time.perf_counter() - start
    cycles = max(int(round(result.metrics["duration_s"] / exp.controller.control_dt_s)), 1)
    print(f"{args.experiment}: {total:.2f} s for {cycles} cycles, "
          f"{total / cycles * 1e6:.0f} us a cycle")
    for spec, calls in times.items():
        us = np.array(calls) * 1e6
        mean = us.mean() if us.size else 0.0
        print(f"  {spec:58s} {us.size / cycles:6.3f} calls a cycle, {mean:8.1f} us a call, "
              f"{us.sum() / cycles:6.1f} us a cycle ({us.sum() / 1e6 / total * 100:4.1f} %)")


if __name__ == "__main__":
    main()
