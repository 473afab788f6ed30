#!/usr/bin/env python3
"""Independent reader of a gelcrawl MCAP recording, using the PyPI `mcap` package.

Checks that the file has its summary and zstd chunks, the four topics with the message counts
expected from the metadata (duration, sample interval, cycles), that every JSON payload parses,
that log times never decrease, and that the scenario metadata and attachment are present.

Usage: check_mcap.py FILE.mcap
"""

import json
import math
import sys

from mcap.reader import make_reader

TOPICS = {
    "/crawler/state": "gelcrawl.State",
    "/crawler/profile": "gelcrawl.Profile",
    "/crawler/scene": "foxglove.SceneUpdate",
    "/crawler/log": "foxglove.Log",
}


def fail(msg):
    print(f"check_mcap: FAIL: {msg}")
    sys.exit(1)


def main(path):
    with open(path, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        if summary is None:
            fail("no summary section")
        if not summary.chunk_indexes:
            fail("no chunk indexes")
        compressions = {c.compression for c in summary.chunk_indexes}
        if compressions != {"zstd"}:
            fail(f"chunks are not all zstd-compressed: {compressions}")
        meta = {}
        for m in reader.iter_metadata():
            if m.name == "gelcrawl":
                meta = dict(m.metadata)
        for key in ("gelcrawl_version", "command_line", "resolved_scenario", "duration_s",
                    "sample_interval_s", "cycles", "time_scale"):
            if key not in meta:
                fail(f"metadata has no {key}")
        attachments = list(reader.iter_attachments())
        if len(attachments) != 1 or not attachments[0].data:
            fail("expected one non-empty scenario attachment")

        counts = {t: 0 for t in TOPICS}
        cycle_ends = 0
        last_time = -1
        for schema, channel, message in reader.iter_messages(log_time_order=False):
            if channel.topic not in TOPICS:
                fail(f"unexpected topic {channel.topic}")
            if schema.name != TOPICS[channel.topic] or schema.encoding != "jsonschema":
                fail(f"{channel.topic} has schema {schema.name} ({schema.encoding})")
            if channel.message_encoding != "json":
                fail(f"{channel.topic} is not JSON-encoded")
            payload = json.loads(message.data)
            if message.log_time < last_time:
                fail(f"log time goes back at {channel.topic}")
            last_time = message.log_time
            counts[channel.topic] += 1
            if channel.topic == "/crawler/state" and payload["record"] == "cycle_end":
                cycle_ends += 1

    duration = float(meta["duration_s"])
    interval = float(meta["sample_interval_s"])
    cycles = int(meta["cycles"])
    samples = math.floor(duration / interval * (1 + 1e-12)) + 1
    expected = {
        "/crawler/state": samples + cycles,
        "/crawler/profile": samples,
        "/crawler/scene": samples,
        "/crawler/log": 3 * cycles,
    }
    if counts != expected:
        fail(f"message counts {counts}, expected {expected}")
    if cycle_ends != cycles:
        fail(f"{cycle_ends} cycle-end states for {cycles} cycles")
    stats = summary.statistics
    if stats is None or stats.message_count != sum(counts.values()):
        fail("statistics record missing or disagrees with the messages")
    print(f"check_mcap: ok: {path}: " + ", ".join(f"{n} {t}" for t, n in counts.items()))


if __name__ == "__main__":
    if len(sys.argv) != 2:
        print(__doc__)
        sys.exit(2)
    main(sys.argv[1])
