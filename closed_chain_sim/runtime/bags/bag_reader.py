"""Read a rosbag2 bag (ours or any other with known or embedded types): CDR bytes or rclpy messages.

Types are decoded from the definitions embedded in the bag (rosbags' ``AnyReader``); rclpy
messages are decoded from the CDR bytes by rclpy itself, so the interface package of each type must
be on the Python path.  ``read_bag`` and ``read_serialized`` let the readers' errors through (a
library does not convert them); ``check_bag`` turns every way a path can fail to be a readable bag
into one message naming the path, for the command-line tools.
"""

from __future__ import annotations

from collections.abc import Generator, Iterator
from pathlib import Path
from typing import Any, NamedTuple

from rclpy.serialization import deserialize_message
from rosbags.highlevel import AnyReader, AnyReaderError
from rosbags.rosbag2 import ReaderError

from ..wire.convert import rclpy_type
from .bag_paths import METADATA, BagPathError, recover_hint, starts_as_mcap, storage_file, unfinished_reason


class BagRecord(NamedTuple):
    """One message of a bag."""

    topic: str
    typename: str
    t_ns: int       # bag timestamp [ns]
    msg: Any        # rclpy message


class SerializedRecord(NamedTuple):
    """One message of a bag as stored: CDR bytes."""

    topic: str
    typename: str
    t_ns: int       # bag timestamp [ns]
    data: bytes


def read_serialized(path: Path | str, topics: list[str] | None = None) -> Generator[SerializedRecord]:
    """Yield the bag's messages in timestamp order as stored (CDR bytes)."""
    with AnyReader([Path(path)]) as reader:
        conns = [c for c in reader.connections if not topics or c.topic in topics]
        for conn, t_ns, raw in reader.messages(connections=conns):
            yield SerializedRecord(conn.topic, conn.msgtype, t_ns, bytes(raw))


def read_bag(path: Path | str, topics: list[str] | None = None) -> Iterator[BagRecord]:
    """Yield the bag's messages in timestamp order, decoded to rclpy messages."""
    for rec in read_serialized(path, topics):
        yield BagRecord(rec.topic, rec.typename, rec.t_ns, deserialize_message(rec.data, rclpy_type(rec.typename)))


def bag_topics(path: Path | str) -> dict[str, str]:
    """Topic -> type name of every connection in the bag."""
    with AnyReader([Path(path)]) as reader:
        return {c.topic: c.msgtype for c in reader.connections}


# What the readers raise on a path that is not a readable bag (missing or garbled files, bad YAML).
READ_ERRORS = (AnyReaderError, ReaderError, OSError, ValueError, KeyError, TypeError)


def check_bag(path: Path | str) -> dict[str, str]:
    """Open the bag at ``path`` once and return its topics (topic -> type name).

    Raises:
        BagPathError: ``path`` is missing, an empty or foreign directory, a half-written bag (the
            message says how to recover it), or a bag the readers refuse (truncated, garbled).
    """
    path = Path(path)
    if not path.exists():
        raise BagPathError(path, 'no such bag')
    if path.is_dir():
        reason = unfinished_reason(path)
        if reason is not None:
            raise BagPathError(path, reason)
        if not any(path.iterdir()):
            raise BagPathError(path, 'an empty directory, not a bag')
        if not (path / METADATA).exists():
            raise BagPathError(path, f'not a bag (no {METADATA})')
    try:
        return bag_topics(path)
    except READ_ERRORS as err:
        mcap = storage_file(path) if path.is_dir() else None
        hint = f'; if it was cut short, {recover_hint(path)}' if mcap is not None and starts_as_mcap(mcap) else ''
        raise BagPathError(path, f'not a readable bag: {err}{hint}') from None
