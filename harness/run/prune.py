"""Pruning the runs: old run directories, and the store's trials that no run lists.

The store (:mod:`harness.run.store`) keeps every trial ever run under a key that
includes the code's fingerprint, so each change to the code leaves the trials
before it unused, and a run directory (``runs/<experiment>/<stamp>-<models>/``)
lists the trials it used in its ``manifest.jsonl``. A sweep repeated over a day of
code changes fills a disk this way (tens of GB of Table 2 trials).

:func:`prune_plan` keeps, per experiment, the newest ``keep`` run directories and
every run directory of this code (whose trials a run may still reuse), and marks
the other run directories for removal, with every store trial that no kept run
directory lists. Store trials that are running, or that changed in the last
:data:`RECENT_S` (a run going on writes its manifest as its trials finish), are
kept. :func:`prune` removes what a plan marks.
"""

import json
import shutil
import time
from dataclasses import dataclass
from pathlib import Path

from harness.log.provenance import code_fingerprint
from harness.run.store import STORE_DIR

#: Store trials changed this recently [s] are kept (a run may be writing them).
RECENT_S = 3600.0


@dataclass(frozen=True)
class PrunePlan:
    """What :func:`prune` would remove under a runs root.

    Attributes:
        runs: Run directories to remove.
        trials: Store trial directories to remove.
        kept_runs: Run directories kept.
        kept_trials: Store trial directories kept.
        size_bytes: What removing them frees [bytes].
    """

    runs: list[Path]
    trials: list[Path]
    kept_runs: int
    kept_trials: int
    size_bytes: int


def _run_directories(root: Path) -> dict[str, list[Path]]:
    """Each experiment's run directories under ``root``, oldest first (by name: the
    names start with their UTC stamp)."""
    runs: dict[str, list[Path]] = {}
    for experiment in sorted(p for p in root.iterdir() if p.is_dir() and p.name != STORE_DIR):
        found = sorted(p for p in experiment.iterdir() if (p / "manifest.jsonl").is_file())
        if found:
            runs[experiment.name] = found
    return runs


def _of_this_code(run: Path, fingerprint: dict[str, str]) -> bool:
    """Whether a run directory's provenance has this code's fingerprint."""
    try:
        provenance = json.loads((run / "provenance.json").read_text())
    except (OSError, ValueError):
        return False
    return all(provenance.get(k) == v for k, v in fingerprint.items())


def _listed_trials(run: Path) -> set[str]:
    """The store paths (relative to the runs root) a run directory's manifest lists."""
    listed = set()
    for line in (run / "manifest.jsonl").read_text().splitlines():
        try:
            path = json.loads(line).get("path")
        except ValueError:  # a line cut short by a stopped run
            continue
        if path:
            listed.add(Path(path).as_posix())
    return listed


def _busy(trial: Path, now: float) -> bool:
    """Whether a store trial is running or changed within :data:`RECENT_S`."""
    try:
        status = json.loads((trial / "status.json").read_text()).get("status")
    except (OSError, ValueError):
        status = None
    newest = max((f.stat().st_mtime for f in trial.iterdir()), default=trial.stat().st_mtime)
    return status == "running" or now - newest < RECENT_S


def _size(path: Path) -> int:
    return sum(f.stat().st_size for f in path.rglob("*") if f.is_file())


def prune_plan(root: Path, keep: int = 1) -> PrunePlan:
    """What pruning ``root`` removes: per experiment all but the newest ``keep`` run
    directories (>= 0) that are not of this code, and the store trials that no kept
    run directory lists and that are not busy.

    Raises:
        FileNotFoundError: ``root`` is not a directory.
        ValueError: ``keep`` is negative.
    """
    root = Path(root)
    if not root.is_dir():
        raise FileNotFoundError(f"{root} is not a runs directory")
    if keep < 0:
        raise ValueError(f"keep must be 0 or more, got {keep}")
    fingerprint = code_fingerprint()
    remove, kept = [], []
    for runs in _run_directories(root).values():
        for k, run in enumerate(runs):
            newest = k >= len(runs) - keep
            (kept if newest or _of_this_code(run, fingerprint) else remove).append(run)
    listed = set().union(*map(_listed_trials, kept))
    store = root / STORE_DIR
    now = time.time()
    trials, kept_trials = [], 0
    for trial in sorted(store.iterdir()) if store.is_dir() else ():
        if f"{STORE_DIR}/{trial.name}" in listed or _busy(trial, now):
            kept_trials += 1
        else:
            trials.append(trial)
    size = sum(map(_size, remove)) + sum(map(_size, trials))
    return PrunePlan(remove, trials, len(kept), kept_trials, size)


def prune(plan: PrunePlan) -> None:
    """Remove the run directories and store trials a plan marks."""
    for path in plan.runs + plan.trials:
        shutil.rmtree(path, ignore_errors=True)
