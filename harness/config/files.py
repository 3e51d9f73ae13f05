"""Experiment files: TOML in, a validated :class:`~harness.config.schema.Experiment` out.

A file may extend base files (``extends = "_coman.toml"``, relative to it; a list
extends several, later ones winning); its own keys override theirs, table by
table. ``--set KEY=VALUE`` overrides come last. Errors name the file that set
the offending key (``[set in _coman.toml]``). :func:`load_experiment` then runs
the preflight checks (:mod:`harness.config.preflight`) on every trial the
experiment can pose, so a bad file fails before any work.
"""

import math
import tomllib
import types
import typing
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ValidationError

from harness.config import preflight
from harness.config.schema import UNION_TAGS, ConfigError, Experiment, RobotConfig
from walking.exceptions import did_you_mean, unknown_key_hint


def _format_errors(source: str, error: ValidationError) -> str:
    lines = [f"{source}: invalid experiment configuration"]
    for item in error.errors():
        parts = [str(p) for p in item["loc"] if not str(p).startswith(("function-", "tagged-"))]
        # a discriminated union puts its tag in the path: scenario.walk.n_steps
        parts = [p for k, p in enumerate(parts)
                 if not (k and p in UNION_TAGS.get(parts[k - 1], ()))]
        loc = ".".join(parts)
        where = loc or "(top level)"
        value = item.get("input")
        shown = "" if isinstance(value, dict) else f" (got {value!r})"
        message, hint = item["msg"].removeprefix("Value error, "), ""
        if item["type"] == "extra_forbidden":
            message, hint = "unknown key", _allowed_keys(item["loc"])
        elif item["type"] in ("union_tag_invalid", "union_tag_not_found"):
            # scenario or plant: its kind picks the section (pydantic's message
            # would name the discriminator function)
            kinds = ", ".join(repr(k) for k in UNION_TAGS.get(loc, ()))
            tag = item.get("ctx", {}).get("tag")
            where, shown = f"{loc}.kind", "" if tag is None else f" (got {tag!r})"
            message = "unknown kind" if item["type"] == "union_tag_invalid" else "missing"
            hint = f"; allowed: {kinds}" if kinds else ""
        lines.append(f"  {where}: {message}{shown}{hint}")
    return "\n".join(lines)


def _allowed_keys(loc: tuple) -> str:
    """What an unknown key at pydantic's ``loc`` could have been: the closest key of
    its table, if one is close, and every key the table allows ("" where the
    table cannot be told)."""
    sections: list[type[BaseModel]] = [Experiment]
    for part in loc[:-1]:
        if isinstance(part, int) or str(part).startswith(("function-", "tagged-")):
            continue  # a list's item, or a validator's name
        fields = [m.model_fields[part] for m in sections if part in m.model_fields]
        if fields:
            sections = _models_in(fields[0].annotation)
        else:  # a tagged union's tag (scenario.walk): the member of that kind
            sections = [m for m in sections if "kind" in m.model_fields
                        and part in typing.get_args(m.model_fields["kind"].annotation)]
    if len(sections) != 1:
        return ""
    return unknown_key_hint(str(loc[-1]), sections[0].model_fields)


def _models_in(annotation: Any) -> list[type[BaseModel]]:
    """The config sections an annotation holds: itself, or those inside an
    ``Annotated``, an optional, a union or a list."""
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return [annotation]
    origin = typing.get_origin(annotation)
    if origin in (typing.Union, types.UnionType, typing.Annotated, list):
        args = typing.get_args(annotation)
        return [m for a in (args[:1] if origin is typing.Annotated else args)
                for m in _models_in(a)]
    return []


def parse_override(text: str) -> tuple[list[str], Any]:
    """Split ``a.b.c=VALUE`` into the key path and a TOML-typed value (else a string)."""
    key, sep, raw = text.partition("=")
    if not sep or not key.strip():
        raise ConfigError(f"--set {text!r}: expected KEY=VALUE, e.g. model=lipm")
    try:
        value = tomllib.loads(f"v = {raw}")["v"]
    except tomllib.TOMLDecodeError:
        value = raw
    return [part.strip() for part in key.split(".")], value


def apply_overrides(data: dict, overrides: list[str]) -> dict:
    """A copy of ``data`` with ``--set`` overrides applied at their dotted keys."""
    for text in overrides:
        path, value = parse_override(text)
        try:
            data = set_key(data, ".".join(path), value)
        except ConfigError as error:
            raise ConfigError(f"--set {text!r}: {error}") from None
    return _deep_copy(data)


def _deep_copy(data: Any) -> Any:
    if isinstance(data, dict):
        return {k: _deep_copy(v) for k, v in data.items()}
    if isinstance(data, list):
        return [_deep_copy(v) for v in data]
    return data


def set_key(data: dict, key: str, value: Any) -> dict:
    """A copy of ``data`` with the dotted ``key`` set to ``value``."""
    data = _deep_copy(data)
    *path, last = key.split(".")
    node = data
    for part in path:
        node = node.setdefault(part, {})
        if not isinstance(node, dict):
            raise ConfigError(f"{key}: {part!r} is not a table")
    node[last] = value
    return data


def sweep_points(exp: Experiment) -> list[dict[str, Any]]:
    """The grid of the experiment's sweep: one dict of dotted key -> value per point."""
    points: list[dict[str, Any]] = [{}]
    for key, values in exp.sweep.items():
        points = [{**point, key: value} for point in points for value in values]
    return points


def trial_data(data: dict, model: str, point: dict[str, Any]) -> dict:
    """The config dict of one trial: one model, one sweep point, no search or sweep.
    A point's table value is merged into the table at its key (see ``sweep``)."""
    data = {k: v for k, v in data.items() if k not in ("compare", "search", "sweep")}
    data["model"] = model
    for key, value in point.items():
        if isinstance(value, dict):
            value = _merge(get_key(data, key), value)
        data = set_key(data, key, value)
    return data


def get_key(data: dict, key: str) -> dict:
    """The table at the dotted ``key`` of ``data`` (empty if it has none)."""
    node: Any = data
    for part in key.split("."):
        node = node.get(part, {}) if isinstance(node, dict) else {}
    return node if isinstance(node, dict) else {}


def check_trials(exp: Experiment, data: dict, source: str) -> None:
    """Validate every trial the experiment can pose (sweep points, search ends), and
    run the preflight checks (:mod:`harness.config.preflight`) on each."""
    preflight.check_trial_count(exp, math.prod(len(v) for v in exp.sweep.values()), source)
    models = exp.compare or [exp.model]
    for point in sweep_points(exp):
        trial = trial_data(data, models[0], point)
        where = f"{source} (sweep point {point})" if point else source
        checked = validate_experiment(trial, where)
        if not exp.search:
            preflight.check_trial(checked, where)
        for search in exp.search:
            for end in (search.low, search.high):
                at = f"{where} (search {search.metric}: {search.key} = {end})"
                preflight.check_trial(validate_experiment(set_key(trial, search.key, end), at),
                                      at)


def validate_experiment(data: dict, source: str) -> Experiment:
    """Validate a configuration dict, raising ConfigError with every problem listed."""
    try:
        return Experiment.model_validate(data)
    except ValidationError as error:
        raise ConfigError(_format_errors(source, error)) from None


def read_toml(path: Path) -> dict:
    """Read a TOML file, raising ConfigError for a missing, unreadable or malformed one
    (a directory, binary or non-UTF-8 text, a TOML syntax error)."""
    try:
        with open(path, "rb") as f:
            return tomllib.load(f)
    except FileNotFoundError:
        raise ConfigError(f"{path}: no such file") from None
    except IsADirectoryError:
        raise ConfigError(f"{path}: is a directory, not an experiment file") from None
    except PermissionError:
        raise ConfigError(f"{path}: not readable (permission denied)") from None
    except UnicodeDecodeError as error:
        raise ConfigError(f"{path}: not UTF-8 text (byte 0x{error.object[error.start]:02x} at "
                          f"offset {error.start}): an experiment file is TOML, which is "
                          "UTF-8") from None
    except tomllib.TOMLDecodeError as error:
        raise ConfigError(f"{path}: not valid TOML: {error}") from None


#: The key of an experiment file naming the base file it builds on.
EXTENDS = "extends"


def compose(path: Path, _seen: tuple[Path, ...] = ()) -> tuple[dict, dict[str, Path]]:
    """A file's settings over those of the base it ``extends`` (recursively), and the
    file that set each dotted key.

    ``extends = "_coman.toml"`` names a file relative to the extending one. Tables
    merge key by key; any other value (arrays included) replaces the base's.

    Raises:
        ConfigError: An unreadable file, an ``extends`` that is not a file name, or
            a chain of bases that comes back to a file.
    """
    path = Path(path)
    data = read_toml(path)
    name = data.pop(EXTENDS, None)
    origins = {key: path for key in _leaves(data)}
    if name is None:
        return data, origins
    if not isinstance(name, str) or not name.endswith(".toml"):
        raise ConfigError(f"{path}: {EXTENDS}: the name of a base TOML file next to it, "
                          f"e.g. \"_coman.toml\" (got {name!r})")
    base_path = path.parent / name
    if not base_path.exists():
        others = sorted(p.name for p in path.parent.glob("*.toml") if p.name != path.name)
        bases = [n for n in others if n.startswith("_")]  # the base files' convention
        raise ConfigError(f"{path}: {EXTENDS}: no file {name!r} next to it"
                          + (did_you_mean(name, others) or ".")
                          + (f" Base files there: {', '.join(bases)}." if bases else ""))
    if base_path.resolve() in (*_seen, path.resolve()):
        chain = " -> ".join(str(p) for p in (*_seen, path.resolve(), base_path.resolve()))
        raise ConfigError(f"{path}: {EXTENDS} comes back to a file it started from: {chain}")
    base, base_origins = compose(base_path, (*_seen, path.resolve()))
    merged = _merge(base, data)
    return merged, {**{k: v for k, v in base_origins.items() if k in _leaves(merged)},
                    **origins}


def base_files(path: Path) -> list[Path]:
    """The base files an experiment file extends, nearest first."""
    out, path = [], Path(path)
    while (name := read_toml(path).get(EXTENDS)) is not None:
        path = path.parent / str(name)
        out.append(path)
        if len(out) > 32:
            raise ConfigError(f"{out[0]}: {EXTENDS} goes on for more than 32 files")
    return out


def _merge(base: dict, over: dict) -> dict:
    out = _deep_copy(base)
    for key, value in over.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = _merge(out[key], value)
        else:
            out[key] = _deep_copy(value)
    return out


def _leaves(data: dict, prefix: str = "") -> list[str]:
    """The dotted keys of every non-table value."""
    out = []
    for key, value in data.items():
        dotted = f"{prefix}{key}"
        out += _leaves(value, dotted + ".") if isinstance(value, dict) else [dotted]
    return out


def _origin(loc: str, origins: dict[str, Path], main: Path) -> Path | None:
    """The file that set the key an error is about, where it is not the main file."""
    found = [f for k, f in origins.items() if k == loc or k.startswith(loc + ".")
             or loc.startswith(k + ".")]
    return next((f for f in found if f != main), None) if found and all(
        f == found[0] for f in found) else None


def resolve_description(data: dict, origins: dict[str, Path]) -> None:
    """Make a relative ``robot.description`` absolute: relative to the file that set
    it, or to the current directory when ``--set`` did."""
    robot = data.get("robot")
    if not (isinstance(robot, dict) and isinstance(robot.get("description"), str)):
        return
    folder = Path(robot["description"]).expanduser()
    if not folder.is_absolute():
        source = origins.get("robot.description")
        folder = (source.parent if source is not None else Path.cwd()) / folder
    robot["description"] = str(folder.resolve())


def load_experiment(path: Path, overrides: list[str] = ()) -> tuple[Experiment, dict]:
    """Load (with the bases it extends), override and validate an experiment; returns
    it and the raw dict. Errors about a key a base file set name that file. A
    relative ``robot.description`` is made absolute (:func:`resolve_description`)."""
    data, origins = compose(Path(path))
    data = apply_overrides(data, list(overrides))
    for text in overrides:
        origins.pop(".".join(parse_override(text)[0]), None)
    resolve_description(data, origins)
    source = f"{path}" + (f" (with --set {' '.join(overrides)})" if overrides else "")
    try:
        exp = validate_experiment(data, source)
        check_trials(exp, data, source)
    except ConfigError as error:
        raise ConfigError(_with_origins(str(error), origins, Path(path))) from None
    return exp, data


def robot_from_overrides(overrides: list[str]) -> RobotConfig:
    """The ``[robot]`` section that ``--set robot.KEY=VALUE`` overrides give on their
    own (``tmh robot`` without an experiment); any other key is an error."""
    for text in overrides:
        path, _ = parse_override(text)
        if path[0] != "robot" or len(path) != 2:
            raise ConfigError(f"--set {text!r}: without an experiment only robot.KEY can be "
                              "set (robot.description, robot.scale, robot.leg_mass_scale); "
                              "give an experiment file for the rest")
    data = apply_overrides({}, list(overrides))
    resolve_description(data, {})
    try:
        return RobotConfig.model_validate(data.get("robot", {}))
    except ValidationError as error:
        message = _format_errors(f"--set {' '.join(overrides)}", error)
        message = message.replace("\n  ", "\n  robot.").replace("robot.(top level)", "robot")
        raise ConfigError(message) from None


def _with_origins(message: str, origins: dict[str, Path], main: Path) -> str:
    """Each error line about a key a base file set, with that file named."""
    lines = message.splitlines()
    for k, line in enumerate(lines):
        if line.startswith("  ") and ": " in line:
            where = line.strip().split(": ", 1)[0]
            base = _origin(where, origins, main)
            if base is not None:
                lines[k] = f"{line} [set in {base}]"
    return "\n".join(lines)
