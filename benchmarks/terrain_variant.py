"""Does a change of the shared robot stack move the falls per metre on the tiles?

Runs terrain.toml on development seeds (not the file's 0-9, not held_out.py's
10-19) twice, as it is and with the given overrides, for the LIPM and three_mass,
recording off, and prints for each model the falls inside the square over the
metres walked into it (the hazard of ``harness/report/hazard.py``), the crossings,
and the variant's hazard against the defaults': the ratio and the exact two-sided
test, stratified by tile size. The "tried on the dev seeds" figures of ``docs/terrain.md`` come from
it. Trials are kept under ``--out`` (the run store), so a second variant reuses the
defaults' trials. Run from the repository root (about two minutes per 20 seeds
and condition on two cores):

    python benchmarks/terrain_variant.py [--seeds 1005-1044] [--models lipm,three_mass]
        KEY=VALUE [KEY=VALUE ...]

e.g. ``plant.landing_compliance_settings.hold_s=0.16``.
"""

import argparse
import json
from pathlib import Path

from harness.config.files import load_experiment
from harness.report.hazard import square_fall_rate, stratified_rate_ratio_test
from harness.report.runs import Run
from harness.report.table2 import all_trials
from harness.run.runner import run_experiments

ROOT = Path(__file__).resolve().parents[1]
MODELS = ("lipm", "three_mass")


def seeds(text: str) -> list[int]:
    """``"1005-1044"`` or ``"1005,1007"`` -> the seeds."""
    if "-" in text:
        first, last = (int(v) for v in text.split("-"))
        return list(range(first, last + 1))
    return [int(v) for v in text.split(",")]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=seeds, default=seeds("1005-1044"))
    parser.add_argument("--models", default=",".join(MODELS),
                        help=f"comma-separated (default {','.join(MODELS)})")
    parser.add_argument("--out", type=Path, default=ROOT / "runs" / "terrain_variant")
    parser.add_argument("overrides", nargs="+", help="--set overrides of terrain.toml")
    args = parser.parse_args()
    models = args.models.split(",")
    path = ROOT / "experiments" / "terrain.toml"
    tiles = load_experiment(path, [])[1]["sweep"]["scenario.terrain.tile_m"]  # the file's
    common = [f'sweep={{"scenario.terrain.tile_m" = {tiles}, seed = {args.seeds}}}',
              f"compare={json.dumps(models)}", "recording.enabled=false"]
    size = float(load_experiment(path, common)[0].scenario.terrain.size_m)
    runs = [Run.load(d) for d in run_experiments(
        [(*load_experiment(path, common + extra), path.read_text())
         for extra in ([], args.overrides)], args.out)]
    print(f"terrain.toml, seeds {args.seeds[0]}-{args.seeds[-1]} ({len(args.seeds)}), "
          f"{' '.join(args.overrides)} against the defaults")
    print(f"{'model':21} | {'defaults: falls / m, hazard, crossed':>38} | "
          f"{'variant':>28} | ratio, p (stratified by tile size)")
    for model in models:
        base, variant = ([t for t in all_trials(run, model) if "distance_before_fall_m" in t]
                         for run in runs)
        cells = []
        for trials in (base, variant):
            r = square_fall_rate(trials, size)
            crossed = sum(bool(t.get("succeeded")) for t in trials)
            cells.append(f"{r.falls} / {r.metres:.1f} m, {r.rate:.3f}, {crossed} of {len(trials)}")
        strata = [tuple(square_fall_rate([t for t in trials
                                          if t["point"].get("scenario.terrain.tile_m") == tile],
                                         size) for trials in (base, variant))
                  for tile in tiles]
        a, b = square_fall_rate(base, size), square_fall_rate(variant, size)
        print(f"{model:21} | {cells[0]:>38} | {cells[1]:>28} | {b.rate / a.rate:.2f}, "
              f"{stratified_rate_ratio_test(strata):.2g}")


if __name__ == "__main__":
    main()
