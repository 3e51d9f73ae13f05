"""Our MCAP writer writes, byte for byte, the file mcap's own Writer writes."""

import io
import json

import mcap.writer
import numpy as np
import pytest
import zstandard
from mcap.reader import make_reader
from mcap.writer import CompressionType, Writer

from harness.log.mcap_writer import CHUNK_SIZE, McapWriter


class _Level1:
    """``zstandard`` as mcap's Writer calls it, compressing at level 1 as ours does."""

    @staticmethod
    def compress(data: bytes) -> bytes:
        return zstandard.ZstdCompressor(level=1).compress(data)


def _session(writer) -> None:
    """The calls a trial makes, and the edge cases: a chunk closed by size, a flush
    with no message since the last one, a channel registered after messages, log
    times out of order, empty and large messages, attachments and metadata between
    chunks, a schema-less channel."""
    rng = np.random.default_rng(4)
    writer.start(profile="", library="tmh")
    writer.add_attachment(create_time=5, log_time=6, name="trial.json",
                          media_type="application/json", data=b'{"seed": 4}')
    writer.add_metadata("provenance", {"seed": "4", "commit": "abc"})
    control = writer.register_channel(
        "/control", "json", writer.register_schema("tmh.control", "jsonschema", b"{}"))
    events = writer.register_channel("/events", "json", 0)
    sequence = 0
    for k in range(900):
        sequence += 1
        t = 20_000_000 * k
        size = int(rng.integers(0, 6000))
        writer.add_message(control, t, rng.bytes(size), t, sequence)
        if k % 97 == 96:
            sequence += 1
            writer.add_message(events, t - 7_000_000, b'{"message": "lag"}', t, sequence)
        if k == 400:
            writer.flush()
            writer.flush()  # nothing to close
            writer.add_metadata("robot", {"mass": "31.2"})
            tf = writer.register_channel(
                "/tf", "json", writer.register_schema("foxglove.FrameTransforms",
                                                      "jsonschema", b'{"title": "tf"}'),
                {"rate": "25"})
        if k > 400 and k % 2:
            writer.add_message(tf, t, b"", t)
    writer.add_message(control, 1, rng.bytes(CHUNK_SIZE + 10), 1, 0)  # a chunk by itself
    writer.add_attachment(create_time=7, log_time=8, name="model.xml",
                          media_type="application/xml", data=b"<mujoco/>")
    writer.finish()


def _written(compression: str) -> tuple[bytes, bytes]:
    ours, theirs = io.BytesIO(), io.BytesIO()
    _session(McapWriter(ours, compression))
    _session(Writer(theirs, compression=CompressionType.ZSTD if compression
                    else CompressionType.NONE))
    return ours.getvalue(), theirs.getvalue()


def test_uncompressed_files_are_mcaps_byte_for_byte():
    ours, theirs = _written("")
    assert len(ours) > 3 * CHUNK_SIZE
    assert ours == theirs


def test_zstd_files_are_mcaps_at_level_one_byte_for_byte(monkeypatch):
    monkeypatch.setattr(mcap.writer, "zstandard", _Level1)
    ours, theirs = _written("zstd")
    assert ours == theirs


def test_a_file_reads_back_with_crcs_indexes_and_summary():
    out = io.BytesIO()
    _session(McapWriter(out))
    reader = make_reader(io.BytesIO(out.getvalue()), validate_crcs=True)
    summary = reader.get_summary()
    messages = list(reader.iter_messages(log_time_order=False))
    assert summary.statistics.message_count == len(messages) == 900 + 9 + 250 + 1
    assert summary.statistics.chunk_count == len(summary.chunk_indexes) >= 4
    assert {c.topic for c in summary.channels.values()} == {"/control", "/events", "/tf"}
    assert [a.name for a in reader.iter_attachments()] == ["trial.json", "model.xml"]
    assert [m.name for m in reader.iter_metadata()] == ["provenance", "robot"]
    lagging = [m for _, c, m in reader.iter_messages(topics=["/events"])]
    assert json.loads(lagging[0].data) == {"message": "lag"}
    assert all(ci.compression == "zstd" for ci in summary.chunk_indexes)


def test_unknown_compression_is_refused():
    with pytest.raises(ValueError, match="'zstd' or ''"):
        McapWriter(io.BytesIO(), "lz4")
