"""The tmh command line, through Typer's CliRunner: outputs, files and exit codes."""

import json
from pathlib import Path

from mcap.reader import make_reader
from typer.testing import CliRunner

from harness.cli.main import app

ROOT = Path(__file__).resolve().parents[3]
runner = CliRunner()


def test_run_prints_the_run_directory_last(tmp_path):
    result = runner.invoke(app, [
        "run", str(ROOT / "experiments/tracking.toml"), "--out", str(tmp_path),
        "--set", "scenario.n_steps=1", "--set", "scenario.step_length_m=0.1"])
    assert result.exit_code == 0, result.output
    directory = Path(result.stdout.strip().splitlines()[-1])
    assert directory.parent.parent == tmp_path
    metrics = json.loads((directory / "metrics.json").read_text())
    assert metrics["model"] == "three_mass" and metrics["fell"] is False
    assert "scenario.n_steps=1" in (directory / "experiment.toml").read_text()
    (entry,) = [json.loads(line)
                for line in (directory / "manifest.jsonl").read_text().splitlines()]
    trial = tmp_path / entry["path"]
    assert json.loads((trial / "trial.json").read_text())["scenario"]["n_steps"] == 1
    assert (directory / "provenance.json").exists() and (directory / "resolved.json").exists()
    assert json.loads((trial / "status.json").read_text()) == {"status": "done"}
    with open(trial / "log.mcap", "rb") as f:
        reader = make_reader(f, validate_crcs=True)
        topics = {c.topic for c in reader.get_summary().channels.values()}
        assert {"/control", "/plant", "/events"} <= topics
        assert sum(1 for _ in reader.iter_messages(topics=["/control"])) > 50


def test_report_refuses_a_directory_that_is_not_a_run(tmp_path):
    (tmp_path / "notes.txt").write_text("not a run\n")
    result = runner.invoke(app, ["report", str(tmp_path), "--out", str(tmp_path / "out")])
    assert result.exit_code == 2
    assert f"{tmp_path}: not a run directory" in result.stderr
    assert not (tmp_path / "out").exists()


def test_bad_input_exits_2_before_any_work(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('name = "bad"\n[scenario]\nkind = "walk"\nsteps = 3\n')
    result = runner.invoke(app, ["run", str(bad), "--out", str(tmp_path / "runs")])
    assert result.exit_code == 2
    assert "scenario.steps: unknown key" in result.stderr
    assert "Traceback" not in result.output
    assert not (tmp_path / "runs").exists()
    result = runner.invoke(app, ["run", str(ROOT / "experiments/tracking.toml"),
                                 "--out", str(tmp_path / "runs"), "--set", "model=cart"])
    assert result.exit_code == 2 and "model" in result.stderr
    assert not (tmp_path / "runs").exists()
    result = runner.invoke(app, ["run", str(ROOT / "experiments/tracking.toml"),
                                 "--out", str(tmp_path / "runs")], env={"TMH_COMPILED": "ik"})
    assert result.exit_code == 2 and "TMH_COMPILED names no stage 'ik'" in result.stderr
    assert not (tmp_path / "runs").exists()


def test_validate_and_schema():
    files = sorted(str(p) for p in (ROOT / "experiments").glob("*.toml"))
    bases = [f for f in files if Path(f).name.startswith("_")]
    assert bases  # the shared settings live in base files
    result = runner.invoke(app, ["validate", *files])
    assert result.exit_code == 0, result.output
    assert result.stdout.count(": ok") == len(files) - len(bases)
    assert result.stdout.count("a base file") == len(bases)
    schema = json.loads(runner.invoke(app, ["schema"]).stdout)
    assert "scenario" in schema["properties"] and "extends" in schema["properties"]


def test_a_run_keeps_the_bases_its_experiment_extends(tmp_path):
    """The run directory's experiment.toml runs again as it is: its base is beside it."""
    (tmp_path / "_short.toml").write_text("[scenario]\nn_steps = 1\nsettle_s = 0.1\n")
    exp = tmp_path / "exp.toml"
    exp.write_text('name = "short"\nextends = "_short.toml"\n[scenario]\nkind = "walk"\n'
                   "step_length_m = 0.1\n")
    result = runner.invoke(app, ["run", str(exp), "--out", str(tmp_path / "runs")])
    assert result.exit_code == 0, result.output
    directory = Path(result.stdout.strip().splitlines()[-1])
    assert (directory / "_short.toml").read_text() == (tmp_path / "_short.toml").read_text()
    again = runner.invoke(app, ["validate", str(directory / "experiment.toml")])
    assert again.exit_code == 0, again.output


def test_no_help_text_holds_brackets_that_rich_would_swallow():
    """Typer renders help through rich, which reads ``[word]`` as markup and drops it
    (a unit in brackets vanished from ``tmh bench --help``)."""
    import re

    import typer.main

    group = typer.main.get_command(app)
    texts = [(name, command.help or "") for name, command in group.commands.items()]
    texts += [(f"{name} {param.name}", getattr(param, "help", None) or "")
              for name, command in group.commands.items() for param in command.params]
    swallowed = [(where, text) for where, text in texts
                 if re.search(r"(?<!\\)\[[a-zA-Z][^\]]*\]", text)]
    assert swallowed == []
