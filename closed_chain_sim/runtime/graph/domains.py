"""ROS domain ids for runs: each graph run holds one id alone while it runs (run isolation).

An id is held by an exclusive ``flock`` on a file of its own in a folder of the system's temporary
directory, so concurrent graph runs (two ``run_graph`` commands, a sweep's workers, two sweeps,
several users of the machine) never share a domain, and an id is free again the moment its holder
exits, however it exits (the kernel drops the lock of a killed process).
docs/decisions/reliability-run-isolation.md says why a domain per run (and not namespaces or
DDS partitions).
"""

from __future__ import annotations

import contextlib
import fcntl
import os
import tempfile
import time
from collections.abc import Iterator
from pathlib import Path

from closed_chain_sim.core.errors import ParameterError

__all__ = ['DEFAULT_DOMAINS', 'domain_lease', 'format_domains', 'parse_domains']

#: the ids runs lease unless told (``--domain-pool``; ROS 2 domain ids 0..101 are safe on every
#: platform; 102..232 collide with Linux's ephemeral ports)
DEFAULT_DOMAINS = (70, 100)
LOCK_DIR = Path(tempfile.gettempdir()) / 'closed_chain_sim-ros-domains'


def parse_domains(text: str, option: str = '--domains') -> tuple[int, int]:
    """``'A-B'`` (or ``'A'``) -> the ids A..B (inclusive) as (A, B + 1).

    Raises:
        ParameterError: not two integers 0 <= A <= B <= 232 (naming ``option``).
    """
    a, sep, b = text.partition('-')
    try:
        lo, hi = int(a), int(b if sep else a)
    except ValueError:
        lo, hi = -1, -1
    if not 0 <= lo <= hi <= 232:
        msg = f'{option} {text!r}: expected A-B with 0 <= A <= B <= 232 (ROS domain ids)'
        raise ParameterError(msg)
    return lo, hi + 1


def format_domains(domains: tuple[int, int]) -> str:
    """(A, B + 1) -> ``'A-B'`` (what :func:`parse_domains` reads)."""
    return f'{domains[0]}-{domains[1] - 1}'


@contextlib.contextmanager
def domain_lease(domains: tuple[int, int], *, timeout: float = 600.0) -> Iterator[int]:
    """Hold a free id of ``range(*domains)`` until the block ends.

    Raises:
        TimeoutError: no id was free for ``timeout`` seconds (more graphs at once than ids).
    """
    LOCK_DIR.mkdir(parents=True, exist_ok=True)
    deadline = time.monotonic() + timeout
    while True:
        for domain in range(*domains):
            fd = os.open(LOCK_DIR / f'{domain}.lock', os.O_CREAT | os.O_RDWR, 0o666)
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                os.close(fd)
                continue
            try:
                yield domain
            finally:
                os.close(fd)  # closing the file drops the lock
            return
        if time.monotonic() > deadline:
            msg = f'no ROS domain id of {domains[0]}..{domains[1] - 1} free for {timeout:g} s'
            raise TimeoutError(msg)
        time.sleep(0.2)
