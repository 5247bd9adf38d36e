"""Helpers for tests that use ROS: private domain ids, child-process environments, spinning.

Imported as ``rosutil`` (``test/`` is on ``sys.path`` through the test-suite root ``conftest.py``);
``conftest.py`` itself only defines fixtures on top of these.
"""

from __future__ import annotations

import itertools
import os
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

REPO = Path(__file__).resolve().parents[1]

_BASE = int(os.environ.get('ROS_DOMAIN_ID', str(os.getpid() % 90 + 1)))
_domains = itertools.count()


def next_domain_id() -> int:
    """A domain id no other test of this run uses (1..100; CI runs in a private netns anyway)."""
    return (_BASE + next(_domains)) % 100 + 1


def subprocess_env(domain: int) -> dict[str, str]:
    """Environment for a child process that creates ROS nodes."""
    env = os.environ.copy()
    env['ROS_DOMAIN_ID'] = str(domain)
    env.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    env['PYTHONPATH'] = os.pathsep.join([str(REPO), env.get('PYTHONPATH', '')])
    return env


def spin_until(executor: Any, done: Callable[[], bool], timeout: float = 30.0) -> None:
    """Spin ``executor`` until ``done()``; the wall timeout is a safety net, not test logic."""
    deadline = time.monotonic() + timeout
    while not done():
        if time.monotonic() > deadline:
            msg = f'condition not reached within {timeout} s'
            raise TimeoutError(msg)
        executor.spin_once(timeout_sec=0.01)
