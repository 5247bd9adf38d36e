"""Where a run writes its bag, and the rules that keep earlier data safe (docs/decisions/reliability-output-paths.md).

- Nothing on disk is touched before every parameter of the run is valid (the runner checks the
  graph first), and :func:`check_output` itself only looks.
- An existing bag is replaced only with ``overwrite``; only the files its ``metadata.yaml`` lists
  (and ``metadata.yaml``) are removed, then the emptied directory.
- A directory that is not a complete bag (no ``metadata.yaml``, unreadable metadata, or files the
  bag does not list) is never removed, even with ``overwrite``; an empty directory is reused.
- Missing parent directories are created (like ``mkdir -p``) once the checks pass.
"""

from __future__ import annotations

import os
from pathlib import Path

import yaml

from closed_chain_sim.core.errors import ClosedChainError
from closed_chain_sim.spec.files import SPEC_FILE

from .bag_paths import METADATA, unfinished_reason


class OutputPathError(ClosedChainError, ValueError):
    """The output path cannot take the run's bag (the message names the path and the reason)."""


def bag_files(path: Path) -> list[str] | None:
    """The files of the rosbag2 bag in directory ``path`` (``metadata.yaml``, its storage files and
    its run spec, if it has one), or None if ``path`` holds no readable ``metadata.yaml``."""
    try:
        info = yaml.safe_load((path / METADATA).read_text())['rosbag2_bagfile_information']
        files = [str(f) for f in info['relative_file_paths']]
    except (OSError, yaml.YAMLError, KeyError, TypeError):
        return None
    return [METADATA, *files, *([SPEC_FILE] if (path / SPEC_FILE).is_file() else [])]


def check_output(bag: Path, *, overwrite: bool = False) -> None:
    """Check, without changing anything, that a bag can be written to ``bag``.

    Raises:
        OutputPathError: ``bag`` is a file, a symbolic link, a directory that is not a bag, an
            existing bag without ``overwrite``; or its nearest existing ancestor is not a writable
            directory.
    """
    if bag.is_symlink():
        msg = f'output path {bag} is a symbolic link: not writing through it'
        raise OutputPathError(msg)
    if bag.exists():
        if not bag.is_dir():
            msg = f'output path {bag} exists and is not a directory'
            raise OutputPathError(msg)
        entries = sorted(p.name for p in bag.iterdir())
        if entries:
            files = bag_files(bag)
            if files is None:
                reason = unfinished_reason(bag)  # a killed recording: say how to recover it
                msg = (f'output path {bag}: {reason}; not overwriting it' if reason is not None else
                       f'output path {bag} exists and is not a bag (no readable {METADATA}): not overwriting it')
                raise OutputPathError(msg)
            extra = sorted(set(entries) - set(files))
            if extra:
                msg = (f'output path {bag} holds files that are not part of its bag ({", ".join(extra)}): '
                       'not overwriting it')
                raise OutputPathError(msg)
            if not overwrite:
                msg = f'output path {bag} already holds a bag: not replacing it without --overwrite'
                raise OutputPathError(msg)
        _check_writable(bag, bag)
    _check_writable(bag, _nearest_existing(bag.parent))


def prepare_output(bag: Path) -> None:
    """Make ``bag`` ready for a new bag, after :func:`check_output`: create the missing parents,
    remove the earlier bag's files (only those) and its emptied directory.

    Raises:
        OutputPathError: the file system refused (the OS error is named).
    """
    try:
        if bag.exists():
            for name in bag_files(bag) or []:
                (bag / name).unlink(missing_ok=True)
            bag.rmdir()  # fails if anything else appeared meanwhile: nothing else is removed
        bag.parent.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        msg = f'output path {bag}: cannot prepare it: {err.strerror or err}'
        raise OutputPathError(msg) from err


def _nearest_existing(path: Path) -> Path:
    while not path.exists() and path != path.parent:
        path = path.parent
    return path


def _check_writable(bag: Path, directory: Path) -> None:
    if not directory.is_dir():
        msg = f'output path {bag}: {directory} is not a directory'
        raise OutputPathError(msg)
    if not os.access(directory, os.W_OK | os.X_OK):
        msg = f'output path {bag}: {directory} is not writable'
        raise OutputPathError(msg)
