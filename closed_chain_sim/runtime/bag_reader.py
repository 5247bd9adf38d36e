"""Read a rosbag2 bag (ours or any other with known or embedded types) into rclpy messages."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path
from typing import Any, NamedTuple

from rosbags.highlevel import AnyReader

from .convert import from_bag_message
from .typestore import suite_typestore


class BagRecord(NamedTuple):
    """One message of a bag."""

    topic: str
    typename: str
    t_ns: int       # bag timestamp [ns]
    msg: Any        # rclpy message


def read_bag(path: Path | str, topics: list[str] | None = None) -> Iterator[BagRecord]:
    """Yield the bag's messages in timestamp order, converted to rclpy messages.

    Types are decoded from the definitions embedded in the bag (``AnyReader``); the conversion to
    rclpy needs the interface package of each type on the Python path.
    """
    store = suite_typestore()
    with AnyReader([Path(path)]) as reader:
        conns = [c for c in reader.connections if not topics or c.topic in topics]
        for conn, t_ns, raw in reader.messages(connections=conns):
            bag_msg = reader.deserialize(raw, conn.msgtype)
            yield BagRecord(conn.topic, conn.msgtype, t_ns,
                            from_bag_message(store, bag_msg, conn.msgtype))


def bag_topics(path: Path | str) -> dict[str, str]:
    """Topic -> type name of every connection in the bag."""
    with AnyReader([Path(path)]) as reader:
        return {c.topic: c.msgtype for c in reader.connections}
