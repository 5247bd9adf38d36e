"""The byte stream under a bag file: unbuffered writes, a space reserve, and the first write error.

A full disk must not leave a bag nobody can open. The recorder keeps :data:`RESERVE` bytes of
the bag's file system allocated in a file of the bag folder (``.space-reserve``) from the moment
the bag is created. When a write fails for want of space, :class:`GuardedStream` gives the reserve
back and writes the same bytes again, so the MCAP file stays whole, and records the error
(:attr:`GuardedStream.error`): the recorder then writes no more messages and finishes the bag (its
summary and ``metadata.yaml`` fit in the reserve), and the runner stops the graph
(docs/decisions/reliability-disk-full.md). A write that still fails (another error than space, or
the reserve was not enough) raises :class:`BagWriteError`; the file then ends at the last whole
record, and ``bag_recover`` rebuilds the bag from it.

Writes go straight to the file descriptor (no Python buffer): a failed write leaves no bytes
pending that a later flush or the garbage collector would try again.
"""

from __future__ import annotations

import errno
import os
from collections.abc import Callable
from pathlib import Path
from typing import BinaryIO

__all__ = ['NO_SPACE', 'RESERVE', 'RESERVE_FILE', 'BagWriteError', 'GuardedStream', 'SpaceReserve', 'error_text']

RESERVE = 4 << 20           # [bytes] kept free for the summary and metadata of a bag that hit a full disk
RESERVE_FILE = '.space-reserve'
NO_SPACE = (errno.ENOSPC, errno.EDQUOT)


class BagWriteError(OSError):
    """A bag file could not be written, even after the space reserve was given back."""


def error_text(err: OSError, path: Path | str) -> str:
    """``'no space left on <path>'`` for a full disk, else ``'cannot write <path>: <reason>'``."""
    if err.errno in NO_SPACE:
        return f'no space left on {path}'
    return f'cannot write {path}: {err.strerror or err}'


class SpaceReserve:
    """:data:`RESERVE` bytes allocated in ``<folder>/.space-reserve`` until :meth:`release`.

    Raises:
        OSError: the file system cannot allocate them (a disk already full: the run is refused).
    """

    def __init__(self, folder: Path, size: int = RESERVE) -> None:
        self.path = folder / RESERVE_FILE
        fd = os.open(self.path, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
        try:
            os.posix_fallocate(fd, 0, size)
        except OSError:
            os.close(fd)
            self.path.unlink(missing_ok=True)
            raise
        os.close(fd)
        self.held = True

    def release(self) -> bool:
        """Give the space back (once); True if there was any to give."""
        held, self.held = self.held, False
        if held:
            self.path.unlink(missing_ok=True)
        return held


class GuardedStream:
    """The write/tell stream the MCAP writer writes to: an unbuffered file, retried once after a
    failed write once ``on_no_space`` has freed space.

    Args:
        raw: the file, opened unbuffered (``buffering=0``).
        on_no_space: frees space (the reserve); returns False if there was none left to free.
    """

    def __init__(self, raw: BinaryIO, on_no_space: Callable[[], bool]) -> None:
        self.raw = raw
        self.on_no_space = on_no_space
        self.error: OSError | None = None   # the first failed write (the bag must stop growing)
        self._pos = raw.tell()

    def write(self, data: bytes | bytearray | memoryview) -> int:
        """Write all of ``data``.

        Raises:
            BagWriteError: a write failed after the reserve was given back (or for another reason
                than space).
        """
        view = memoryview(data)
        while view:
            try:
                n = self.raw.write(view)
            except OSError as err:
                self.error = self.error or err
                if err.errno in NO_SPACE and self.on_no_space():
                    continue    # the reserve is free now: the same bytes again
                raise BagWriteError(err.errno, err.strerror) from err
            n = n or 0
            view = view[n:]
            self._pos += n
        return len(data)

    def tell(self) -> int:
        """Bytes written so far."""
        return self._pos

    def flush(self) -> None:
        """Nothing is buffered here."""

    def close(self) -> None:
        """Close the file."""
        self.raw.close()
