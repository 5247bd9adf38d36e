"""Small helpers for tests that spin real rclpy executors."""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any


def spin_until(executor: Any, done: Callable[[], bool], timeout: float = 30.0) -> None:
    """Spin ``executor`` until ``done()``; the wall timeout is a safety net, not test logic."""
    deadline = time.monotonic() + timeout
    while not done():
        if time.monotonic() > deadline:
            msg = f'condition not reached within {timeout} s'
            raise TimeoutError(msg)
        executor.spin_once(timeout_sec=0.01)
