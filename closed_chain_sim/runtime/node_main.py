"""The ``main()`` shared by every robot node executable (``ros2 run closed_chain_sim <node>``)."""

from __future__ import annotations

import sys
import time

import rclpy
from rclpy.executors import ExternalShutdownException

from closed_chain_sim.core.errors import ClosedChainError

from .env import ensure_local_dds


def run_node(node_class: type, args: list[str] | None = None, *, until_done: bool = False,
             linger: float = 0.0) -> int:
    """Create ``node_class`` and spin it until Ctrl-C/SIGTERM (or, with ``until_done``, until its
    ``done`` attribute turns true, then ``linger`` more seconds so reliable writers hand over their
    last samples); destroying the node releases what it holds (e.g. closes a bag).  A bad
    parameter exits with code 2 and a message naming it.
    """
    ensure_local_dds()
    rclpy.init(args=args)
    try:
        node = node_class()
    except (ClosedChainError, ValueError) as err:
        name = getattr(node_class, 'NODE_NAME', node_class.__name__)
        print(f'{name}: error: {err}', file=sys.stderr)
        rclpy.try_shutdown()
        return 2
    try:
        if until_done:
            while rclpy.ok() and not node.done:
                rclpy.spin_once(node, timeout_sec=0.1)
            end = time.monotonic() + linger
            while rclpy.ok() and time.monotonic() < end:
                rclpy.spin_once(node, timeout_sec=0.05)
        else:
            rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    return 0
