"""Test-suite set-up: DDS stays on this machine; every ROS test gets its own domain and context.

Helpers live in ``test/rosutil.py`` (import them from there, never from this file).
"""

from __future__ import annotations

import os
import sys
from collections.abc import Iterator
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))
os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'  # hard rule: loopback only, whatever the caller set
os.environ.pop('ROS_STATIC_PEERS', None)
os.environ.setdefault('MPLBACKEND', 'Agg')

from rosutil import next_domain_id  # noqa: E402  (test/ is on sys.path: this file's folder)


@pytest.fixture
def domain_id() -> int:
    """A fresh ROS domain id for one test."""
    return next_domain_id()


@pytest.fixture
def ros_context(domain_id: int) -> Iterator[object]:
    """An initialised rclpy Context on a private domain, shut down after the test."""
    import rclpy
    from rclpy.context import Context

    ctx = Context()
    rclpy.init(context=ctx, domain_id=domain_id)
    try:
        yield ctx
    finally:
        rclpy.try_shutdown(context=ctx)
