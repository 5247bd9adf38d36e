"""A rosbag2 bag written with rosbags from rclpy messages (no ROS bag tooling needed)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.rosbag2.writer import Connection

from .convert import serialize
from .qos import GRAPH_QOS, bag_qos
from .typestore import suite_typestore

STORAGES = {'mcap': StoragePlugin.MCAP, 'sqlite3': StoragePlugin.SQLITE3}


class BagWriter:
    """Opens ``path`` as a version-9 rosbag2 bag; ``write`` serialises from field values.

    Raises:
        ValueError: unknown storage (the valid names are listed).
        rosbags.rosbag2.WriterError: ``path`` exists already (rosbags does not overwrite).
    """

    def __init__(self, path: Path | str, storage: str = 'mcap') -> None:
        if storage not in STORAGES:
            msg = f'storage = {storage!r}: expected one of {sorted(STORAGES)}'
            raise ValueError(msg)
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.store = suite_typestore()
        self._writer = Writer(self.path, version=9, storage_plugin=STORAGES[storage])
        self._writer.open()
        self._connections: dict[str, tuple[Connection, str]] = {}
        self.counts: dict[str, int] = {}
        self.closed = False

    def add_topic(self, topic: str, typename: str) -> None:
        """Declare ``topic`` of type ``'pkg/msg/Name'`` (its definition goes into the bag)."""
        if topic in self._connections:
            return
        conn = self._writer.add_connection(topic, typename, typestore=self.store,
                                           offered_qos_profiles=[bag_qos(GRAPH_QOS)])
        self._connections[topic] = (conn, typename)
        self.counts[topic] = 0

    def write(self, topic: str, msg: Any, t_ns: int) -> None:
        """Append the rclpy message ``msg`` at sim time ``t_ns``."""
        conn, typename = self._connections[topic]
        self._writer.write(conn, t_ns, serialize(self.store, msg, typename))
        self.counts[topic] += 1

    def close(self) -> dict[str, int]:
        """Finish the bag (metadata.yaml) once; return the per-topic message counts."""
        if not self.closed:
            self.closed = True
            self._writer.close()
        return dict(self.counts)
