"""Stored baseline metrics and the comparison CI runs against them.

``reports/baseline/suite.toml`` lists a small, fast subset of experiments (files and
overrides). ``tmh baseline`` runs it and stores each run's metrics as
``reports/baseline/<experiment>.json``, with the command that reproduces the run;
``tmh compare RUN_DIR --baseline reports/baseline`` checks a run against them
within ``tolerances.toml`` and exits non-zero on any regression. Stored values come
only from real runs.

Results are matched by config: each carries ``config_sha256`` (its trial's
resolved config and its searches' ranges, see ``runner.result_hash``). A baseline
result is compared with the run's result of the same hash; one whose model and
sweep point the run has, but with another config, is reported as "config differs
from the baseline's" and not compared, which is not a regression. A baseline
without hashes (written before they existed) is matched by model and sweep point,
and the comparison says so.
"""

import fnmatch
import json
import math
import shlex
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from harness.config.files import base_files, load_experiment
from harness.log.provenance import provenance
from harness.run.runner import run_experiments

#: Keys of metrics.json that are not metrics of a model's result.
_NOT_RESULTS = {"results", "paper", "models", "experiment", "trials_run", "trials_reused",
                "trials_errored", "warnings", "config_sha256"}


class UnreadableRunError(ValueError):
    """A run directory or baseline file compare cannot read; the message names it."""


@dataclass(frozen=True)
class SuiteRun:
    """One experiment of the suite: a file (as the suite names it, relative to the
    repository root, and resolved) and overrides."""

    name: str
    experiment: Path
    overrides: tuple[str, ...]

    def command(self) -> str:
        """The ``tmh run`` command that runs this entry, from the repository root."""
        return shlex.join(["tmh", "run", self.name,
                           *(word for o in self.overrides for word in ("--set", o))])


def read_suite(path: Path) -> list[SuiteRun]:
    """The runs listed in a suite file (paths relative to the repository root)."""
    data = tomllib.loads(Path(path).read_text())
    root = Path(path).resolve().parents[2]
    return [SuiteRun(run["experiment"], root / run["experiment"], tuple(run.get("set", [])))
            for run in data["run"]]


def run_suite(suite: Path, runs_root: Path, jobs: int | None = None,
              progress=lambda _: None, stop=None) -> list[Path]:
    """Run every experiment of the suite on one pool; returns their run directories
    (``progress`` and ``stop`` as in ``runner.run_experiments``)."""
    loaded = []
    for run in read_suite(suite):  # every file and override is checked before any work
        exp, data = load_experiment(run.experiment, list(run.overrides))
        text = run.experiment.read_text()
        if run.overrides:
            text += "\n# overrides: " + " ".join(run.overrides) + "\n"
        extended = {b.name: b.read_text() for b in base_files(run.experiment)}
        loaded.append((exp, data, text, extended))
    return run_experiments(loaded, runs_root, jobs=jobs, progress=progress, stop=stop)


def _read_json(path: Path) -> dict:
    try:
        data = json.loads(Path(path).read_text())
    except FileNotFoundError:
        raise UnreadableRunError(f"{path}: missing") from None
    except (OSError, UnicodeDecodeError, ValueError) as error:
        raise UnreadableRunError(f"{path}: not valid JSON ({error})") from None
    if not isinstance(data, dict) or "experiment" not in data \
            or not isinstance(data.get("results"), list):
        raise UnreadableRunError(f"{path}: not an experiment's metrics (no experiment or "
                                 "results)")
    return data


def stored_results(run_dir: Path) -> dict:
    """What a baseline keeps of a run: the experiment, its config hash and each
    result's metrics.

    Raises:
        UnreadableRunError: metrics.json is missing or not an experiment's metrics.
    """
    metrics = _read_json(Path(run_dir) / "metrics.json")
    return {"experiment": metrics["experiment"], "results": metrics["results"],
            "config_sha256": metrics.get("config_sha256")}


def write_baseline(run_dirs: list[Path], out: Path, command: str,
                   suite: list[SuiteRun]) -> list[Path]:
    """Store the runs' metrics under ``out`` (one file per experiment) with provenance
    and, per experiment, the command that reproduces its run (``suite``: the entries
    the runs came from, in order)."""
    out.mkdir(parents=True, exist_ok=True)
    record = provenance(0)  # before any file is written, so git_dirty is the tree's own
    written = []
    for run_dir, entry in zip(run_dirs, suite, strict=True):
        stored = stored_results(run_dir)
        path = out / f"{stored['experiment']}.json"
        path.write_text(json.dumps({**stored, "command": command, "run": entry.command()},
                                   indent=2, sort_keys=True) + "\n")
        written.append(path)
    (out / "provenance.json").write_text(json.dumps(record, indent=2, sort_keys=True) + "\n")
    return written


@dataclass(frozen=True)
class Check:
    """One metric compared: where, the two values, the tolerance and the verdict.

    ``compared`` is False for a row that only says why something was not compared
    (a metric the tolerances ignore, a result whose config differs); such a row is
    never a regression. ``hint`` is then the command that makes the baseline's run.
    """

    experiment: str
    model: str
    point: str
    metric: str
    baseline: Any
    value: Any
    tolerance: str
    ok: bool
    compared: bool = True
    hint: str = ""


def _rule(metric: str, tolerances: dict) -> dict:
    leaf = metric.rsplit(".", 1)[-1]  # a trial metric nested under a search
    for pattern, rule in tolerances.get("metrics", {}).items():
        if fnmatch.fnmatch(leaf, pattern):
            return rule if isinstance(rule, dict) else {"rule": rule}
    return tolerances.get("default", {"abs": 0.0, "rel": 0.0})


#: The ``metric`` of the rows that say why a baseline result was not compared.
CONFIG_DIFFERS, NOT_IN_RUN, NO_CONFIG = "(config differs)", "(not in run)", "(no config)"

#: Suffixes of a search's nested trials (the trial at its limit, its first failure).
SEARCH_TRIALS = ("_at_limit", "_first_failure")


def _entries(result: dict, other: dict | None) -> list[tuple[str, Any, Any, bool]]:
    """(metric, value, other's value, comparable) of a result, nested search trials
    flattened to ``<search>_at_limit.<metric>``. A search's trials are comparable only
    where both searches stopped at the same limit and probed the trial at the same
    value (a coarser search's first failure lies further up): otherwise they are
    other trials. So are the trial metrics at the top of a result with one search
    (its trial at the limit)."""
    out = []
    searches = [k.removesuffix("_at_limit") for k in result if k.endswith("_at_limit")]
    moved = (len(searches) == 1 and other is not None
             and other.get(searches[0]) != result.get(searches[0]))
    limit_trial = set(result.get(f"{searches[0]}_at_limit") or {}) if moved else set()
    for metric, value in result.items():
        got = None if other is None else other.get(metric)
        parent = next((metric.removesuffix(s) for s in SEARCH_TRIALS if metric.endswith(s)),
                      None)
        if parent is not None and isinstance(value, dict):
            same = (other is not None and other.get(parent) == result.get(parent)
                    and isinstance(got, dict) and got.get("value") == value.get("value"))
            for key, inner in value.items():
                theirs = got.get(key) if isinstance(got, dict) else None
                out.append((f"{metric}.{key}", inner, theirs, same))
            continue
        out.append((metric, value, got, metric not in limit_trial))
    return out


def _within(metric: str, expected: Any, value: Any, result: dict,
            tolerances: dict, exact: bool = False) -> tuple[bool, str]:
    rule = _rule(metric, tolerances)
    if rule.get("rule") == "ignore":
        return True, "ignored"
    if exact:  # bit-identical: equal as stored (JSON keeps a float's every bit)
        return expected == value, "exact"
    if isinstance(expected, bool) or not isinstance(expected, int | float) or expected is None:
        return expected == value, "exact"
    if not isinstance(value, int | float) or isinstance(value, bool):
        return False, "exact"
    if rule.get("rule") == "resolution":  # a searched value: its bracket is the tolerance
        width = max(result.get(f"{metric}_resolution") or 0.0, 1e-9)
        return abs(value - expected) <= width + 1e-9, f"+-{width:g} (search resolution)"
    tol = rule.get("abs", 0.0) + rule.get("rel", 0.0) * abs(expected)
    ok = math.isfinite(value) and abs(value - expected) <= tol
    return ok, f"+-{tol:.3g}"


def compare_run(run_dir: Path, baseline_dir: Path, subset: bool = False,
                exact: bool = False) -> list[Check]:
    """Every metric of the baseline for this run's experiment, checked.

    Baseline results are matched with the run's by config hash (see the module
    docstring). A baseline result the run lacks fails as ``missing`` when the run's
    experiment config is the baseline's; when it is another config the result is
    ``not in this run`` (not compared). With ``subset``, the run may cover only some
    of the baseline's results (a reduced run of the same experiment: fewer sweep
    points or models, coarser searches): only those it has are checked, and a run
    that has none of them fails. With ``exact``, every compared metric must equal
    the stored one (the tolerances' ``ignore`` rules, wall-clock times, still hold):
    the check that a change left the results bit-identical.

    Raises:
        UnreadableRunError: The run's metrics.json, or the baseline file, is damaged.
    """
    run = stored_results(run_dir)
    name = run["experiment"]
    path = Path(baseline_dir) / f"{name}.json"
    if not path.exists():
        return [Check(name, "-", "-", "(baseline file)", str(path), None, "exists", False)]
    expected = _read_json(path)
    tolerances = tomllib.loads((Path(baseline_dir) / "tolerances.toml").read_text())
    by_point = {(r["model"], _point(r)): r for r in run["results"]}
    by_hash = {r["config_sha256"]: r for r in run["results"] if r.get("config_sha256")}
    same = expected.get("config_sha256") is not None \
        and expected["config_sha256"] == run["config_sha256"]
    def note(base: dict, what: str, theirs: Any, why: str) -> Check:
        return Check(name, base["model"], _point(base), what, base.get("config_sha256"),
                     theirs, why, True, compared=False, hint=expected.get("run", ""))

    checks, bases = [], []
    for base in expected["results"]:
        key = (base["model"], _point(base))
        if base.get("config_sha256") is None:  # stored before configs were: by model, point
            result = by_point.get(key)
            if result is None and subset:
                continue
            if not any(c.metric == NO_CONFIG for c in checks):
                checks.insert(0, note(base, NO_CONFIG, None, "no config recorded in the "
                                      "baseline: results matched by model and sweep point"))
        else:
            result = by_hash.get(base["config_sha256"])
            if result is None:
                other = by_point.get(key)
                if other is not None:
                    checks.append(note(base, CONFIG_DIFFERS, other.get("config_sha256"),
                                       "config differs from the baseline's: not compared"))
                    continue
                if subset or not same:
                    checks.append(note(base, NOT_IN_RUN, None, "not in this run, which has "
                                       "another config: not compared"))
                    continue
        bases.append((base, result))
    if subset and not bases:
        return [*checks, Check(name, "-", "-", "(results in common)", str(path), None,
                               "subset", False)]
    for base, result in bases:
        for metric, value, got, comparable in _entries(base, result):
            if metric in ("model", "point") or metric in _NOT_RESULTS:
                continue
            if result is None:
                ok, tol = False, "missing"
            elif not comparable:
                ok, tol = True, "ignored"  # the search stopped elsewhere: another trial
            else:
                ok, tol = _within(metric, value, got, result, tolerances, exact)
            checks.append(Check(name, base["model"], _point(base), metric, value, got, tol, ok,
                                compared=tol != "ignored"))
    return checks


def _point(result: dict) -> str:
    return json.dumps(result["point"], sort_keys=True)


def format_checks(checks: list[Check], all_rows: bool = False) -> str:
    """A plain-text table of the checks: failures, each result's under a line
    naming its sweep point (the trial), and what was not compared and why (every
    row with ``all_rows``); then the counts."""
    notes = [c for c in checks if not c.compared and c.tolerance != "ignored"]
    rows = [c for c in checks if all_rows or (c.compared and not c.ok)]
    lines = [f"{'experiment':<12} {'model':<10} {'metric':<34} "
             f"{'baseline':>14} {'run':>14}  tolerance"]
    result = None
    for c in rows:
        if c in notes:
            continue
        if c.point not in ("-", "{}") and (c.experiment, c.model, c.point) != result:
            result = (c.experiment, c.model, c.point)  # which trial: its sweep point
            lines.append(f"{c.experiment:<12} {c.model:<10} at {c.point}")
        lines.append(f"{c.experiment:<12} {c.model:<10} {c.metric:<34} {_show(c.baseline):>14} "
                     f"{_show(c.value):>14}  {c.tolerance}{'' if c.ok else '  REGRESSION'}")
    for c in notes:
        lines.append(f"{c.experiment:<12} {c.model:<10} {c.point}: {c.tolerance}")
    for experiment, hint in dict.fromkeys((c.experiment, c.hint) for c in notes if c.hint):
        lines.append(f"{experiment}: the baseline's run is: {hint}")
    failed = sum(not c.ok for c in checks)
    compared = sum(c.compared for c in checks)
    skipped = sum(c.metric in (CONFIG_DIFFERS, NOT_IN_RUN) for c in notes)
    lines.append(f"{compared} metrics compared, {failed} outside tolerance"
                 + (f"; {skipped} baseline results not compared (another config)"
                    if skipped else ""))
    return "\n".join(lines)


def _show(value: Any) -> str:
    if isinstance(value, float):
        return f"{value:.6g}"
    return str(value)
