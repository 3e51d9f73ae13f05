"""The ``tmh`` command line: a thin Typer layer over the harness functions."""

import json
import sys
from pathlib import Path
from typing import Annotated

import typer

from harness.config import ConfigError, Experiment, load_experiment

app = typer.Typer(add_completion=False, no_args_is_help=True,
                  help="Three-mass-model walking (Kasaei et al. 2021) against a LIPM baseline.")


def _fail(message: str, code: int = 2) -> None:
    typer.echo(message, err=True)
    raise typer.Exit(code)


@app.command()
def run(
    experiment: Annotated[Path, typer.Argument(help="Experiment TOML file.")],
    out: Annotated[Path, typer.Option(help="Root directory of the runs.")] = Path("runs"),
    set_: Annotated[list[str], typer.Option(
        "--set", help="Override a key, e.g. --set model=lipm or --set gait.single_support_s=0.8."
    )] = [],  # noqa: B006  (typer reads the default, never mutates it)
) -> None:
    """Run an experiment; the last line printed is the run directory."""
    from harness.runner import run_experiment

    try:
        exp, _ = load_experiment(experiment, set_)
    except ConfigError as error:
        _fail(str(error))
    toml_text = experiment.read_text()
    if set_:
        toml_text += "\n# overrides: " + " ".join(set_) + "\n"
    try:
        directory = run_experiment(exp, toml_text, out,
                                   progress=lambda text: typer.echo(text, err=True))
    except KeyboardInterrupt:
        _fail("interrupted: partial trials keep their log.mcap and status.json", 130)
    metrics = json.loads((directory / "metrics.json").read_text())
    typer.echo(json.dumps(metrics, indent=2))
    typer.echo(str(directory))


@app.command()
def validate(files: Annotated[list[Path], typer.Argument(help="Experiment TOML files.")]) -> None:
    """Check experiment files; exit 2 if any is invalid."""
    bad = 0
    for path in files:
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
    typer.echo(json.dumps(Experiment.model_json_schema(), indent=2))


@app.command()
def bench(
    what: Annotated[str, typer.Argument(help="What to measure: mpc.")] = "mpc",
    experiment: Annotated[Path, typer.Option(help="Walk to replay.")] = Path("experiments/tracking.toml"),
    solvers: Annotated[list[str], typer.Option("--solver", help="Solvers (default: all).")] = [],  # noqa: B006
) -> None:
    """Measure per-cycle MPC cost of each model and solver over a closed-loop walk."""
    from harness.bench import bench_mpc

    if what != "mpc":
        _fail(f"unknown benchmark {what!r}; available: mpc")
    try:
        exp, _ = load_experiment(experiment)
    except ConfigError as error:
        _fail(str(error))
    bench_mpc(exp, solvers or None, out=sys.stdout)
