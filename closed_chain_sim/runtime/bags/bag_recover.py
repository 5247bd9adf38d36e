"""Rebuild a bag whose recording was killed, like ``ros2 bag reindex``.

Usage::

    python -m closed_chain_sim.runtime.bags.bag_recover <bag_dir>
    ros2 run closed_chain_sim bag_recover <bag_dir>                 # the same, in a ROS 2 workspace

A recording killed mid-way (SIGKILL, power cut, out of memory) leaves an MCAP file without its
summary and no ``metadata.yaml``: readers refuse it.  The recorder writes its chunks to disk as it
goes (``chunk_span``), so the file holds every message up to the last chunk or so.  This command
reads the file record by record up to the first incomplete or damaged one, writes those messages
(with their schemas, channels, QoS and type hashes) to a fresh MCAP file with a summary and an
index, checks it, puts it in place of the damaged one, and writes ``metadata.yaml`` with the
counts.  A complete bag is left alone; a bag still being recorded is refused.

Exit codes: 0 recovered (or nothing to do), 2 not a recoverable bag (one line says why).
"""

from __future__ import annotations

import argparse
import struct
import sys
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml
import zstandard
from mcap.exceptions import McapError
from mcap.reader import make_reader
from mcap.records import Channel, Message, Schema
from mcap.stream_reader import StreamReader

from ..wire.typestore import suite_typestore
from .bag_paths import METADATA, BagPathError, being_written, starts_as_mcap
from .bag_reader import READ_ERRORS, bag_topics
from .bag_writer import (
    CHUNK_SIZE,
    CHUNK_SPAN,
    COMPRESSION,
    BagSpan,
    McapFile,
    TopicInfo,
    bag_info,
    channel_metadata,
    write_metadata,
)

# What a torn or damaged tail raises while it is parsed: the readable part ends there.
TAIL_ERRORS = (McapError, struct.error, ValueError, RuntimeError, zstandard.ZstdError)


@dataclass
class Recovery:
    """What ``recover`` did."""

    bag: Path
    counts: dict[str, int]    # messages per topic in the rebuilt bag
    start_ns: int             # log-time range of the rebuilt bag [ns]
    end_ns: int
    damaged_tail: bool        # the file ended in an incomplete or damaged record (the usual crash)
    rebuilt: bool             # False: the bag was complete already, nothing was written

    def summary(self) -> str:
        """One line for the command line."""
        if not self.rebuilt:
            return f'{self.bag}: a complete bag ({sum(self.counts.values())} messages): nothing to do'
        span = f'{self.start_ns * 1e-9:.3f} s to {self.end_ns * 1e-9:.3f} s' if self.counts else 'no messages'
        detail = ', '.join(f'{t}: {n}' for t, n in sorted(self.counts.items()))
        tail = '; an incomplete tail was dropped' if self.damaged_tail else ''
        return f'{self.bag}: recovered {sum(self.counts.values())} messages ({span}; {detail}){tail}'


def salvage(path: Path) -> Iterator[Schema | Channel | Message | None]:
    """The schema, channel and message records of an MCAP file in file order, up to its first
    incomplete or damaged record; a final ``None`` says the file ended in such a record."""
    with path.open('rb') as f:
        try:
            for record in StreamReader(f, validate_crcs=True, record_size_limit=path.stat().st_size).records:
                if isinstance(record, Schema | Channel | Message):
                    yield record
        except TAIL_ERRORS:
            yield None


def _topic_info(channel: Channel, schema: Schema) -> TopicInfo:
    """``metadata.yaml`` entry of a channel from what the file says (QoS, type hash), else the
    suite's typestore for the hash."""
    try:
        qos = yaml.safe_load(channel.metadata.get('offered_qos_profiles', '')) or []
    except yaml.YAMLError:
        qos = []
    digest = channel.metadata.get('topic_type_hash', '')
    if not digest:
        store = suite_typestore()
        digest = store.hash_rihs01(schema.name) if schema.name in store.fielddefs else ''
    return TopicInfo(channel.topic, schema.name, digest, qos if isinstance(qos, list) else [])


def _mcap_file(bag_dir: Path) -> Path:
    if not bag_dir.is_dir():
        raise BagPathError(bag_dir, 'no such bag directory' if not bag_dir.exists() else 'not a directory')
    files = sorted(bag_dir.glob('*.mcap'))
    if len(files) != 1:
        found = 'no .mcap file' if not files else f'{len(files)} .mcap files'
        raise BagPathError(bag_dir, f'{found}: only a one-file MCAP bag can be recovered')
    if being_written(files[0]):
        raise BagPathError(bag_dir, 'a recording is still writing this bag: stop it first')
    if not starts_as_mcap(files[0]):
        raise BagPathError(bag_dir, f'{files[0].name} is not an MCAP file: nothing to recover')
    return files[0]


def _complete(bag_dir: Path) -> dict[str, int] | None:
    """Per-topic counts of a bag that has its metadata and reads back, else None."""
    if not (bag_dir / METADATA).exists():
        return None
    try:
        bag_topics(bag_dir)
        info = yaml.safe_load((bag_dir / METADATA).read_text())['rosbag2_bagfile_information']
        return {t['topic_metadata']['name']: t['message_count'] for t in info['topics_with_message_count']}
    except READ_ERRORS:
        return None


def recover(bag_dir: Path | str, *, chunk_span: float = CHUNK_SPAN, chunk_size: int = CHUNK_SIZE,
            compression: str = COMPRESSION, force: bool = False) -> Recovery:
    """Rebuild the bag ``bag_dir`` from the readable part of its MCAP file (module docstring).

    Args:
        force: rebuild a bag that is complete already.

    Raises:
        BagPathError: not a directory, not exactly one ``.mcap`` file, not MCAP, or still being
            recorded.  The bag is not touched then.
    """
    bag_dir = Path(bag_dir)
    src = _mcap_file(bag_dir)
    counts = None if force else _complete(bag_dir)
    if counts is not None:
        return Recovery(bag_dir, counts, 0, 0, damaged_tail=False, rebuilt=False)
    tmp = bag_dir / f'.{src.name}.recovering'
    tmp.unlink(missing_ok=True)  # a recovery that was itself interrupted
    out = McapFile(tmp, round(chunk_span * 1e9), chunk_size, compression)
    schemas: dict[int, Schema] = {}
    channels: dict[int, tuple[int, TopicInfo]] = {}  # file channel id -> (new channel id, topic)
    span, damaged = BagSpan(), False
    for record in salvage(src):
        if record is None:
            damaged = True
        elif isinstance(record, Schema):
            schemas.setdefault(record.id, record)
        elif isinstance(record, Channel):
            if record.id not in channels and record.schema_id in schemas:
                schema = schemas[record.schema_id]
                topic = _topic_info(record, schema)
                new_id = out.add_channel(topic.name, topic.typename, schema.data.decode(),
                                         channel_metadata(topic.qos, topic.digest))
                channels[record.id] = (new_id, topic)
        elif record.channel_id in channels:
            new_id, topic = channels[record.channel_id]
            out.write(new_id, record.log_time, record.data)
            topic.count += 1
            span.add(record.log_time)
    topics = [topic for _, topic in channels.values()]
    info = bag_info(src.name, topics, span, storage='mcap')
    out.finish(info)
    _check_rebuilt(tmp, sum(t.count for t in topics))
    tmp.replace(src)
    write_metadata(bag_dir, info)
    return Recovery(bag_dir, {t.name: t.count for t in topics}, span.start if topics else 0, span.end,
                    damaged_tail=damaged, rebuilt=True)


def _check_rebuilt(path: Path, expected: int) -> None:
    """The rebuilt file reads back through its summary with every message (else it is not used)."""
    with path.open('rb') as f:
        summary: Any = make_reader(f).get_summary()
    got = summary.statistics.message_count if summary is not None and summary.statistics else -1
    if got != expected:
        path.unlink()
        msg = f'{path}: the rebuilt file reads back {got} messages, not {expected}: the bag is left as it was'
        raise RuntimeError(msg)


def main(argv: list[str] | None = None) -> int:
    """Command line: ``bag_recover <bag_dir> [--force]``."""
    parser = argparse.ArgumentParser(prog='bag_recover', description=__doc__.split('\n\n')[0])
    parser.add_argument('bag', help='bag directory (the output of a recording that was killed)')
    parser.add_argument('--force', action='store_true', help='rebuild a bag that is complete already')
    args = parser.parse_args(argv)
    try:
        result = recover(args.bag, force=args.force)
    except BagPathError as err:
        print(f'bag_recover: error: {err}', file=sys.stderr)
        return 2
    print(result.summary())
    return 0


if __name__ == '__main__':
    sys.exit(main())
