"""Report a node's state on ``/diagnostics``: its errors as they happen, and a periodic OK.

The OK status (level ``OK`` = 0) follows the node's own output, on sim time: the first stamped
message a node publishes at or after each multiple of ``ok_period`` (1 s by default) is followed
by one OK status stamped like that message. It is therefore deterministic (a function of the
output stamps), silent while a node produces nothing (a stopped plant reports only its errors),
and independent of the wall clock.
"""

from __future__ import annotations

from typing import Any

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.node import Node

from ..clock.ticks import NS_PER_S, stamp_ns
from .qos import GRAPH_QOS

LEVELS = {'ok': DiagnosticStatus.OK, 'warn': DiagnosticStatus.WARN, 'error': DiagnosticStatus.ERROR}
HARDWARE_ID = 'closed_chain_sim'


class DiagnosticsReporter:
    """Publishes ``diagnostic_msgs/DiagnosticArray`` for one node; counts the errors.

    Args:
        node: the reporting node (its fully qualified name names the status).
        ok_period: sim-time period of the OK status [s]; 0 disables it.
    """

    def __init__(self, node: Node, ok_period: float = 1.0) -> None:
        self.node = node
        self.pub = node.create_publisher(DiagnosticArray, '/diagnostics', GRAPH_QOS)
        self.errors = 0
        self.ok_period_ns = round(ok_period * NS_PER_S)
        self._next_ok_ns = 0 if self.ok_period_ns > 0 else None

    def error(self, message: str, stamp: Any, **values: Any) -> None:
        """Log ``message`` (throttled) and publish it as an ERROR status stamped ``stamp``."""
        self.errors += 1
        self.node.get_logger().error(message, throttle_duration_sec=1.0)
        self._publish(LEVELS['error'], message, stamp, values)

    def warn(self, message: str, stamp: Any, **values: Any) -> None:
        """Log ``message`` (throttled) and publish it as a WARN status stamped ``stamp`` (not a
        failed tick: the run goes on and counts it nowhere)."""
        self.node.get_logger().warn(message, throttle_duration_sec=1.0)
        self._publish(LEVELS['warn'], message, stamp, values)

    def output(self, stamp: Any) -> None:
        """The node published a message stamped ``stamp``: an OK status if a period has begun."""
        if self._next_ok_ns is None:
            return
        t_ns = stamp_ns(stamp)
        if t_ns >= self._next_ok_ns:
            self._next_ok_ns = (t_ns // self.ok_period_ns + 1) * self.ok_period_ns
            self._publish(LEVELS['ok'], 'ok', stamp, {'errors': self.errors})

    def _publish(self, level: bytes, message: str, stamp: Any, values: dict[str, Any]) -> None:
        status = DiagnosticStatus(
            level=level, name=self.node.get_fully_qualified_name(), message=message[:500],
            hardware_id=HARDWARE_ID, values=[KeyValue(key=k, value=str(v)) for k, v in values.items()])
        msg = DiagnosticArray(status=[status])
        msg.header.stamp = stamp
        self.pub.publish(msg)
