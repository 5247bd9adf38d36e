"""A rosbag2 bag (version 9) written as it goes, from CDR bytes or from rclpy messages.

MCAP (the default, rosbag2's own) goes through the official ``mcap`` writer in the layout of
rosbag2's MCAP storage: profile ``ros2``, one ``ros2msg`` schema per type, ``cdr`` channels whose
metadata carry the offered QoS and the RIHS01 type hash, a ``rosbag2`` metadata record and, on
close, the summary and ``metadata.yaml``.  The bag is crash-safe: the file header is on disk at
once, and the chunk in progress goes to disk whenever it spans ``chunk_span`` of log time or
reaches ``chunk_size`` bytes, so a killed recording loses at most that much;
``closed_chain_sim.runtime.bags.bag_recover`` rebuilds the summary and ``metadata.yaml`` from what is on
disk (docs/decisions/reliability-bag-crash-safety.md).  sqlite3 goes through rosbags' writer, which commits
only on close: not crash-safe.

A full disk ends the bag cleanly (:mod:`.bag_stream`): the first failed write is finished with the
space of a reserve kept in the bag folder, :attr:`BagWriter.error` says so, and the recorder stops.
With ``max_size`` / ``max_duration`` an MCAP bag is split as ``ros2 bag record --max-bag-size /
--max-bag-duration`` does: ``<name>_0.mcap``, ``<name>_1.mcap``, ... each a whole MCAP file with its
own summary (readable alone), ``metadata.yaml`` listing them all (the set reads as one bag). A part
is closed at the first message past the bound (in arrival order, as rosbag2: a late message of an
earlier time lands in the part open then): its size is checked when a chunk goes to disk, so a
part exceeds ``max_size`` by up to one chunk; its duration counts from its first message.
"""

from __future__ import annotations

import fcntl
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml
from mcap.writer import CompressionType
from mcap.writer import Writer as McapWriter
from rclpy.qos import QoSProfile
from rosbags.rosbag2 import StoragePlugin
from rosbags.rosbag2 import Writer as RosbagsWriter
from rosbags.rosbag2.metadata import dump_qos_v9

from closed_chain_sim.core.validate import check_choice
from closed_chain_sim.spec.execution import STORAGES

from ..nodes.qos import GRAPH_QOS, bag_qos
from ..wire.convert import serialize
from ..wire.typestore import suite_typestore
from .bag_paths import METADATA, check_new_bag
from .bag_stream import BagWriteError, GuardedStream, SpaceReserve

COMPRESSIONS = {'none': CompressionType.NONE, 'zstd': CompressionType.ZSTD, 'lz4': CompressionType.LZ4}
CHUNK_SPAN = 0.5        # [s] of log time per MCAP chunk at most: the crash-safety window
CHUNK_SIZE = 3 << 20    # [bytes] per MCAP chunk at most (uncompressed): < the disk-full reserve (the span ends most)
COMPRESSION = 'none'  # rosbag2's default too; zstd/lz4 halve the size at 1/3 and 1/2 of the write speed
ROS_DISTRO = 'jazzy'
LIBRARY = 'closed_chain_sim bag_writer (mcap)'


@dataclass
class TopicInfo:
    """One topic of a bag, as ``metadata.yaml`` describes it."""

    name: str
    typename: str
    digest: str                   # RIHS01 type hash
    qos: list[dict[str, Any]]     # offered QoS profiles, rosbag2 v9 form
    count: int = 0


@dataclass
class BagSpan:
    """Log-time range [ns] of the messages written so far."""

    start: int = 2**63 - 1
    end: int = 0

    def add(self, t_ns: int) -> None:
        """Widen the range to include ``t_ns``."""
        if t_ns < self.start:
            self.start = t_ns
        if t_ns > self.end:
            self.end = t_ns


@dataclass
class PartInfo:
    """One storage file of a bag: its name, log-time span and message count."""

    name: str
    span: BagSpan = field(default_factory=BagSpan)
    count: int = 0
    counts: dict[str, int] = field(default_factory=dict)  # per topic
    first_ns: int | None = None   # log time of the first message written (the duration bound counts from it)

    def entry(self) -> dict[str, Any]:
        """The file's entry of ``metadata.yaml``."""
        start = self.span.start if self.count else 0
        duration = max(0, self.span.end - self.span.start) if self.count else 0
        return {'path': self.name, 'starting_time': {'nanoseconds_since_epoch': start},
                'duration': {'nanoseconds': duration}, 'message_count': self.count}


def bag_info(file_name: str, topics: Iterable[TopicInfo], span: BagSpan, *, storage: str,
             parts: Sequence[PartInfo] = (), custom_data: dict[str, str] | None = None) -> dict[str, Any]:
    """The ``rosbag2_bagfile_information`` of a version-9 bag (rosbag2's format): one file
    ``file_name``, or the storage files ``parts`` of a split bag."""
    topics = list(topics)
    count = sum(t.count for t in topics)
    start = span.start if count else 0
    duration = max(0, span.end - span.start) if count else 0
    files = [p.entry() for p in parts] if parts else [PartInfo(file_name, span, count).entry()]
    return {
        'version': 9,
        'storage_identifier': storage,
        'duration': {'nanoseconds': duration},
        'starting_time': {'nanoseconds_since_epoch': start},
        'message_count': count,
        'topics_with_message_count': [
            {'topic_metadata': {'name': t.name, 'type': t.typename, 'serialization_format': 'cdr',
                                'offered_qos_profiles': t.qos, 'type_description_hash': t.digest},
             'message_count': t.count}
            for t in topics],
        'compression_format': '',
        'compression_mode': '',
        'relative_file_paths': [f['path'] for f in files],
        'files': files,
        'custom_data': custom_data or None,
        'ros_distro': ROS_DISTRO,
    }


def write_metadata(bag_dir: Path, info: dict[str, Any]) -> None:
    """Write ``metadata.yaml`` atomically (a reader never sees half of it)."""
    tmp = bag_dir / f'.{METADATA}.tmp'
    tmp.write_text(yaml.safe_dump({'rosbag2_bagfile_information': info}, sort_keys=False), encoding='utf-8')
    tmp.replace(bag_dir / METADATA)


class McapFile:
    """One MCAP storage file of a rosbag2 bag, written out chunk by chunk.

    Args:
        path: the ``.mcap`` file to create (must not exist).
        chunk_span_ns: a chunk is written out once it spans this much log time [ns] ...
        chunk_size: ... or holds this many bytes (uncompressed).
        compression: ``'none'``, ``'zstd'`` or ``'lz4'`` (per chunk; MCAP readers decode all three).
        on_no_space: frees space after a write failed for want of it (:class:`.bag_stream.GuardedStream`).
    """

    def __init__(self, path: Path, chunk_span_ns: int, chunk_size: int, compression: str,
                 on_no_space: Callable[[], bool] = lambda: False) -> None:
        self.path = path
        self.chunk_span_ns = chunk_span_ns
        raw = path.open('xb', buffering=0)
        fcntl.flock(raw, fcntl.LOCK_EX | fcntl.LOCK_NB)  # see bag_paths.being_written()
        self._file = GuardedStream(raw, on_no_space)  # unbuffered: the header is on disk at once
        # the writer needs only write() and tell() of its stream (its stub asks for an IO)
        self._mcap = McapWriter(self._file, chunk_size=chunk_size,  # type: ignore[arg-type]
                                compression=COMPRESSIONS[compression])
        self._mcap.start(profile='ros2', library=LIBRARY)
        self._schemas: dict[str, int] = {}
        self._flush_at = -(2**63)  # the first message goes out at once, with its schema and channel

    def add_channel(self, topic: str, typename: str, msgdef: str, metadata: dict[str, str]) -> int:
        """Register ``topic`` (and its type's schema once); return the channel id."""
        if typename not in self._schemas:
            self._schemas[typename] = self._mcap.register_schema(typename, 'ros2msg', msgdef.encode())
        return self._mcap.register_channel(topic, 'cdr', self._schemas[typename], metadata)

    @property
    def error(self) -> OSError | None:
        """The first write that failed (then finished with the reserve's space), or None."""
        return self._file.error

    def size(self) -> int:
        """Bytes on disk so far."""
        return self._file.tell()

    def write(self, channel_id: int, t_ns: int, data: bytes) -> None:
        """Append one message; write the chunk out once it spans ``chunk_span_ns``."""
        self._mcap.add_message(channel_id, t_ns, data, t_ns)
        if t_ns >= self._flush_at:
            self._mcap.flush()  # chunk and its message index to the file: a killed process keeps them
            self._flush_at = t_ns + self.chunk_span_ns

    def finish(self, info: dict[str, Any]) -> None:
        """Write the ``rosbag2`` metadata record, the summary and the footer; close the file."""
        self._mcap.add_metadata('rosbag2', {'serialized_metadata': yaml.safe_dump(info, sort_keys=False),
                                            'ros_distro': ROS_DISTRO})
        self._mcap.finish()
        self._file.close()

    def abandon(self) -> None:
        """Close the file as it is (after a write that failed for good: ``bag_recover`` rebuilds it)."""
        self._file.close()


def channel_metadata(qos: list[dict[str, Any]], digest: str) -> dict[str, str]:
    """Channel metadata as rosbag2's MCAP storage writes it."""
    return {'offered_qos_profiles': yaml.safe_dump(qos, sort_keys=False), 'topic_type_hash': digest}


class BagWriter:
    """Creates the bag directory ``path`` and writes messages to it; ``close`` finishes it.

    Args:
        path: bag directory to create; its parent must exist (``bag_paths.check_new_bag``).
        storage: ``'mcap'`` (crash-safe, see the module docstring) or ``'sqlite3'``.
        chunk_span: MCAP: [s] of log time per chunk at most (the crash-safety window).
        chunk_size: MCAP: bytes per chunk at most.
        compression: MCAP chunk compression: ``'zstd'``, ``'lz4'`` or ``'none'``.
        max_size: MCAP: [bytes] per storage file before the next one is started (0: one file).
        max_duration: MCAP: [s] of log time per storage file (0: one file).
        custom_data: ``metadata.yaml``'s ``custom_data`` (e.g. the run's ROS domain).

    Raises:
        ValueError: unknown storage or compression, or a chunk bound <= 0 (the valid values named).
        BagPathError: the path exists or its parent is unusable (``bag_paths.check_new_bag``).
        OSError: the file system refused (not converted), e.g. no room for the space reserve.
    """

    def __init__(self, path: Path | str, storage: str = 'mcap', *, chunk_span: float = CHUNK_SPAN,
                 chunk_size: int = CHUNK_SIZE, compression: str = COMPRESSION, max_size: int = 0,
                 max_duration: float = 0.0, custom_data: dict[str, str] | None = None) -> None:
        check_choice('storage', storage, STORAGES)
        check_choice('compression', compression, COMPRESSIONS)
        if not (chunk_span > 0.0) or not (chunk_size > 0):
            msg = f'chunk_span = {chunk_span!r} s, chunk_size = {chunk_size!r} bytes: both must be > 0'
            raise ValueError(msg)
        if not (max_size >= 0) or not (max_duration >= 0.0):
            msg = f'max_bag_size = {max_size!r} B, max_bag_duration = {max_duration!r} s: both must be >= 0'
            raise ValueError(msg)
        self.path = Path(path)
        check_new_bag(self.path)
        self.storage = storage
        self.store = suite_typestore()
        self.topics: dict[str, TopicInfo] = {}
        self.counts: dict[str, int] = {}
        self.span = BagSpan()
        self.closed = False
        self.custom_data = dict(custom_data or {})
        self.broken: BagWriteError | None = None  # a write failed for good: the file ends as it is
        self._ids: dict[str, Any] = {}   # topic -> MCAP channel id or rosbags connection
        self._channels: dict[str, tuple[str, str, dict[str, str]]] = {}  # topic -> MCAP channel args
        self._mcap: McapFile | None = None
        self._rosbags: RosbagsWriter | None = None
        self._chunk = (round(chunk_span * 1e9), int(chunk_size), compression)
        self._max_size, self._max_ns = int(max_size), round(max_duration * 1e9)
        self.split = storage == 'mcap' and (self._max_size > 0 or self._max_ns > 0)
        self.parts: list[PartInfo] = []
        self._errors: list[OSError] = []   # the failed writes of the closed parts
        if storage == 'mcap':
            self.path.mkdir()
            try:
                self.reserve: SpaceReserve | None = SpaceReserve(self.path)
            except OSError:
                self.path.rmdir()
                raise
            self._open_part()
        else:
            self.reserve = None
            self._rosbags = RosbagsWriter(self.path, version=9, storage_plugin=StoragePlugin.SQLITE3)
            self._rosbags.open()

    def _open_part(self) -> None:
        """Start the next MCAP storage file, with every channel so far."""
        name = f'{self.path.name}_{len(self.parts)}.mcap' if self.split else f'{self.path.name}.mcap'
        span_ns, size, compression = self._chunk
        reserve = self.reserve
        self._mcap = McapFile(self.path / name, span_ns, size, compression,
                              on_no_space=reserve.release if reserve is not None else lambda: False)
        self.parts.append(PartInfo(name))
        for topic, (typename, msgdef, metadata) in self._channels.items():
            self._ids[topic] = self._mcap.add_channel(topic, typename, msgdef, metadata)

    @property
    def error(self) -> OSError | None:
        """The first write that failed (the bag was finished with the reserve's space, or, with
        :attr:`broken`, ends as it is), or None: a bag with an error must not grow."""
        if self.broken is not None:
            return self.broken
        errors = [*self._errors, *([self._mcap.error] if self._mcap and self._mcap.error else [])]
        return errors[0] if errors else None

    def add_topic(self, topic: str, typename: str, offered_qos: Sequence[QoSProfile] = (GRAPH_QOS,)) -> None:
        """Declare ``topic`` of type ``'pkg/msg/Name'`` (its definition goes into the bag) and the
        QoS profiles its publishers offer."""
        if topic in self.topics:
            return
        offered = [bag_qos(q) for q in offered_qos]
        digest = self.store.hash_rihs01(typename)
        info = TopicInfo(topic, typename, digest, [dict(q) for q in dump_qos_v9(offered)])
        if self._mcap is not None:
            msgdef, _ = self.store.generate_msgdef(typename, ros_version=2)
            self._channels[topic] = (typename, msgdef, channel_metadata(info.qos, digest))
            self._ids[topic] = self._mcap.add_channel(topic, typename, msgdef, self._channels[topic][2])
        else:
            assert self._rosbags is not None
            self._ids[topic] = self._rosbags.add_connection(topic, typename, typestore=self.store,
                                                            offered_qos_profiles=offered)
        self.topics[topic] = info
        self.counts[topic] = 0

    def write_serialized(self, topic: str, data: bytes, t_ns: int) -> None:
        """Append CDR bytes (as the middleware delivered them) at log time ``t_ns``.

        Raises:
            BagWriteError: the write failed even after the reserve was given back (the bag is
                :attr:`broken`: ``close`` leaves the file as it is, for ``bag_recover``).
        """
        if self._mcap is not None:
            part = self.parts[-1]
            if self.split and part.count and (
                    (self._max_size and self._mcap.size() >= self._max_size)
                    or (self._max_ns and part.first_ns is not None and t_ns - part.first_ns >= self._max_ns)):
                self._close_part()
                self._open_part()
                part = self.parts[-1]
            try:
                self._mcap.write(self._ids[topic], t_ns, data)
            except BagWriteError as err:
                self.broken = err
                raise
            if part.first_ns is None:
                part.first_ns = t_ns
            part.count += 1
            part.counts[topic] = part.counts.get(topic, 0) + 1
            part.span.add(t_ns)
        else:
            assert self._rosbags is not None
            self._rosbags.write(self._ids[topic], t_ns, data)
        self.counts[topic] += 1
        self.span.add(t_ns)

    def write(self, topic: str, msg: Any, t_ns: int) -> None:
        """Append the rclpy message ``msg``, serialised from its field values (exact CDR)."""
        self.write_serialized(topic, serialize(self.store, msg, self.topics[topic].typename), t_ns)

    def _close_part(self) -> None:
        """Finish the current MCAP file (its own summary: a part is readable alone)."""
        assert self._mcap is not None
        part = self.parts[-1]
        topics = [TopicInfo(t.name, t.typename, t.digest, t.qos, part.counts.get(t.name, 0))
                  for t in self.topics.values()]
        self._mcap.finish(bag_info(part.name, topics, part.span, storage='mcap', custom_data=self.custom_data))
        if self._mcap.error is not None:
            self._errors.append(self._mcap.error)

    def close(self) -> dict[str, int]:
        """Finish the bag (summary, ``metadata.yaml``) once; return the per-topic message counts.

        A :attr:`broken` bag is closed as it is (no summary: ``bag_recover`` rebuilds it)."""
        if not self.closed:
            self.closed = True
            for topic, n in self.counts.items():
                self.topics[topic].count = n
            if self._mcap is not None:
                if self.broken is not None:
                    self._mcap.abandon()
                    if self.reserve is not None:
                        self.reserve.release()
                    return dict(self.counts)
                self._close_part()
                info = bag_info(self.parts[0].name, self.topics.values(), self.span, storage='mcap',
                                parts=self.parts if self.split else (), custom_data=self.custom_data)
                write_metadata(self.path, info)
                if self.reserve is not None:
                    self.reserve.release()
            else:
                assert self._rosbags is not None
                self._rosbags.close()
        return dict(self.counts)
