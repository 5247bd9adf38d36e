"""Test-suite set-up: DDS stays on this machine; every ROS test gets its own domain and context."""

from __future__ import annotations

import itertools
import os
import sys
from collections.abc import Iterator
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))
os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')  # hard rule: loopback only
os.environ.setdefault('MPLBACKEND', 'Agg')

_BASE = int(os.environ.get('ROS_DOMAIN_ID', str(os.getpid() % 90 + 1)))
_domains = itertools.count()


def next_domain_id() -> int:
    """A domain id no other test of this run uses (1..100; CI runs in a private netns anyway)."""
    return (_BASE + next(_domains)) % 100 + 1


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


def subprocess_env(domain: int) -> dict[str, str]:
    """Environment for a child process that creates ROS nodes."""
    env = os.environ.copy()
    env['ROS_DOMAIN_ID'] = str(domain)
    env.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    env['PYTHONPATH'] = os.pathsep.join([str(REPO), env.get('PYTHONPATH', '')])
    return env
