"""The trial store: every trial once, under the hash of its config and the code.

``runs/_trials/<key>/`` holds ``trial.json`` (the resolved trial config),
``log.mcap``, ``metrics.json`` and ``status.json`` (:mod:`harness.run.status`).
The key is the SHA-256 of the trial's canonical JSON (name and description left
out: they do not change the physics) together with the code fingerprint, so
re-running a sweep reuses every finished trial and an interrupted sweep resumes
where it stopped; any change to the code or the packages gives new keys.
:func:`execute_trial` is what a worker process runs.
"""

import hashlib
import json
import os
import shutil
import signal
import sys
import threading
from pathlib import Path

from harness.config.schema import Experiment
from harness.log.provenance import code_fingerprint
from harness.run.status import record_stop
from harness.run.trial import looping, run_trial, stop_request
from walking.robot.description import description_digest

STORE_DIR = "_trials"


def config_hash(config: dict) -> str:
    """A hex SHA-256 of a config dict's canonical JSON (sorted keys, no whitespace)."""
    text = json.dumps(config, sort_keys=True, separators=(",", ":"), allow_nan=False)
    return hashlib.sha256(text.encode()).hexdigest()


def trial_key(trial: Experiment) -> str:
    """The trial's identity: a hex SHA-256 of its physics-relevant config and the code
    (and, for a robot description outside the package, that description's files)."""
    config = trial.model_dump(mode="json", exclude={"name", "description"})
    key = {"trial": config, "code": code_fingerprint()}
    if trial.robot.description is not None:
        key["robot_files"] = description_digest(trial.robot.description)
    return config_hash(key)


def trial_directory(root: Path, trial: Experiment) -> Path:
    """Where a trial lives in the store under ``root``."""
    return Path(root) / STORE_DIR / trial_key(trial)[:24]


#: Set while a worker runs a trial, and while it cleans up after SIGTERM.
_in_trial, _stopping = threading.Event(), threading.Event()


def _stop_on_sigterm() -> None:
    """In a worker process, turn SIGTERM into SystemExit so the trial cleans up.

    During a trial the first SIGTERM asks the trial loop to stop at its next
    cycle's end (:data:`harness.run.trial.stop_request`), where it raises
    SystemExit (its status and log footer get written); outside the loop (the
    setup, the metrics) it raises SystemExit at once. Later ones are ignored until
    that is done; an idle worker, with nothing to clean up, exits at once.
    """
    if threading.current_thread() is not threading.main_thread():
        return  # a thread of a Dask worker: the worker process handles its signals

    def stop(signum, frame):  # noqa: ARG001
        if not _in_trial.is_set():
            os._exit(128 + signum)
        if _stopping.is_set():
            return
        _stopping.set()
        if looping.is_set():
            stop_request.set()  # the loop stops at its next cycle's end
            return
        sys.exit(128 + signum)  # SystemExit runs the trial's cleanup: status, log footer

    signal.signal(signal.SIGTERM, stop)


def execute_trial(trial_json: str, directory: str) -> dict:
    """Run one trial into ``directory`` (in a worker process) and return its metrics.

    A directory left by an unfinished attempt is cleared first. Whatever stops the
    trial, from its first line to its last, leaves its status: ``error`` with the
    exception (which is raised on, to the runner, as the trial's outcome), or
    ``interrupted`` for SIGTERM and Ctrl-C.
    """
    _stop_on_sigterm()
    trial = Experiment.model_validate_json(trial_json)
    path = Path(directory)
    stop_request.clear()
    _in_trial.set()
    try:
        if path.exists():
            shutil.rmtree(path)
        path.mkdir(parents=True)
        (path / "trial.json").write_text(trial.model_dump_json(indent=2) + "\n")
        return run_trial(trial, path).metrics
    except BaseException as error:
        record_stop(path, error)
        raise
    finally:
        _in_trial.clear()  # the cleanup is done: the next SIGTERM ends this worker
        _stopping.clear()
