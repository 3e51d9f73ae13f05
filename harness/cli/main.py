"""The ``tmh`` command line: a thin Typer layer over the harness functions.

Exit codes: 0 success; 1 a regression (``compare``), a damaged log (``inspect``) or
a damaged run or trial in a report (``report``, after writing the rest); 2 an
invalid input (file, override, option), before any work; 101-125 ``run`` finished
but that many trials, less 100, errored (125: 25 or more); 130 stopped by Ctrl-C,
143 by SIGTERM (finished trials are kept, the stopped ones say ``interrupted``).
"""

import io
import json
import os
import sys
from pathlib import Path
from typing import Annotated

import typer

from harness.config.files import base_files, load_experiment
from harness.config.schema import ConfigError, Experiment
from walking.robot.compiled import switched_on

app = typer.Typer(add_completion=False, no_args_is_help=True,
                  help="Three-mass-model walking (Kasaei et al. 2021) against a LIPM baseline.")

@app.callback()
def _environment() -> None:
    """Refuse a ``TMH_COMPILED`` that names no stage before any work."""
    try:
        switched_on("IK")
    except ValueError as error:
        _fail(str(error))


#: ``tmh run``'s exit code is this plus the number of trials that errored ...
ERRORED_EXIT_BASE = 100
#: ... up to this many.
ERRORED_EXIT_MAX = 25
#: What every run directory holds from its start (``harness.run.runner``).
RUN_FILES = ("manifest.jsonl", "experiment.toml", "resolved.json")


def _fail(message: str, code: int = 2) -> None:
    typer.echo(message, err=True)
    raise typer.Exit(code)


def _check_directory(path: Path, option: str) -> None:
    """Exit 2 unless ``path`` is a directory or can become one."""
    if path.exists() and not path.is_dir():
        _fail(f"{option} {path}: is a file, not a directory")
    parent = next((p for p in (path, *path.parents) if p.exists()), Path("."))
    if not os.access(parent, os.W_OK):
        _fail(f"{option} {path}: {parent} is not writable")


def _load_all(paths: list[Path], overrides: list[str]) -> list[tuple[Path, Experiment, dict]]:
    """Every file loaded and checked before any work; exit 2 listing every bad one."""
    loaded, errors = [], []
    for path in paths:
        try:
            loaded.append((path, *load_experiment(path, overrides)))
        except ConfigError as error:
            errors.append(str(error))
    if errors:
        _fail("\n".join(errors))
    return loaded


@app.command()
def run(
    experiments: Annotated[list[Path], typer.Argument(help="Experiment TOML files.")],
    out: Annotated[Path, typer.Option(help="Root directory of the runs.")] = Path("runs"),
    set_: Annotated[list[str], typer.Option(
        "--set", help="Override a key, e.g. --set model=lipm or --set gait.single_support_s=0.8."
    )] = [],  # noqa: B006  (typer reads the default, never mutates it)
    jobs: Annotated[int | None, typer.Option(
        min=1, help="Trials at once (default: one per core).")] = None,
    executor: Annotated[str, typer.Option(help="local (process pool) or dask.")] = "local",
    address: Annotated[str | None, typer.Option(help="Dask scheduler address.")] = None,
    force: Annotated[bool, typer.Option(help="Re-run trials the store has finished.")] = False,
    video: Annotated[Path | None, typer.Option(
        help="Also render the first trial (humanoid) offscreen to this MP4, from its log.")
    ] = None,
) -> None:
    """Run experiments; the last lines printed are their run directories, one per file.

    On a terminal a progress bar runs meanwhile and a summary table of each run
    comes before the directories. Exit 101-125 when trials errored (see above).
    """
    from harness.cli.terminal import print_summaries, progress_display
    from harness.run.executor import StopRequested, stop_on_signals
    from harness.run.runner import run_experiments

    if executor not in ("local", "dask"):
        _fail(f"--executor {executor!r}: allowed: local, dask")
    _check_directory(out, "--out")
    if video is not None:
        os.environ.setdefault("MUJOCO_GL", "egl")  # before validation first imports mujoco
    loaded = _load_all(experiments, set_)
    if video is not None:
        _check_video(loaded[0][1], video)
    suffix = f"\n# overrides: {' '.join(set_)}\n" if set_ else ""
    try:
        with stop_on_signals() as stop, progress_display() as progress:
            directories = run_experiments(  # every file's trials share one pool
                [(exp, data, path.read_text() + suffix,
                  {b.name: b.read_text() for b in base_files(path)}) for path, exp, data in loaded],
                out,
                jobs=jobs, executor=executor, address=address, force=force, progress=progress,
                stop=stop)
    except StopRequested as stopped:
        _fail(f"{stopped}: finished trials are kept in the store, the stopped ones say "
              "interrupted in their status.json; run the same command again to resume",
              128 + stopped.signum)
    print_summaries(directories)
    if video is not None:
        _render_first_trial(directories[0], out, video)
    for directory in directories:
        typer.echo(str(directory))
    errored = sum(json.loads((d / "metrics.json").read_text())["trials_errored"]
                  for d in directories)
    if errored:
        typer.echo(f"{errored} trial(s) errored: their messages are in the runs' metrics.json "
                   "and in runs/_trials/<key>/status.json", err=True)
        raise typer.Exit(ERRORED_EXIT_BASE + min(errored, ERRORED_EXIT_MAX))


def _check_video(exp: Experiment, video: Path) -> None:
    """Exit 2 before any work if ``--video`` cannot be made for this experiment."""
    if exp.plant.kind != "humanoid":
        _fail(f"--video {video}: it films the humanoid; {exp.name} runs on the model plant")
    if not exp.recording.enabled:
        _fail(f"--video {video}: it is rendered from the first trial's log, and "
              f"{exp.name} has recording.enabled = false")
    try:
        import imageio_ffmpeg  # noqa: F401
    except ImportError:
        _fail(f'--video {video}: needs the video extra: pip install -e ".[video]"')


def _render_first_trial(directory: Path, root: Path, video: Path) -> None:
    """``tmh run --video``: the run's first trial (its first job's first), replayed
    from its log and filmed offscreen; the trial is not simulated again."""
    from harness.cli.humanoid import render_video

    entries = [json.loads(line) for line in
               (directory / "manifest.jsonl").read_text().splitlines() if line]
    first = min((e for e in entries if e["status"] == "done"), key=lambda e: e["job"],
                default=None)
    if first is None:
        typer.echo(f"--video {video}: not written, no trial of {directory} finished", err=True)
        return
    render_video(root / first["path"] / "log.mcap", video)
    typer.echo(f"wrote {video} ({first['path']})", err=True)


@app.command()
def inspect(log: Annotated[Path, typer.Argument(
        help="A trial's log.mcap, or its trial directory.")]) -> None:
    """A log's channels, message counts, time span, metadata and trial status.

    Exit 1 if the log is truncated, corrupt, empty or not MCAP."""
    from harness.log.reader import DamagedLogError, format_inspection, inspect_log
    from harness.run.status import trial_status

    if log.is_dir():
        log = log / "log.mcap"
    if not log.exists():
        _fail(f"{log}: no such file")
    try:
        info = inspect_log(log)
    except DamagedLogError as error:
        _fail(f"DAMAGED: {error}", 1)
    typer.echo(format_inspection(info))
    status = trial_status(log.parent)
    if status is not None:
        why = f" ({status['error']})" if status.get("error") else ""
        typer.echo(f"trial:       {status['status']}{why}")
    if info["problem"] is not None:
        _fail(f"DAMAGED: {log}: {info['problem']}", 1)


@app.command()
def baseline(
    suite: Annotated[Path, typer.Option(help="Suite of experiments to run.")] = Path(
        "reports/baseline/suite.toml"),
    out: Annotated[Path, typer.Option(help="Where the baseline metrics go.")] = Path(
        "reports/baseline"),
    runs: Annotated[Path, typer.Option(help="Root directory of the runs.")] = Path("runs"),
    jobs: Annotated[int | None, typer.Option(min=1, help="Trials at once.")] = None,
) -> None:
    """Run the baseline suite and store its metrics (the only way baselines are made)."""
    from harness.cli.terminal import progress_display
    from harness.report.baseline import run_suite, write_baseline
    from harness.run.executor import StopRequested, stop_on_signals

    _check_directory(out, "--out")
    _check_directory(runs, "--runs")
    try:
        with stop_on_signals() as stop, progress_display() as progress:
            directories = run_suite(suite, runs, jobs, progress=progress, stop=stop)
    except ConfigError as error:
        _fail(str(error))
    except StopRequested as stopped:
        _fail(f"{stopped}: no baseline written", 128 + stopped.signum)
    errored = [d for d in directories
               if json.loads((d / "metrics.json").read_text())["trials_errored"]]
    if errored:
        _fail("trials errored in " + ", ".join(map(str, errored)) + ": no baseline written", 1)
    from harness.report.baseline import read_suite

    command = " ".join(["tmh", *sys.argv[1:]])
    for path in write_baseline(directories, out, command, read_suite(suite)):
        typer.echo(str(path))


@app.command()
def prune(
    runs: Annotated[Path, typer.Option(help="Root directory of the runs.")] = Path("runs"),
    keep: Annotated[int, typer.Option(
        min=0, help="Run directories kept per experiment, newest first.")] = 1,
    yes: Annotated[bool, typer.Option(help="Remove them (without: only say what).")] = False,
) -> None:
    """Remove old run directories and the store trials no kept run lists (a code
    change leaves every earlier trial unused); without --yes only say what would go.

    Kept: per experiment the newest --keep run directories and every run of this
    code, the trials they list, and trials running or changed in the last hour."""
    from harness.run.prune import prune as remove
    from harness.run.prune import prune_plan

    if not runs.is_dir():
        _fail(f"--runs {runs}: not a directory")
    plan = prune_plan(runs, keep)
    gigabytes = plan.size_bytes / 1e9
    summary = (f"{len(plan.runs)} run directories and {len(plan.trials)} store trials "
               f"({gigabytes:.2f} GB); keeping {plan.kept_runs} run directories and "
               f"{plan.kept_trials} store trials")
    if not yes:
        for path in plan.runs:
            typer.echo(f"would remove {path}")
        typer.echo(f"would remove {summary}; run with --yes to remove them")
        return
    remove(plan)
    typer.echo(f"removed {summary}")


@app.command()
def compare(
    run_dirs: Annotated[list[Path], typer.Argument(help="Run directories to check.")],
    baseline: Annotated[Path, typer.Option(help="Stored baseline.")] = Path("reports/baseline"),
    all_rows: Annotated[bool, typer.Option("--all", help="Show every metric.")] = False,
    subset: Annotated[bool, typer.Option(
        help="The runs are reduced versions: check only the results they share.")] = False,
    exact: Annotated[bool, typer.Option(
        help="Bit-identical: every compared metric equal to the stored one, no "
             "tolerance (wall-clock times still ignored).")] = False,
) -> None:
    """Compare runs with the stored baseline, result by result of the same config.

    A result whose config differs from the baseline's is listed, not compared, and
    is no regression. Exit 1 on any regression, 2 if a run or baseline file cannot
    be read (the others are still compared).
    """
    from harness.report.baseline import UnreadableRunError, compare_run, format_checks

    if not (baseline / "tolerances.toml").is_file():
        _fail(f"--baseline {baseline}: no tolerances.toml there: not a baseline directory")
    checks, unreadable = [], []
    for run_dir in run_dirs:
        if not run_dir.is_dir():
            unreadable.append(f"{run_dir}: no such run directory")
            continue
        try:
            checks += compare_run(run_dir, baseline, subset, exact)
        except UnreadableRunError as error:
            unreadable.append(str(error))
    typer.echo(format_checks(checks, all_rows))
    for message in unreadable:
        typer.echo(f"UNREADABLE: {message}", err=True)
    if unreadable:
        raise typer.Exit(2)
    if not all(c.ok for c in checks):
        raise typer.Exit(1)


@app.command()
def report(
    run_dirs: Annotated[list[Path] | None, typer.Argument(
        help="Run directories (default: the latest run of every experiment).")] = None,
    runs: Annotated[Path, typer.Option(help="Root directory of the runs.")] = Path("runs"),
    out: Annotated[Path | None, typer.Option(
        help="Write the reports to OUT/<experiment>/ and OUT/table2/ instead of into "
             "each run's report/ directory.")] = None,
    update_reports: Annotated[bool, typer.Option(
        "--update-reports", help="Rewrite the committed reports/<experiment>/ and, if "
        "every Table 2 experiment has a complete run, reports/table2/.")] = False,
) -> None:
    """Write each run's report.md and report.html with figures, and Table 2.

    By default each run's report goes into the run's own report/ directory and the
    Table 2 report, from complete runs only, into RUNS/_table2/; the committed
    reports/ change only with --update-reports. Damaged files are listed in the
    reports and left out; exit 1 if there were any.
    """
    from harness.report.write import write_reports

    if out is not None and update_reports:
        _fail("--out and --update-reports: give one (--update-reports writes reports/)")
    for directory in run_dirs or []:
        if not directory.is_dir():
            _fail(f"{directory}: no such run directory")
        if not any((directory / name).exists() for name in RUN_FILES):
            _fail(f"{directory}: not a run directory (it has none of {', '.join(RUN_FILES)}); "
                  "tmh run prints the directories it writes, e.g. runs/disk/<stamp>-<models>")
    if run_dirs is None and not runs.is_dir():
        _fail(f"{runs}: no runs yet; run an experiment first (tmh run experiments/tracking.toml)")
    root = Path("reports") if update_reports else out
    _check_directory(root or runs, "--out")
    table2 = (root / "table2") if root is not None else runs / "_table2"
    needs = "every run" if update_reports else ("nothing" if out is not None else "a run")
    done = write_reports(run_dirs or None, runs, root, table2, table2_needs=needs)
    for note in done.notes:
        typer.echo(note, err=True)
    for path in done.written:
        typer.echo(str(path))
    for file, problem in done.damaged.items():
        typer.echo(f"DAMAGED: {file}: {problem} (left out of the report)", err=True)
    if done.damaged:
        raise typer.Exit(1)


@app.command()
def validate(files: Annotated[list[Path], typer.Argument(help="Experiment TOML files.")]) -> None:
    """Check experiment files; exit 2 if any is invalid.

    A base file (one whose name starts with an underscore, which others extend) is
    checked through the files that extend it."""
    bad = 0
    for path in files:
        if path.name.startswith("_"):
            typer.echo(f"{path}: a base file, checked with the experiments that extend it")
            continue
        try:
            load_experiment(path)
            typer.echo(f"{path}: ok")
        except ConfigError as error:
            typer.echo(str(error), err=True)
            bad += 1
    if bad:
        raise typer.Exit(2)


@app.command()
def schema() -> None:
    """Print the JSON schema of an experiment file (for editor completion)."""
    from harness.config.files import EXTENDS

    schema = Experiment.model_json_schema()
    schema["properties"] = {EXTENDS: {
        "type": "string", "title": "Extends",
        "description": "A base TOML file next to this one whose settings this file's "
                       "override (tables merge key by key; other values replace)."},
        **schema["properties"]}
    typer.echo(json.dumps(schema, indent=2))


@app.command()
def bench(
    what: Annotated[str, typer.Argument(
        help="mpc (QP cost per cycle), recording (its share of a trial) or humanoid "
             "(real-time factors and where a cycle's time goes).")] = "mpc",
    experiment: Annotated[Path | None, typer.Option(
        help="Walk to run (default: tracking for mpc and recording, walk_forward for "
             "humanoid).")] = None,
    solvers: Annotated[list[str], typer.Option("--solver", help="Solvers (default: all).")] = [],  # noqa: B006
    set_: Annotated[list[str], typer.Option("--set", help="Override KEY=VALUE.")] = [],  # noqa: B006
    as_json: Annotated[bool, typer.Option("--json", help="Print the result as JSON.")] = False,
    seconds: Annotated[float, typer.Option(
        min=0.5, help="humanoid: about how long a walk to time, in simulated seconds.")] = 10.0,
    repeats: Annotated[int, typer.Option(
        min=1, help="recording: pairs of trials (off, on) to time.")] = 5,
) -> None:
    """Benchmarks; they print ratios and per-cycle costs (tests never assert timings)."""
    from harness.run.bench import bench_humanoid, bench_mpc, bench_recording

    if what not in ("mpc", "recording", "humanoid"):
        _fail(f"unknown benchmark {what!r}; available: mpc, recording, humanoid")
    if experiment is None:
        experiment = Path("experiments/walk_forward.toml" if what == "humanoid"
                          else "experiments/tracking.toml")
    try:
        exp, _ = load_experiment(experiment, set_)
    except ConfigError as error:
        _fail(str(error))
    out = io.StringIO() if as_json else sys.stdout  # --json: the JSON alone
    if what == "mpc":
        result = bench_mpc(exp, solvers or None, out=out)
    elif what == "recording":
        result = bench_recording(exp, out=out, repeats=repeats)
    else:
        try:
            result = bench_humanoid(exp, out=out, seconds=seconds)
        except ValueError as error:
            _fail(str(error))
    if as_json:
        typer.echo(json.dumps(result, indent=2, default=str))


def _register_humanoid_commands() -> None:
    from harness.cli.humanoid import robot, view

    app.command(help="The summary of the robot an experiment builds (default: COMAN) as JSON; "
                     "--xml writes the MJCF, --png renders it.")(robot)
    app.command(help="Open MuJoCo's viewer on an experiment (needs a display).")(view)


_register_humanoid_commands()

if __name__ == "__main__":
    app()
