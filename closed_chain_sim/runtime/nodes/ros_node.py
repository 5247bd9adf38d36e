"""rclpy's ``Node`` with the two methods the suite calls typed (rclpy leaves them unannotated), the
base of every node of the suite."""

from __future__ import annotations

from rclpy.impl.rcutils_logger import RcutilsLogger
from rclpy.node import Node

__all__ = ['RosNode']


class RosNode(Node):
    """A ``Node`` whose ``get_logger`` and ``destroy_node`` are typed."""

    def get_logger(self) -> RcutilsLogger:
        """The node's logger."""
        logger: RcutilsLogger = super().get_logger()  # type: ignore[no-untyped-call]  # rclpy: unannotated
        return logger

    def destroy_node(self) -> None:
        """Destroy the node and its entities."""
        super().destroy_node()  # type: ignore[no-untyped-call]  # rclpy: unannotated
