"""An MCAP writer for a trial's log: chunked, zstd at level 1, every index and summary.

The file is byte for byte what ``mcap.writer.Writer`` writes for the same calls with
its defaults (chunks of 1 MiB at most, every index, statistics and summary offsets,
chunk CRCs), its chunks compressed by zstd at level 1 instead of 3;
``tests/harness/log/test_mcap_writer.py`` compares the two files. What differs is
the cost of a message, the record a trial writes four times a control cycle. mcap's
Writer builds a ``Message`` and writes it in ten small writes through Python
frames, copies each chunk three times, and writes each message index entry in two
more writes. Here a message's header is one ``struct`` call, the chunk a list of
pieces joined once, its compressed data written without a copy into its record,
and a channel's message index one pack per chunk (``python
benchmarks/mcap_writer.py``: 3.1 against 7.0 us a message on a walk_forward log).
The other records (header, schemas, channels, attachments, metadata and the
summary) are written by ``mcap.records`` itself.

zstd at level 1 is twice as fast as level 3 on our logs and compresses them
better (a second of walk_forward's messages: 590 against 299 MB/s, ratios 4.46
against 4.19); chunk compression is most of what writing costs, and any reader
decompresses either.
"""

import struct
import zlib
from typing import BinaryIO

import zstandard
from mcap.data_stream import RecordBuilder
from mcap.opcode import Opcode
from mcap.records import (
    Attachment,
    AttachmentIndex,
    Channel,
    ChunkIndex,
    DataEnd,
    Footer,
    Header,
    Metadata,
    MetadataIndex,
    Schema,
    Statistics,
    SummaryOffset,
)
from mcap.writer import MCAP0_MAGIC

#: A chunk is closed once its records pass this many bytes (mcap's default).
CHUNK_SIZE = 1024 * 1024

#: A message record's opcode, length, channel id, sequence, log and publish times
#: [ns]; its data follows.
_MESSAGE = struct.Struct("<BQHIQQ")
_MESSAGE_FIELDS = _MESSAGE.size - 9  # the bytes of its length that are not data


def _record(record) -> bytes:
    """The bytes of one ``mcap.records`` record."""
    builder = RecordBuilder()
    record.write(builder)
    return builder.end()


def _message_index(channel: int, entries: list[int]) -> bytes:
    """A message index record: ``entries`` is (log time [ns], offset in the chunk)
    for each of ``channel``'s messages in it, flattened."""
    n = 8 * len(entries)
    return struct.pack(f"<BQHI{len(entries)}Q", Opcode.MESSAGE_INDEX, 6 + n, channel, n,
                       *entries)


def _chunk_header(start: int, end: int, size: int, crc: int, compression: str,
                  compressed_size: int) -> bytes:
    """A chunk record up to its data: log times [ns] of its first and last
    messages, its records' size and CRC before compression, the compression, and the
    size of the data that follows (written as it is, not copied into the record)."""
    name = compression.encode()
    return struct.pack(f"<BQQQQII{len(name)}sQ", Opcode.CHUNK, 40 + len(name) + compressed_size,
                       start, end, size, crc, len(name), name, compressed_size)


class McapWriter:
    """Writes one MCAP file to a binary stream: ``start``, then schemas, channels,
    messages, attachments and metadata, then ``finish``.

    The calls and their arguments are those of ``mcap.writer.Writer``.
    """

    def __init__(self, stream: BinaryIO, compression: str = "zstd"):
        """Write to ``stream``; chunks are compressed with ``compression``, "zstd"
        or "" (none)."""
        if compression not in ("zstd", ""):
            raise ValueError(f"compression must be 'zstd' or '', not {compression!r}")
        self._stream = stream
        self._compression = compression
        self._compress = zstandard.ZstdCompressor(level=1).compress if compression else bytes
        self._schemas: list[Schema] = []
        self._channels: list[Channel] = []
        # the open chunk: its records' bytes, their length, its messages, first and
        # last log times [ns], and each channel's message index (log time, offset, ...)
        self._chunk: list[bytes] = []
        self._chunk_size = 0
        self._chunk_messages = 0
        self._chunk_start = self._chunk_end = 0
        self._chunk_index: dict[int, list[int]] = {}
        self._chunk_indexes: list[ChunkIndex] = []
        self._attachment_indexes: list[AttachmentIndex] = []
        self._metadata_indexes: list[MetadataIndex] = []
        self._statistics = Statistics(
            message_count=0, schema_count=0, channel_count=0, attachment_count=0,
            metadata_count=0, chunk_count=0, message_start_time=0, message_end_time=0,
            channel_message_counts={})

    def start(self, profile: str = "", library: str = "tmh") -> None:
        """The magic and the header."""
        self._stream.write(MCAP0_MAGIC)
        self._stream.write(_record(Header(profile, library)))

    def register_schema(self, name: str, encoding: str, data: bytes) -> int:
        """A schema, written into the open chunk; its id (from 1)."""
        schema = Schema(id=len(self._schemas) + 1, name=name, encoding=encoding, data=data)
        self._schemas.append(schema)
        self._statistics.schema_count += 1
        self._add_to_chunk(_record(schema))
        return schema.id

    def register_channel(self, topic: str, message_encoding: str, schema_id: int,
                         metadata: dict[str, str] | None = None) -> int:
        """A channel, written into the open chunk; its id (from 1)."""
        channel = Channel(id=len(self._channels) + 1, topic=topic, schema_id=schema_id,
                          message_encoding=message_encoding, metadata=metadata or {})
        self._channels.append(channel)
        self._statistics.channel_count += 1
        self._add_to_chunk(_record(channel))
        return channel.id

    def add_message(self, channel_id: int, log_time: int, data: bytes, publish_time: int,
                    sequence: int = 0) -> None:
        """A message on channel ``channel_id`` at ``log_time`` [ns], into the open chunk."""
        stats, offset = self._statistics, self._chunk_size
        if stats.message_count:
            stats.message_start_time = min(stats.message_start_time, log_time)
        else:
            stats.message_start_time = log_time
        stats.message_end_time = max(stats.message_end_time, log_time)
        counts = stats.channel_message_counts
        counts[channel_id] = counts.get(channel_id, 0) + 1
        stats.message_count += 1
        if self._chunk_messages:
            self._chunk_start = min(self._chunk_start, log_time)
        else:
            self._chunk_start = log_time
        self._chunk_end = max(self._chunk_end, log_time)
        self._chunk_index.setdefault(channel_id, []).extend((log_time, offset))
        self._chunk_messages += 1
        self._chunk += (_MESSAGE.pack(Opcode.MESSAGE, _MESSAGE_FIELDS + len(data), channel_id,
                                      sequence, log_time, publish_time), data)
        self._chunk_size = offset + _MESSAGE.size + len(data)
        if self._chunk_size > CHUNK_SIZE:
            self._close_chunk()

    def add_attachment(self, create_time: int, log_time: int, name: str, media_type: str,
                       data: bytes) -> None:
        """An attachment (outside the chunks), and its index."""
        offset = self._stream.tell()
        record = _record(Attachment(create_time=create_time, log_time=log_time, name=name,
                                    media_type=media_type, data=data))
        self._stream.write(record)
        self._statistics.attachment_count += 1
        self._attachment_indexes.append(AttachmentIndex(
            offset=offset, length=len(record), create_time=create_time, log_time=log_time,
            data_size=len(data), name=name, media_type=media_type))

    def add_metadata(self, name: str, data: dict[str, str]) -> None:
        """A metadata record of string pairs (outside the chunks), and its index."""
        offset = self._stream.tell()
        record = _record(Metadata(name=name, metadata=data))
        self._stream.write(record)
        self._statistics.metadata_count += 1
        self._metadata_indexes.append(MetadataIndex(offset=offset, length=len(record),
                                                    name=name))

    def flush(self) -> None:
        """Close the open chunk (unless it has no message) and flush the stream."""
        self._close_chunk()
        self._stream.flush()

    def finish(self) -> None:
        """The last chunk, the data end, the summary (schemas, channels, statistics,
        the indexes and their offsets) and the footer; the stream stays open."""
        self._close_chunk()
        stream = self._stream
        stream.write(_record(DataEnd(0)))
        start = stream.tell()
        summary = bytearray()
        offsets = []
        for opcode, records in (
                (Opcode.SCHEMA, self._schemas), (Opcode.CHANNEL, self._channels),
                (Opcode.STATISTICS, [self._statistics]),
                (Opcode.CHUNK_INDEX, self._chunk_indexes),
                (Opcode.ATTACHMENT_INDEX, self._attachment_indexes),
                (Opcode.METADATA_INDEX, self._metadata_indexes)):
            group = b"".join(_record(r) for r in records)
            offsets.append(SummaryOffset(group_opcode=opcode, group_start=start + len(summary),
                                         group_length=len(group)))
            summary += group
        offsets_start = start + len(summary)
        summary += b"".join(_record(o) for o in offsets)
        crc = zlib.crc32(struct.pack("<BQQQ", Opcode.FOOTER, 20, start, offsets_start),
                         zlib.crc32(summary))
        stream.write(summary)
        stream.write(_record(Footer(summary_start=start, summary_offset_start=offsets_start,
                                    summary_crc=crc)))
        stream.write(MCAP0_MAGIC)

    def _add_to_chunk(self, record: bytes) -> None:
        self._chunk.append(record)
        self._chunk_size += len(record)
        if self._chunk_size > CHUNK_SIZE:
            self._close_chunk()

    def _close_chunk(self) -> None:
        """Write the open chunk and its message indexes, if it holds a message."""
        if not self._chunk_messages:
            return
        stream, data = self._stream, b"".join(self._chunk)
        compressed = self._compress(data)
        chunk_start = stream.tell()
        header = _chunk_header(self._chunk_start, self._chunk_end, len(data), zlib.crc32(data),
                               self._compression, len(compressed))
        stream.write(header)
        stream.write(compressed)
        length = len(header) + len(compressed)
        indexes_start, offsets, indexes = chunk_start + length, {}, bytearray()
        for channel, entries in self._chunk_index.items():
            offsets[channel] = indexes_start + len(indexes)
            indexes += _message_index(channel, entries)
        stream.write(indexes)
        self._chunk_indexes.append(ChunkIndex(
            message_start_time=self._chunk_start, message_end_time=self._chunk_end,
            chunk_start_offset=chunk_start, chunk_length=length,
            message_index_offsets=offsets, message_index_length=len(indexes),
            compression=self._compression, compressed_size=len(compressed),
            uncompressed_size=len(data)))
        self._statistics.chunk_count += 1
        self._chunk = []
        self._chunk_size = self._chunk_messages = self._chunk_start = self._chunk_end = 0
        self._chunk_index = {}
