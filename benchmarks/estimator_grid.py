"""How the shared estimator settings were chosen: one grid, both models, one rule.

The Kalman filter's process noise (``estimator.jerk_std``) and whether it uses the
measured ZMP (``estimator.measure_zmp``) are shared by both models, so they are
chosen once, by the same rule for both: the setting under which the most trials of
*both* models survive (tracking and noise walks at four step lengths from walking
in place to the paper's 0.8 m, two noise seeds each), ties broken by the larger
sum of the two models' positive push limits. Walks the baseline can manage are in
the grid, so the rule sees both models. Run from the repository root:

    python benchmarks/estimator_grid.py            # prints one row per setting
"""

import itertools
import json
import sys
import tempfile
from pathlib import Path

from harness.config import load_experiment
from harness.runner import run_experiment

ROOT = Path(__file__).resolve().parents[1]
JERK_STDS = [1e-4, 1e-3, 1e-2, 1e-1, 0.5]
MEASURE_ZMP = [True, False]
MODELS = ["three_mass", "lipm"]
STEPS = [0.0, 0.05, 0.2, 0.8]


def metrics(name: str, overrides: list[str], root: Path) -> dict:
    path = ROOT / "experiments" / f"{name}.toml"
    exp, _ = load_experiment(path, overrides)
    return json.loads((run_experiment(exp, path.read_text(), root) / "metrics.json").read_text())


def main() -> None:
    root = Path(tempfile.mkdtemp(prefix="tmh-grid-"))
    print("jerk_std measure_zmp | survived (three_mass, lipm) | push +N (three_mass, lipm)")
    for jerk_std, measure_zmp in itertools.product(JERK_STDS, MEASURE_ZMP):
        base = [f"estimator.jerk_std={jerk_std}", f"estimator.measure_zmp={str(measure_zmp).lower()}"]
        survived, pushes = [], []
        for model in MODELS:
            ok = 0
            for step in STEPS:
                ok += not metrics("tracking", base + [f"model={model}", f"scenario.step_length_m={step}"], root)["fell"]
                for seed in range(2):
                    ok += not metrics("noise", base + [f"model={model}", f"scenario.step_length_m={step}",
                                                      f"seed={seed}"], root)["fell"]
            survived.append(ok)
            pushes.append(metrics("disturbance", base + [f"model={model}"], root).get("max_force_positive_n"))
        print(f"{jerk_std:8g} {measure_zmp!s:11} | {survived} of {3 * len(STEPS)} each | {pushes}",
              flush=True)


if __name__ == "__main__":
    sys.exit(main())
