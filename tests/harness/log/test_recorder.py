"""MCAP recording: a real file that other readers open, with CRCs and statistics."""

import json

import numpy as np
import pytest
from mcap.reader import make_reader

from harness.log.recorder import McapRecorder, schema_of, to_jsonable


def test_round_trip_with_crc_and_statistics(tmp_path):
    path = tmp_path / "log.mcap"
    with McapRecorder(path) as rec:
        rec.metadata("provenance", {"seed": 3})
        rec.attach("experiment.json", "application/json", b"{}")
        for k in range(250):
            rec.log("/control", 0.02 * k, {"zmp": np.array([k, 2.0 * k]), "state": "IDLE"})
        rec.event(1.0, "push")
    with open(path, "rb") as f:
        reader = make_reader(f, validate_crcs=True)
        summary = reader.get_summary()
        messages = list(reader.iter_messages())
        assert summary.statistics.message_count == len(messages) == 251
        topics = {c.topic: c for c in summary.channels.values()}
        assert set(topics) == {"/control", "/events"}
        assert summary.schemas[topics["/events"].schema_id].name == "foxglove.Log"
        schema = json.loads(summary.schemas[topics["/control"].schema_id].data)
        assert schema["properties"]["zmp"]["type"] == "array"
        first = json.loads(messages[0][2].data)
        assert first["zmp"] == [0.0, 0.0]
        assert [a.name for a in reader.iter_attachments()] == ["experiment.json"]
        assert [m.name for m in reader.iter_metadata()] == ["provenance"]


def test_recorder_refuses_to_overwrite(tmp_path):
    path = tmp_path / "log.mcap"
    McapRecorder(path).finish()
    with pytest.raises(FileExistsError):
        McapRecorder(path)


def test_json_conversion_and_schema():
    value = to_jsonable({"a": np.float64(1.5), "b": np.arange(3), "c": [np.int64(2)]})
    assert value == {"a": 1.5, "b": [0, 1, 2], "c": [2]}
    assert schema_of(value)["properties"]["b"] == {"type": "array", "items": {"type": "integer"}}


def test_chunks_are_zstd_compressed_and_read_back(tmp_path):
    """A chunk each simulated second, compressed (at level 1:
    ``test_mcap_writer.py``), read back in order."""
    path = tmp_path / "a.mcap"
    with McapRecorder(path) as rec:
        for k in range(200):
            rec.log("/x", 0.02 * k, {"v": [float(k)] * 50})
    with open(path, "rb") as f:
        reader = make_reader(f, validate_crcs=True)
        chunks = reader.get_summary().chunk_indexes
        values = [json.loads(m.data)["v"][0] for _, _, m in reader.iter_messages()]
    assert values == [float(k) for k in range(200)]
    assert len(chunks) == 4 and {c.compression for c in chunks} == {"zstd"}
    assert all(c.compressed_size < c.uncompressed_size / 4 for c in chunks)
