"""ROS domain ids for the graphs of sweeps: each graph run holds one id alone while it runs.

An id is held by an exclusive ``flock`` on a file of its own in a folder of the system's temporary
directory, so concurrent graph runs (of one sweep's workers, of two sweeps, of several users of
the machine) never share a domain, and an id is free again the moment its holder exits, however
it exits (the kernel drops the lock of a killed process).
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

__all__ = ['DEFAULT_DOMAINS', 'domain_lease', 'parse_domains']

#: the ids a sweep's graphs use unless told (ROS 2 domain ids 0..101 are safe on every platform)
DEFAULT_DOMAINS = (70, 100)
LOCK_DIR = Path(tempfile.gettempdir()) / 'closed_chain_sim-ros-domains'


def parse_domains(text: str) -> tuple[int, int]:
    """``'A-B'`` -> the ids A..B (inclusive) as (A, B + 1).

    Raises:
        ParameterError: not two integers 0 <= A <= B <= 232.
    """
    a, sep, b = text.partition('-')
    try:
        lo, hi = int(a), int(b if sep else a)
    except ValueError:
        lo, hi = -1, -1
    if not 0 <= lo <= hi <= 232:
        msg = f'--domains {text!r}: expected A-B with 0 <= A <= B <= 232 (ROS domain ids)'
        raise ParameterError(msg)
    return lo, hi + 1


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
