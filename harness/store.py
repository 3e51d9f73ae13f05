"""The trial store: every trial once, under the hash of its config and the code.

``runs/_trials/<key>/`` holds ``trial.json`` (the resolved trial config),
``log.mcap``, ``metrics.json`` and ``status.json``. The key is the SHA-256 of the
trial's canonical JSON (name and description left out: they do not change the
physics) together with the code fingerprint, so re-running a sweep reuses every
finished trial and an interrupted sweep resumes where it stopped; any change to the
code or the packages gives new keys.
"""

import hashlib
import json
import shutil
import signal
import sys
import threading
from pathlib import Path

from harness.config import Experiment
from harness.provenance import code_fingerprint

STORE_DIR = "_trials"


def trial_key(trial: Experiment) -> str:
    """The trial's identity: a hex SHA-256 of its physics-relevant config and the code."""
    config = trial.model_dump(mode="json", exclude={"name", "description"})
    text = json.dumps({"trial": config, "code": code_fingerprint()}, sort_keys=True,
                      separators=(",", ":"), allow_nan=False)
    return hashlib.sha256(text.encode()).hexdigest()


def trial_directory(root: Path, trial: Experiment) -> Path:
    """Where a trial lives in the store under ``root``."""
    return Path(root) / STORE_DIR / trial_key(trial)[:24]


def write_json(path: Path, data: dict) -> None:
    """Write ``data`` as indented, key-sorted JSON."""
    path.write_text(json.dumps(data, indent=2, sort_keys=True) + "\n")


def write_status(directory: Path, status: str, error: BaseException | None = None,
                 time_s: float | None = None) -> None:
    """A trial's ``status.json``: ``running``, ``done``, ``interrupted`` or ``error``."""
    record: dict = {"status": status}
    if error is not None:
        record.update(error=f"{type(error).__name__}: {error}", time_s=time_s)
    write_json(directory / "status.json", record)


def stopped_status(error: BaseException) -> str:
    """The status a trial ends with when ``error`` stops it."""
    return "interrupted" if isinstance(error, KeyboardInterrupt | SystemExit) else "error"


def finished_metrics(directory: Path) -> dict | None:
    """The metrics of a finished trial, or None if it is absent or did not finish."""
    try:
        status = json.loads((directory / "status.json").read_text())["status"]
        if status != "done":
            return None
        return json.loads((directory / "metrics.json").read_text())
    except (OSError, ValueError, KeyError):
        return None


def _stop_on_sigterm() -> None:
    """In a worker process, turn SIGTERM into SystemExit so the trial cleans up."""
    if threading.current_thread() is not threading.main_thread():
        return  # a thread of a Dask worker: the worker process handles its signals

    def stop(signum, frame):  # noqa: ARG001
        sys.exit(128 + signum)  # SystemExit runs the trial's cleanup: status, log footer

    signal.signal(signal.SIGTERM, stop)


def execute_trial(trial_json: str, directory: str) -> dict:
    """Run one trial into ``directory`` (in a worker process) and return its metrics.

    A directory left by an unfinished attempt is cleared first.
    """
    from harness.trial import run_trial  # imported here: workers import on first use

    _stop_on_sigterm()
    trial = Experiment.model_validate_json(trial_json)
    path = Path(directory)
    if path.exists():
        shutil.rmtree(path)
    path.mkdir(parents=True)
    (path / "trial.json").write_text(trial.model_dump_json(indent=2) + "\n")
    return run_trial(trial, path).metrics
