"""Every terrain seed set at a glance: each model's falls per metre, with its interval.

Runs terrain.toml as it is (recording off) on every seed set the README's falls per
metre table reports: Table 2's 0-9, the held-out 10-19, the dev seeds 1005-1044
and the fresh 2000-2039, 2040-2079 and 2080-2119, for the LIPM and both
three-mass models on identical tiles. It prints one row per set and model: falls
inside the square over the metres walked into it with the exact 95 % interval
(``harness/report/hazard.py``), crossings, and each three-mass model's hazard over
the LIPM's with the exact test stratified by tile size; the last row joins the
dev and fresh sets. It draws the same as a forest plot (``--figure``), with the
largest hazard at which 80 % of trials would cross the 4 m square (the paper's
claim as issue #10 states it). Trials live in the run store of
``benchmarks/terrain_variant.py`` (``--out``), so sets already run there are reused:
after terrain_variant's defaults arms only seeds 0-19 run (about three minutes on
two cores). Run from the repository root:

    python benchmarks/terrain_sets.py [--figure docs/terrain_sets.png]
"""

import argparse
import json
import math
from pathlib import Path

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from terrain_variant import ROOT, hazard_ratio, seeds

from harness.config.files import load_experiment
from harness.report.hazard import square_fall_rate
from harness.report.runs import Run
from harness.report.terrain import terrain_trials
from harness.run.runner import run_experiments

MODELS = ("lipm", "three_mass", "three_mass_prescribed")
#: (label, seeds); the last joins the dev and fresh sets.
SETS = (("Table 2 (0-9)", "0-9"), ("held out (10-19)", "10-19"),
        ("dev (1005-1044)", "1005-1044"), ("fresh (2000-2039)", "2000-2039"),
        ("fresh (2040-2079)", "2040-2079"), ("fresh (2080-2119)", "2080-2119"),
        ("dev and fresh, 480 terrains", "1005-1044+2000-2039+2040-2079+2080-2119"))
CLAIM = 0.8  # the share of trials that cross, in the paper's claim


def set_rows(trials: dict[str, list[dict]], seed_list: list[int], tiles: list[float],
             size: float) -> list[dict]:
    """One row per model on ``seed_list``'s trials: its hazard, interval and
    crossings, and (but the LIPM's) its ratio to the LIPM's with the p-value."""
    chosen = {m: [t for t in trials[m] if t["point"]["seed"] in set(seed_list)]
              for m in MODELS}
    rows = []
    for model in MODELS:
        rate = square_fall_rate(chosen[model], size)
        row = {"model": model, "rate": rate, "trials": len(chosen[model]),
               "crossed": sum(bool(t.get("succeeded")) for t in chosen[model])}
        if model != "lipm":
            row["ratio"], row["p"] = hazard_ratio(chosen["lipm"], chosen[model], tiles, size)
        rows.append(row)
    return rows


def draw(table: list[tuple[str, list[dict]]], size: float, path: Path) -> Path:
    """The forest plot: a row per set, a marker and interval per model."""
    figure = Figure(figsize=(8.0, 0.75 * len(table) + 1.6), dpi=100, layout="constrained")
    FigureCanvasAgg(figure)
    ax = figure.subplots()
    markers, offsets = ("o", "s", "^"), (-0.22, 0.0, 0.22)
    for i, (_, rows) in enumerate(table):
        for row, marker, offset in zip(rows, markers, offsets, strict=True):
            r = row["rate"]
            ax.errorbar([r.rate], [i + offset], xerr=[[r.rate - r.low], [r.high - r.rate]],
                        fmt=marker, color="black", markersize=5, capsize=2,
                        label=row["model"] if i == 0 else None)
    claim = -math.log(CLAIM) / size
    ax.axvline(claim, color="tab:red", linestyle="--",
               label=f"{100 * CLAIM:g} % cross {size:g} m (at most {claim:.3f} / m)")
    ax.set_yticks(range(len(table)), [label for label, _ in table])
    ax.invert_yaxis()
    ax.set_xlim(0.0, None)
    ax.set_xlabel("falls per metre inside the square (exact 95 % interval)")
    ax.grid(axis="x", alpha=0.3)
    ax.legend(fontsize="small", loc="upper center", bbox_to_anchor=(0.5, -0.1), ncol=2)
    path.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(path, format="png", metadata={"Software": None})
    return path


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=ROOT / "runs" / "terrain_variant")
    parser.add_argument("--figure", type=Path,
                        default=ROOT / "runs" / "terrain_variant" / "terrain_sets.png")
    args = parser.parse_args()
    path = ROOT / "experiments" / "terrain.toml"
    tiles = load_experiment(path, [])[1]["sweep"]["scenario.terrain.tile_m"]
    every = sorted({s for _, text in SETS for s in seeds(text)})
    overrides = [f'sweep={{"scenario.terrain.tile_m" = {tiles}, seed = {every}}}',
                 f"compare={json.dumps(list(MODELS))}", "recording.enabled=false"]
    exp, data = load_experiment(path, overrides)
    size = float(exp.scenario.terrain.size_m)
    run = Run.load(run_experiments([(exp, data, path.read_text())], args.out)[0])
    trials = terrain_trials(run, MODELS)
    table = [(label, set_rows(trials, seeds(text), tiles, size)) for label, text in SETS]
    print(f"terrain.toml as it is, falls per metre inside the {size:g} m square "
          f"(95 % interval), crossings; each three-mass model against the LIPM "
          f"(ratio, p stratified by tile size)")
    for label, rows in table:
        cells = []
        for row in rows:
            r = row["rate"]
            cell = (f"{row['model']} {r.rate:.2f} ({r.low:.2f}-{r.high:.2f}), "
                    f"{row['crossed']} of {row['trials']}")
            if "ratio" in row:
                cell += f", {row['ratio']:.2f} (p = {row['p']:.2g})"
            cells.append(cell)
        print(f"{label:28} | " + " | ".join(cells))
    print(f"forest plot: {draw(table, size, args.figure)}")


if __name__ == "__main__":
    main()
