"""The tmh command line, through Typer's CliRunner: outputs, files and exit codes."""

import json
from pathlib import Path

from mcap.reader import make_reader
from typer.testing import CliRunner

from harness.cli import app

ROOT = Path(__file__).resolve().parents[2]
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


def test_validate_and_schema():
    files = sorted(str(p) for p in (ROOT / "experiments").glob("*.toml"))
    result = runner.invoke(app, ["validate", *files])
    assert result.exit_code == 0, result.output
    assert result.stdout.count(": ok") == len(files)
    schema = json.loads(runner.invoke(app, ["schema"]).stdout)
    assert "scenario" in schema["properties"]
