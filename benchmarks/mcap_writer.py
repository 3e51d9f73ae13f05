"""What our MCAP writer costs against mcap's own Writer, on a real trial's messages.

    python benchmarks/mcap_writer.py [LOG.mcap] [--rounds 5]

Without a log it records one (``tmh run experiments/walk_forward.toml`` into a
temporary folder, about 20 s). Each round writes the log's messages again, in its
order, with a flush each simulated second as the recorder does, through
``mcap.writer.Writer`` (its chunks compressed at level 1, as ours are) and through
``harness.log.mcap_writer.McapWriter``, alternated. It prints, per message and per
simulated second, each writer's CPU time for the messages and for the flushes,
their ratio, and checks that both files are the same bytes.
"""

import argparse
import io
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import mcap.writer
import zstandard
from mcap.reader import make_reader
from mcap.writer import CompressionType, Writer

from harness.log.mcap_writer import McapWriter


class _Level1:
    @staticmethod
    def compress(data: bytes) -> bytes:
        return zstandard.ZstdCompressor(level=1).compress(data)


def _messages(path: Path) -> tuple[list, list]:
    """The log's channels (topic, encoding, schema name, encoding, data) and its
    messages (channel index, log time, data), in the file's order."""
    channels, index, messages = [], {}, []
    with open(path, "rb") as f:
        for schema, channel, message in make_reader(f).iter_messages(log_time_order=False):
            if channel.id not in index:
                index[channel.id] = len(channels)
                channels.append((channel.topic, channel.message_encoding, schema.name,
                                 schema.encoding, schema.data))
            messages.append((index[channel.id], message.log_time, message.data))
    return channels, messages


def _write(writer, channels: list, messages: list) -> tuple[float, float]:
    """CPU time [s] in add_message and in the flushes, writing everything once."""
    writer.start(profile="", library="tmh")
    ids = [writer.register_channel(topic, encoding, writer.register_schema(name, s_enc, data))
           for topic, encoding, name, s_enc, data in channels]
    adding = flushing = 0.0
    last = 0
    for sequence, (channel, t, data) in enumerate(messages, 1):
        start = time.process_time()
        writer.add_message(channel_id=ids[channel], log_time=t, data=data, publish_time=t,
                           sequence=sequence)
        adding += time.process_time() - start
        if t - last >= 1_000_000_000:
            start = time.process_time()
            writer.flush()
            flushing += time.process_time() - start
            last = t
    writer.finish()
    return adding, flushing


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("log", nargs="?", type=Path, help="an MCAP log (default: record one)")
    parser.add_argument("--rounds", type=int, default=5)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        log = args.log
        if log is None:
            subprocess.run([sys.executable, "-m", "harness.cli", "run",
                            "experiments/walk_forward.toml", "--out", tmp], check=True,
                           capture_output=True)
            log = next(Path(tmp).rglob("log.mcap"))
        channels, messages = _messages(log)
    seconds = messages[-1][1] / 1e9
    mcap.writer.zstandard = _Level1  # mcap's Writer compresses at level 1, as ours
    times: dict[str, list[tuple[float, float]]] = {"mcap": [], "ours": []}
    files = {}
    for _ in range(args.rounds):
        for name, make in (("mcap", lambda f: Writer(f, compression=CompressionType.ZSTD)),
                           ("ours", McapWriter)):
            out = io.BytesIO()
            times[name].append(_write(make(out), channels, messages))
            files[name] = out.getvalue()
    print(f"{len(messages)} messages over {seconds:.1f} s simulated "
          f"({len(messages) / seconds:.0f} a second), {args.rounds} rounds, CPU time medians:")
    medians = {}
    for name, runs in times.items():
        adding, flushing = (statistics.median(part) for part in zip(*runs, strict=True))
        medians[name] = adding + flushing
        print(f"  {name}: {1e6 * adding / len(messages):5.2f} us a message, flushes "
              f"{1e3 * flushing / seconds:5.2f} ms a simulated second; in all "
              f"{1e6 * (adding + flushing) / (50 * seconds):5.1f} us a 20 ms control cycle")
    print(f"  ours / mcap: {medians['ours'] / medians['mcap']:.2f}; "
          f"same bytes: {files['ours'] == files['mcap']}")
    return 0 if files["ours"] == files["mcap"] else 1


if __name__ == "__main__":
    sys.exit(main())
