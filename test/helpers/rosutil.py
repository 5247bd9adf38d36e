"""Helpers for tests that use ROS: private domain ids, child-process environments, spinning.

Imported as ``helpers.rosutil`` (``test/`` is on the import path through ``pyproject.toml``);
``conftest.py`` itself only defines fixtures on top of these.
"""

from __future__ import annotations

import itertools
import os
import subprocess
import sys
import threading
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

REPO = Path(__file__).resolve().parents[2]

_BASE = int(os.environ.get('ROS_DOMAIN_ID', str(os.getpid() % 90 + 1)))
_domains = itertools.count()
#: the ids the tests hand out: 1..68, below the runner's lease pool (--domain-pool, default 70-100),
#: so a test's forced domain never meets a run that leased its own; split between the parallel
#: workers of ``pytest -n N`` (pytest-xdist sets PYTEST_XDIST_WORKER=gw<i>, PYTEST_XDIST_WORKER_COUNT)
TEST_DOMAINS = 68
_WORKER = int(os.environ.get('PYTEST_XDIST_WORKER', 'gw0')[2:] or 0)
_WORKERS = int(os.environ.get('PYTEST_XDIST_WORKER_COUNT', '1'))


def next_domain_id() -> int:
    """A domain id no other test of this run uses at the same time (1..68, each parallel worker its
    own residue class; CI runs in a private netns anyway)."""
    per_worker = TEST_DOMAINS // _WORKERS
    return (_BASE + next(_domains)) % per_worker * _WORKERS + _WORKER + 1


def subprocess_env(domain: int) -> dict[str, str]:
    """Environment for a child process that creates ROS nodes."""
    env = os.environ.copy()
    env['ROS_DOMAIN_ID'] = str(domain)
    env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    env.pop('ROS_STATIC_PEERS', None)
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


RUNNER = (sys.executable, '-m', 'closed_chain_sim.runtime.runner')


def run_runner(args: list[str], domain: int, timeout: float = 180.0) -> subprocess.CompletedProcess[str]:
    """Run the runner's command line to its end (output captured as text)."""
    return subprocess.run([*RUNNER, *args], env=subprocess_env(domain), capture_output=True, text=True,
                          timeout=timeout, check=False)


class RunnerProcess:
    """The runner's command line in a child process; its output (stderr merged) read by a thread."""

    def __init__(self, args: list[str], domain: int, command: tuple[str, ...] = RUNNER) -> None:
        self.proc = subprocess.Popen([*command, *args], env=subprocess_env(domain), stdout=subprocess.PIPE,
                                     stderr=subprocess.STDOUT, text=True)
        self.lines: list[str] = []
        self._new = threading.Condition()
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()

    def _read(self) -> None:
        assert self.proc.stdout is not None
        for line in self.proc.stdout:
            with self._new:
                self.lines.append(line)
                self._new.notify_all()
        with self._new:
            self.lines.append('')  # end of output
            self._new.notify_all()

    def wait_for(self, pattern: str, nth: int = 1, timeout: float = 120.0) -> str:
        """The ``nth`` output line containing ``pattern`` (waits for it; the timeout is a safety net).

        Raises:
            AssertionError: the output ended or ``timeout`` passed without such a line.
        """
        deadline = time.monotonic() + timeout
        with self._new:
            while True:
                found = [line for line in self.lines if pattern in line]
                if len(found) >= nth:
                    return found[nth - 1]
                if self.lines[-1:] == [''] or not self._new.wait(max(0.0, deadline - time.monotonic())):
                    msg = f'{pattern!r} not seen; output:\n{self.output()}'
                    raise AssertionError(msg)

    def finish(self, timeout: float = 120.0) -> tuple[int, str]:
        """Wait for the exit; (exit code, whole output)."""
        code = self.proc.wait(timeout=timeout)
        self._reader.join(timeout=10)
        return code, self.output()

    def output(self) -> str:
        """The output so far."""
        return ''.join(self.lines)

    def kill(self) -> None:
        """Make sure the process is gone (test clean-up)."""
        if self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait(timeout=30)
