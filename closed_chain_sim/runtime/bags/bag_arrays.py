"""Recorded messages as arrays on a time grid: the shared part of the robots' figure loaders."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..nodes.stamps import message_stamp_ns
from .bag_reader import read_bag

F64 = NDArray[np.float64]


def messages_by_stamp(bag_dir: Path | str, topics: Sequence[str]) -> dict[str, dict[int, Any]]:
    """topic -> {stamp [ns] -> rclpy message}; a later message with the same stamp replaces one.

    A message without a stamp (``std_msgs/String``, ``visualization_msgs/MarkerArray``) has no place
    on the time grid and is left out.
    """
    out: dict[str, dict[int, Any]] = {topic: {} for topic in topics}
    for record in read_bag(bag_dir, list(topics)):
        t_ns = message_stamp_ns(record.msg)
        if t_ns is not None:
            out[record.topic][t_ns] = record.msg
    return out


def grid(per_topic: dict[str, dict[int, Any]], topic: str, bag_dir: Path | str, what: str
         ) -> tuple[NDArray[np.int64], list[Any]]:
    """The time grid of a run: the sorted stamps [ns] of ``topic`` and its messages in that order.

    Raises:
        ValueError: the bag has no ``topic`` messages (``what`` says what the bag is not).
    """
    msgs = per_topic[topic]
    if not msgs:
        msg = f'{bag_dir}: no {topic} messages: not {what}'
        raise ValueError(msg)
    t_ns = np.array(sorted(msgs), dtype=np.int64)
    return t_ns, [msgs[int(t)] for t in t_ns]


def by_name(names: Sequence[str], values: Sequence[Any], wanted: Sequence[str], *, where: str,
            empty_as_nan: bool = False) -> list[Any]:
    """``values`` reordered to ``wanted`` by name (an empty ``values`` gives NaNs if asked).

    Raises:
        ValueError: a wanted name is missing, or names and values differ in length (``where`` says
            which message).
    """
    if empty_as_nan and len(values) == 0:
        return [np.nan] * len(wanted)
    index = {n: i for i, n in enumerate(names)}
    missing = [n for n in wanted if n not in index]
    if missing:
        msg = f'{where}: names {list(names)} lack {missing}'
        raise ValueError(msg)
    if len(values) != len(names):
        msg = f'{where}: {len(names)} names but {len(values)} values'
        raise ValueError(msg)
    return [values[index[n]] for n in wanted]


def aligned(t_ns: NDArray[np.int64], samples: dict[int, Any], shape: tuple[int, ...]) -> F64:
    """Samples keyed by stamp -> (N, *shape) on the grid ``t_ns``; a missing stamp is a NaN row,
    no samples at all give (0, *shape); samples off the grid are dropped."""
    if not samples:
        return np.empty((0, *shape), dtype=np.float64)
    out = np.full((len(t_ns), *shape), np.nan, dtype=np.float64)
    row = {int(t): i for i, t in enumerate(t_ns)}
    for t, values in samples.items():
        i = row.get(t)
        if i is not None:
            out[i] = values
    return out


def save_figure(fig: Any, path: Path, dpi: int = 120) -> Path:
    """Write a matplotlib figure as PNG and release it."""
    import matplotlib.pyplot as plt

    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    return path
