"""One blind 25 mm step, where the tiles' falls begin: a step up at 20 edge positions.

The tiles of terrain.toml meet the feet with height differences up to 25 mm in
every direction; this isolates one of them. COMAN walks terrain.toml's gait (0.1 m
steps, the rough-ground swing) onto a flat block 25 mm high and 1 m long, whose
near edge lies 0.25 to 0.44 m ahead in 1 cm steps, so each trial's feet meet the
edge at another place; it walks off the far edge too (a step down). Everything
else is terrain.toml's, for the LIPM and three_mass; recording off. Each model
prints one character per edge position, nearest first:

    .  walked up, along and down (success)
    u  fell at the step up (less than 0.2 m onto the block)
    m  fell on the block
    d  fell at or after the step down

Run from the repository root (about half a minute on two cores), with any
``--set`` overrides of terrain.toml after it (e.g. ``gait.single_support_s=0.32``):

    python benchmarks/step_up.py [KEY=VALUE ...]
"""

import json
import sys
import tempfile
from pathlib import Path

from harness.config.files import load_experiment
from harness.config.schema import ConfigError
from harness.run.runner import run_experiments

ROOT = Path(__file__).resolve().parents[1]
MODELS = ("lipm", "three_mass")
EDGES = [round(0.25 + 0.01 * i, 2) for i in range(20)]


def block(edges: list[float], models: tuple[str, ...], recording: bool = False) -> list[str]:
    """terrain.toml's overrides for the 1 m block 25 mm high, its near edge at each
    of ``edges`` [m], walked by ``models``."""
    return ["scenario.n_steps=22", "scenario.terrain.size_m=1.0",
            "scenario.terrain.min_height_m=0.025", "scenario.terrain.max_height_m=0.025",
            "scenario.terrain.ground_height_m=0.0",
            f"recording.enabled={str(recording).lower()}",
            f"compare={json.dumps(list(models))}",
            f'sweep={{"scenario.terrain.start_x_m" = {edges}}}']


def outcome(result: dict, block_m: float) -> str:
    """One trial's character (see the module docstring)."""
    if result["succeeded"]:
        return "."
    distance = result["distance_before_fall_m"]
    return "u" if distance < 0.2 else "d" if distance >= block_m - 1e-9 else "m"


def main(overrides: list[str]) -> None:
    path = ROOT / "experiments" / "terrain.toml"
    exp, data = load_experiment(path, [*block(EDGES, MODELS), *overrides])
    loaded = [(exp, data, path.read_text())]
    directory, = run_experiments(loaded, Path(tempfile.mkdtemp(prefix="tmh-step-up-")))
    results = json.loads((directory / "metrics.json").read_text())["results"]
    length = exp.scenario.terrain.size_m
    print(f"a 25 mm step up, edge at {EDGES[0]}-{EDGES[-1]} m"
          + (f" ({' '.join(overrides)})" if overrides else ""))
    for model in MODELS:
        rows = sorted((r for r in results if r["model"] == model),
                      key=lambda r: r["point"]["scenario.terrain.start_x_m"])
        print(f"  {model:12} {''.join(outcome(r, length) for r in rows)}  "
              f"{sum(r['succeeded'] for r in rows)} of {len(rows)}")


if __name__ == "__main__":
    try:
        main(sys.argv[1:])
    except ConfigError as error:
        sys.exit(f"error: {error}")
