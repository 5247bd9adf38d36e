"""The ``main()`` shared by every robot node executable (``ros2 run closed_chain_sim <node>``)."""

from __future__ import annotations

import sys

import rclpy
from rclpy.executors import ExternalShutdownException

from closed_chain_sim.core.errors import ClosedChainError

from .env import ensure_local_dds


def run_node(node_class: type, args: list[str] | None = None) -> int:
    """Create ``node_class``, spin until Ctrl-C/SIGTERM; a bad parameter exits with code 2."""
    ensure_local_dds()
    rclpy.init(args=args)
    try:
        node = node_class()
    except (ClosedChainError, ValueError) as err:
        print(f'{node_class.NODE_NAME}: error: {err}', file=sys.stderr)
        rclpy.try_shutdown()
        return 2
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    return 0
