"""MCAP recording: one JSON-schema channel per topic, events as foxglove.Log.

A channel's JSON schema is Foxglove's where the schema name is a Foxglove type,
else derived from its first message, so every topic is self-describing in other
MCAP tools. The file is written by :class:`~harness.log.mcap_writer.McapWriter`
(mcap's own Writer's bytes, at a fraction of its cost per message): chunks are
zstd-compressed at level 1 and flushed about every simulated second, and ``finish``
runs on exit however the trial ends, so an interrupted run still leaves a readable
prefix.
"""

import json
import time
from pathlib import Path
from typing import Any

import numpy as np
import orjson
from mcap.well_known import MessageEncoding, SchemaEncoding

from harness.log.foxglove import SCHEMAS as FOXGLOVE_SCHEMAS
from harness.log.mcap_writer import McapWriter

#: Levels of foxglove.Log.
LOG_LEVELS = {"debug": 1, "info": 2, "warning": 3, "error": 4, "fatal": 5}


def _default(value: Any) -> Any:
    """What orjson cannot write by itself: strided arrays, enums, numpy scalars."""
    if isinstance(value, np.ndarray):
        return np.ascontiguousarray(value) if value.dtype.kind in "fiub" else value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    if hasattr(value, "name") and hasattr(value, "value"):  # enum
        return value.name
    raise TypeError(f"cannot record a {type(value).__name__}")


def encode(message: dict) -> bytes:
    """JSON bytes of a message; arrays become nested lists, NaN becomes null.

    orjson writes numpy arrays directly, about ten times faster than converting them
    to lists for the standard library, which keeps recording a small share of a
    trial's time (``tmh bench recording``).
    """
    return orjson.dumps(message, default=_default,
                        option=orjson.OPT_SERIALIZE_NUMPY | orjson.OPT_NON_STR_KEYS)


def to_jsonable(value: Any) -> Any:
    """Plain Python numbers, lists and dicts for ``value``."""
    return json.loads(encode({"v": value}))["v"]


def schema_of(value: Any) -> dict:
    """A JSON schema describing ``value`` (already JSON-able)."""
    if isinstance(value, bool):
        return {"type": "boolean"}
    if isinstance(value, int):
        return {"type": "integer"}
    if isinstance(value, float):
        return {"type": "number"}
    if isinstance(value, str):
        return {"type": "string"}
    if isinstance(value, list):
        return {"type": "array", "items": schema_of(value[0]) if value else {}}
    if isinstance(value, dict):
        return {"type": "object", "properties": {k: schema_of(v) for k, v in value.items()}}
    return {}


def _ns(t: float) -> int:
    return int(round(t * 1e9))


class McapRecorder:
    """Writes one trial's signals to an MCAP file; use as a context manager."""

    def __init__(self, path: Path, flush_every_s: float = 1.0):
        """Open ``path`` for writing (it must not exist yet)."""
        self.path = Path(path)
        self._file = open(self.path, "xb")
        self._writer = McapWriter(self._file)
        self._writer.start(profile="", library="tmh")
        self._channels: dict[str, int] = {}
        self._topics: dict[int, str] = {}
        self._flush_every = flush_every_s
        self._last_flush = 0.0
        self._sequence = 0
        self._tape: list[tuple] | None = None

    def __enter__(self) -> "McapRecorder":
        return self

    def __exit__(self, *exc: object) -> None:
        self.finish()

    def start_tape(self) -> None:
        """Keep, from now on, every record written (see :meth:`tape`)."""
        self._tape = []

    def tape(self) -> list[tuple]:
        """The records written since :meth:`start_tape` (attachments, metadata,
        channels and messages, in order), for :meth:`replay` into another file."""
        if self._tape is None:
            raise RuntimeError("no tape: start_tape was not called")
        return list(self._tape)

    def stop_tape(self) -> None:
        """Keep no more records."""
        self._tape = None

    def replay(self, tape: list[tuple], attachments: dict[str, bytes] | None = None) -> None:
        """Write a tape's records here, in order; ``attachments`` replaces the data
        of those named (a trial's own config)."""
        replaced = attachments or {}
        for record in tape:
            kind, *args = record
            if kind == "attach":
                name, media_type, data = args
                self.attach(name, media_type, replaced.get(name, data))
            elif kind == "metadata":
                self.metadata(*args)
            elif kind == "channel":
                self._channel(*args)
            else:
                self._write(self._channels[args[0]], args[1], args[2])

    def _channel(self, topic: str, schema_name: str, schema: dict) -> int:
        if topic not in self._channels:
            if self._tape is not None:
                self._tape.append(("channel", topic, schema_name, schema))
            schema_id = self._writer.register_schema(
                name=schema_name, encoding=SchemaEncoding.JSONSchema,
                data=json.dumps(schema).encode())
            self._channels[topic] = self._writer.register_channel(
                topic=topic, message_encoding=MessageEncoding.JSON, schema_id=schema_id)
            self._topics[self._channels[topic]] = topic
        return self._channels[topic]

    def _write(self, channel: int, time_s: float, data: bytes) -> None:
        if self._tape is not None:
            self._tape.append(("message", self._topics[channel], time_s, data))
        self._sequence += 1
        stamp = _ns(time_s)
        self._writer.add_message(channel_id=channel, log_time=stamp, publish_time=stamp,
                                 data=data, sequence=self._sequence)
        if time_s - self._last_flush >= self._flush_every:
            self._writer.flush()
            self._last_flush = time_s

    def log(self, topic: str, time_s: float, message: dict | bytes,
            schema_name: str | None = None) -> None:
        """Record a message at simulated time ``time_s`` [s] on ``topic``: a dict, or
        the bytes :func:`encode` makes of one (a message built as bytes directly)."""
        data = message if isinstance(message, bytes) else encode(message)
        if topic not in self._channels:
            name = schema_name or "tmh." + topic.strip("/").replace("/", ".")
            schema = FOXGLOVE_SCHEMAS.get(name) or {"title": name, **schema_of(json.loads(data))}
            self._channel(topic, name, schema)
        self._write(self._channels[topic], time_s, data)

    def event(self, time_s: float, text: str, level: str = "info") -> None:
        """Record an event (phase change, push, fall) as a foxglove.Log on /events."""
        channel = self._channel("/events", "foxglove.Log", FOXGLOVE_SCHEMAS["foxglove.Log"])
        sec, nsec = divmod(_ns(time_s), 1_000_000_000)
        self._write(channel, time_s, encode({
            "timestamp": {"sec": sec, "nsec": nsec}, "level": LOG_LEVELS[level],
            "message": text, "name": "tmh", "file": "", "line": 0}))

    def attach(self, name: str, media_type: str, data: bytes) -> None:
        """Store a file (the resolved config, the experiment TOML) in the log."""
        if self._tape is not None:
            self._tape.append(("attach", name, media_type, data))
        now = time.time_ns()
        self._writer.add_attachment(create_time=now, log_time=now, name=name,
                                    media_type=media_type, data=data)

    def metadata(self, name: str, values: dict[str, str]) -> None:
        """Store string key-value metadata (provenance) in the log."""
        if self._tape is not None:
            self._tape.append(("metadata", name, values))
        self._writer.add_metadata(name, {k: str(v) for k, v in values.items()})

    def finish(self) -> None:
        """Write the summary and close the file; safe to call twice."""
        if not self._file.closed:
            self._writer.finish()
            self._file.close()
