"""Test-suite set-up: DDS stays on this machine (with the suite's Fast DDS profiles); every ROS test
gets its own domain and context.

The repository and ``test/`` are on the import path through ``pyproject.toml``
(``[tool.pytest.ini_options] pythonpath``): helpers live in the package ``test/helpers``
(``from helpers.rosutil import next_domain_id``; never import them from this file).
"""

from __future__ import annotations

import os
from collections.abc import Iterator

import pytest
from helpers.rosutil import next_domain_id

from closed_chain_sim.runtime.nodes.env import force_local_dds

force_local_dds()  # hard rule: loopback only, whatever the caller set; the suite's DDS profiles before any node
os.environ.setdefault('MPLBACKEND', 'Agg')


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


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    """A test that takes a ROS domain (the ``domain_id`` or ``ros_context`` fixture) creates ROS
    nodes: it is marked ``ros`` (modules whose own fixtures run graphs say so themselves)."""
    for item in items:
        if {'domain_id', 'ros_context'} & set(getattr(item, 'fixturenames', ())):
            item.add_marker(pytest.mark.ros)
