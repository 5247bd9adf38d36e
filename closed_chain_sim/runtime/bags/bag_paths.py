"""Bag paths: what a directory holds (a bag, a half-written one, a live recording) and whether a
new bag may be created there, with one message naming the path and the reason."""

from __future__ import annotations

import fcntl
import os
from pathlib import Path

from closed_chain_sim.core.errors import ClosedChainError
from closed_chain_sim.spec.files import SPEC_FILE  # the run spec of the bag (how it was made)

METADATA = 'metadata.yaml'
RECOVER_COMMAND = 'python -m closed_chain_sim.runtime.bags.bag_recover'  # or: ros2 run closed_chain_sim bag_recover


class BagPathError(ClosedChainError, ValueError):
    """A bag cannot be created at (or read from) a path; the message names the path and why."""

    def __init__(self, path: Path | str, reason: str) -> None:
        self.path, self.reason = Path(path), reason
        super().__init__(f'{path}: {reason}')


def storage_file(bag_dir: Path) -> Path | None:
    """The one ``.mcap`` file of a bag directory, or None (none, or several)."""
    files = sorted(bag_dir.glob('*.mcap'))
    return files[0] if len(files) == 1 else None


MCAP_MAGIC = b'\x89MCAP0\r\n'


def starts_as_mcap(path: Path) -> bool:
    """True if the file begins as an MCAP file does (an empty file counts: a header not yet written)."""
    with path.open('rb') as f:
        head = f.read(len(MCAP_MAGIC))
    return head == MCAP_MAGIC[:len(head)]


def unfinished(bag_dir: Path) -> bool:
    """True if ``bag_dir`` holds an MCAP file but no ``metadata.yaml``: a recording that was
    killed (``bag_recover`` rebuilds it) or is still running (:func:`being_written`)."""
    return bag_dir.is_dir() and not (bag_dir / METADATA).exists() and any(bag_dir.glob('*.mcap'))


def being_written(mcap_path: Path) -> bool:
    """True while a live process writes ``mcap_path`` (it holds an advisory lock on it, which the
    OS releases when the process ends, however it ends)."""
    try:
        with mcap_path.open('rb') as f:
            fcntl.flock(f, fcntl.LOCK_SH | fcntl.LOCK_NB)
    except BlockingIOError:
        return True
    except OSError:
        return False
    return False


def recover_hint(bag_dir: Path | str) -> str:
    """The sentence that tells a user how to rebuild a half-written bag."""
    return f'recover it with `{RECOVER_COMMAND} {bag_dir}` (ros2 run closed_chain_sim bag_recover)'


def unfinished_reason(bag_dir: Path) -> str | None:
    """Why ``bag_dir`` is not a finished bag although it holds an MCAP file (no ``metadata.yaml``):
    a live recording, or a killed one (with how to recover it); None if neither."""
    if not unfinished(bag_dir):
        return None
    mcap = storage_file(bag_dir)
    if mcap is not None and being_written(mcap):
        return 'a recording is writing a bag there now'
    return f'holds a half-written bag (no {METADATA}: the recording was killed); {recover_hint(bag_dir)}'


def check_new_bag(path: Path | str) -> None:
    """Refuse a bag path that cannot be created, with one line naming the path and the reason.

    A bag is never overwritten; its parent directory must exist (the bag directory alone is
    created).  Nothing on disk is touched.

    Raises:
        BagPathError: ``path`` exists (a bag, a half-written bag, a file, anything), or its parent
            is missing, not a directory, or not writable.
    """
    path = Path(path)
    if path.is_symlink() or path.exists():
        reason = unfinished_reason(path)
        if reason is not None:
            raise BagPathError(path, f'{reason}; or choose another output')
        if (path / METADATA).exists():
            raise BagPathError(path, 'holds a bag already: not overwriting (choose another output)')
        what = 'a directory' if path.is_dir() else 'a file'
        raise BagPathError(path, f'exists already ({what}): not overwriting (choose another output)')
    parent = path.parent
    if not parent.exists():
        raise BagPathError(path, f'parent directory {parent} does not exist')
    if not parent.is_dir():
        raise BagPathError(path, f'parent {parent} is not a directory')
    if not os.access(parent, os.W_OK | os.X_OK):
        raise BagPathError(path, f'parent directory {parent} is not writable')


def write_spec_file(bag_dir: Path | str, text: str) -> Path:
    """Write the run spec ``text`` into the bag directory (:data:`SPEC_FILE`), atomically."""
    path = Path(bag_dir) / SPEC_FILE
    tmp = path.with_name(f'.{SPEC_FILE}.tmp')
    tmp.write_text(text)
    tmp.replace(path)
    return path
