"""Are two runs of the same experiments bit for bit the same, timings aside?

The speed work's rule is that a change to how fast the cycle runs leaves every
trial's metrics bit for bit where the physics did not change. ``tmh compare
--exact`` checks a run against the stored baseline's metrics; this compares two
runs' whole ``metrics.json`` (every number of every aggregate and search,
flattened), leaving out what measures time (wall time, real-time factors, solve
times) and provenance, and says how many were compared and which differ. Run from
the repository root, with the run directories' stamps (the part of their names
before the models):

    python benchmarks/same_metrics.py 20261225T074059 20261225T085636 \
        [--experiments disk,omni,push,push_phases,terrain] [--runs runs]

Exit 0 when every metric is equal (NaN equals NaN), 1 otherwise.
"""

import argparse
import json
import math
import sys
from pathlib import Path

#: Keys (any part of their dotted path) that measure time or name the code, not the trial.
TIMING = ("wall", "realtime", "solve_ms", "provenance", "code", "config_sha", "git")
#: Counters of how a run was made (trials run or reused), not of what it found.
COUNTERS = ("trials_run", "trials_reused")
TABLE2 = "disk,omni,push,push_phases,terrain"


def flat(node, prefix: str = ""):
    """(dotted path, leaf value) of every leaf of a JSON tree."""
    if isinstance(node, dict):
        for key, value in node.items():
            yield from flat(value, f"{prefix}.{key}")
    elif isinstance(node, list):
        for i, value in enumerate(node):
            yield from flat(value, f"{prefix}[{i}]")
    else:
        yield prefix, node


def same(a, b) -> bool:
    """Equal, NaN equal to NaN."""
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    return a == b


def metrics_of(runs: Path, experiment: str, stamp: str) -> dict:
    found = sorted((runs / experiment).glob(f"{stamp}*/metrics.json"))
    if not found:
        raise SystemExit(f"no run {runs / experiment}/{stamp}* with a metrics.json")
    return dict(flat(json.loads(found[0].read_text())))


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("old", help="stamp of the first runs, e.g. 20261225T074059")
    parser.add_argument("new", help="stamp of the second runs")
    parser.add_argument("--experiments", default=TABLE2, help="comma-separated experiment names")
    parser.add_argument("--runs", type=Path, default=Path("runs"), help="the runs' root")
    args = parser.parse_args()
    compared, differ = 0, []
    for experiment in args.experiments.split(","):
        old = metrics_of(args.runs, experiment, args.old)
        new = metrics_of(args.runs, experiment, args.new)
        for key in sorted(old.keys() ^ new.keys()):
            if not any(part in key.lower() for part in TIMING + COUNTERS):
                differ.append((experiment, key, old.get(key, "(absent)"), new.get(key, "(absent)")))
        for key in sorted(old.keys() & new.keys()):
            if any(part in key.lower() for part in TIMING + COUNTERS):
                continue
            compared += 1
            if not same(old[key], new[key]):
                differ.append((experiment, key, old[key], new[key]))
    for experiment, key, a, b in differ[:20]:
        print(f"{experiment}{key}: {a!r} -> {b!r}")
    if len(differ) > 20:
        print(f"... and {len(differ) - 20} more")
    print(f"{compared} metrics compared, {len(differ)} differ")
    return 0 if not differ else 1


if __name__ == "__main__":
    sys.exit(main())
