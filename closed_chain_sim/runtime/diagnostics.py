"""Report a node's problems on ``/diagnostics`` as well as in its log."""

from __future__ import annotations

from typing import Any

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.node import Node

from .qos import GRAPH_QOS

LEVELS = {'ok': DiagnosticStatus.OK, 'warn': DiagnosticStatus.WARN, 'error': DiagnosticStatus.ERROR}


class DiagnosticsReporter:
    """Publishes ``diagnostic_msgs/DiagnosticArray`` for one node; counts the errors."""

    def __init__(self, node: Node) -> None:
        self.node = node
        self.pub = node.create_publisher(DiagnosticArray, '/diagnostics', GRAPH_QOS)
        self.errors = 0

    def error(self, message: str, stamp: Any, **values: Any) -> None:
        """Log ``message`` (throttled) and publish it as an ERROR status stamped ``stamp``."""
        self.errors += 1
        self.node.get_logger().error(message, throttle_duration_sec=1.0)
        status = DiagnosticStatus(
            level=LEVELS['error'], name=self.node.get_fully_qualified_name(), message=message[:500],
            hardware_id='closed_chain_sim',
            values=[KeyValue(key=k, value=str(v)) for k, v in values.items()])
        msg = DiagnosticArray(status=[status])
        msg.header.stamp = stamp
        self.pub.publish(msg)
