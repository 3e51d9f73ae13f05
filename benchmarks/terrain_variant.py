"""Does a change of the shared robot stack move the falls per metre on the tiles?

Runs terrain.toml on development seeds (not the file's 0-9, not held_out.py's
10-19) twice, as it is and with the given overrides, for the LIPM and three_mass,
recording off, and prints for each model the falls inside the square over the
metres walked into it (the hazard of ``harness/report/hazard.py``), the crossings,
and the variant's hazard against the defaults': the ratio and the exact two-sided
test, stratified by tile size; then, in each arm, every other model's hazard
against the first model's (the same test on the same trials); and it draws both
arms' trials as the share still walking against the distance into the square
(the report's survival figure) under ``--out``. The "tried on the
dev seeds" figures of ``docs/terrain.md`` come from it. Trials are kept under
``--out`` (the run store), so a second variant reuses the defaults' trials. Run
from the repository root (about two minutes per 20 seeds and condition on two
cores):

    python benchmarks/terrain_variant.py [--seeds 1005-1044] [--models lipm,three_mass]
        KEY=VALUE [KEY=VALUE ...]

``--seeds`` joins sets with ``+`` (``1005-1044+2000-2039``); trials already in the
store are reused, so pooling sets that were run one by one costs nothing.

e.g. ``plant.landing_compliance_settings.hold_s=0.16``.
"""

import argparse
import json
import re
from pathlib import Path

from harness.config.files import load_experiment
from harness.report.hazard import square_fall_rate, stratified_rate_ratio_test
from harness.report.plots import plot_survival
from harness.report.runs import Run
from harness.report.terrain import curves_of, terrain_trials
from harness.run.runner import run_experiments

ROOT = Path(__file__).resolve().parents[1]
MODELS = ("lipm", "three_mass")


def seeds(text: str) -> list[int]:
    """``"1005-1044"``, ``"1005,1007"`` or several joined by ``+``
    (``"1005-1044+2000-2039"``) -> the seeds."""
    if "+" in text:
        return [seed for part in text.split("+") for seed in seeds(part)]
    if "-" in text:
        first, last = (int(v) for v in text.split("-"))
        return list(range(first, last + 1))
    return [int(v) for v in text.split(",")]


def hazard_ratio(a: list[dict], b: list[dict], tiles: list[float], size: float
                 ) -> tuple[float, float]:
    """Trials ``b``'s hazard in a square ``size`` long over trials ``a``'s, and the
    exact test of the two, stratified by tile size."""
    strata = [tuple(square_fall_rate([t for t in arm
                                      if t["point"].get("scenario.terrain.tile_m") == tile],
                                     size) for arm in (a, b))
              for tile in tiles]
    ra, rb = square_fall_rate(a, size), square_fall_rate(b, size)
    return rb.rate / ra.rate, stratified_rate_ratio_test(strata)


def compare(seed_list: list[int], models: list[str], out: Path, overrides: list[str]
            ) -> None:
    """Run terrain.toml on ``seed_list`` as it is and with ``overrides`` (under
    ``out``, the run store) and print the comparison (the module docstring)."""
    path = ROOT / "experiments" / "terrain.toml"
    tiles = load_experiment(path, [])[1]["sweep"]["scenario.terrain.tile_m"]  # the file's
    common = [f'sweep={{"scenario.terrain.tile_m" = {tiles}, seed = {seed_list}}}',
              f"compare={json.dumps(models)}", "recording.enabled=false"]
    size = float(load_experiment(path, common)[0].scenario.terrain.size_m)
    runs = [Run.load(d) for d in run_experiments(
        [(*load_experiment(path, common + extra), path.read_text())
         for extra in ([], overrides)], out)]
    trials = [terrain_trials(run, models) for run in runs]

    def ratio(a: list[dict], b: list[dict]) -> str:
        return "{:.2f}, {:.2g}".format(*hazard_ratio(a, b, tiles, size))

    print(f"terrain.toml, seeds {seed_list[0]}-{seed_list[-1]} ({len(seed_list)}), "
          f"{' '.join(overrides)} against the defaults")
    print(f"{'model':21} | {'defaults: falls / m, hazard, crossed':>38} | "
          f"{'variant':>28} | ratio, p (stratified by tile size)")
    for model in models:
        cells = []
        for arm in trials:
            r = square_fall_rate(arm[model], size)
            crossed = sum(bool(t.get("succeeded")) for t in arm[model])
            cells.append(f"{r.falls} / {r.metres:.1f} m, {r.rate:.3f}, {crossed} of "
                         f"{len(arm[model])}")
        print(f"{model:21} | {cells[0]:>38} | {cells[1]:>28} | "
              f"{ratio(trials[0][model], trials[1][model])}")
    for model in models[1:]:  # the models against the first, within each arm
        print(f"{model + ' / ' + models[0]:36} (ratio, p): defaults "
              f"{ratio(trials[0][models[0]], trials[0][model])}, variant "
              f"{ratio(trials[1][models[0]], trials[1][model])}")
    curves = curves_of({f"{model}{label}": arm[model] for model in models
                        for label, arm in (("", trials[0]), (", variant", trials[1]))}, size)
    slug = re.sub(r"[^A-Za-z0-9.=]+", "_", "_".join(overrides)).strip("_")[:120]
    figure = plot_survival(curves, size, out / f"survival_{slug}_seeds_{seed_list[0]}-"
                                             f"{seed_list[-1]}.png")
    print(f"share still walking against the distance, both arms: {figure}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=seeds, default=seeds("1005-1044"))
    parser.add_argument("--models", default=",".join(MODELS),
                        help=f"comma-separated (default {','.join(MODELS)})")
    parser.add_argument("--out", type=Path, default=ROOT / "runs" / "terrain_variant")
    parser.add_argument("overrides", nargs="+", help="--set overrides of terrain.toml")
    args = parser.parse_args()
    compare(args.seeds, args.models.split(","), args.out, args.overrides)


if __name__ == "__main__":
    main()
