"""Sim-time stamps of graph messages, and the pairing of a tick's inputs by stamp."""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from typing import Any

from ..clock.ticks import stamp_ns


def message_stamp_ns(msg: Any) -> int | None:
    """Stamp [ns] carried by ``msg`` (``header.stamp`` or ``Clock.clock``), or None."""
    header = getattr(msg, 'header', None)
    if header is not None:
        return stamp_ns(header.stamp)
    clock = getattr(msg, 'clock', None)
    if clock is not None and hasattr(clock, 'nanosec'):
        return stamp_ns(clock)
    return None


class StampCollector:
    """Pairs the inputs of one tick from several topics by stamp, in bounded memory.

    ``add(topic, msg)`` stores ``msg`` under its stamp (or ``t_ns``) and returns ``(t_ns, {topic: msg})``
    once every topic has delivered that stamp, else None; a complete set is handed out once, whatever
    the order in which its messages arrived.  Memory stays bounded by the rules below, which rest on
    one property of the graph: each topic delivers its messages in stamp order (one publisher per
    topic, reliable QoS; every node publishes its ticks in order).

    - When the set of tick j completes, the incomplete sets of earlier ticks can never complete (an
      input of theirs was not published: its node reported the failure on ``/diagnostics``); they are
      dropped then (``abandoned``, reported to ``on_drop`` with reason ``'abandoned'``).
    - A message stamped at or before the last completed tick is a repeat or a leftover: it is refused
      (``stale``, reason ``'stale'``), never paired twice.
    - At most ``max_pending`` incomplete ticks are kept, the oldest dropped first (reason
      ``'overflow'``): a safety net against an input that never arrives at all.

    Args:
        topics: the inputs of a tick (any hashable labels).
        max_pending: incomplete ticks kept at most.
        on_drop: called as ``on_drop(t_ns, reason, labels_present)`` for every dropped tick or
            refused message, so that nothing is dropped silently.
    """

    def __init__(self, topics: tuple[Any, ...], max_pending: int = 256,
                 on_drop: Callable[[int, str, tuple[Any, ...]], None] | None = None) -> None:
        if not topics:
            msg = 'StampCollector needs at least one topic'
            raise ValueError(msg)
        self.topics = tuple(topics)
        self.max_pending = max_pending
        self.on_drop = on_drop
        self.pending: dict[int, dict[Any, Any]] = {}
        self.last_done: int | None = None   # stamp of the last set handed out
        self.abandoned = 0
        self.stale = 0
        self.overflow = 0

    def add(self, topic: Any, msg: Any, t_ns: int | None = None) -> tuple[int, dict[Any, Any]] | None:
        """Store ``msg`` (stamped ``t_ns``, default its header stamp); its tick's set, if now complete."""
        if t_ns is None:
            t_ns = stamp_ns(msg.header.stamp)
        if self.last_done is not None and t_ns <= self.last_done:
            self.stale += 1
            self._drop(t_ns, 'stale', (topic,))
            return None
        group = self.pending.setdefault(t_ns, {})
        group[topic] = msg
        if len(group) == len(self.topics):
            del self.pending[t_ns]
            for old in [t for t in self.pending if t < t_ns]:
                self.abandoned += 1
                self._drop(old, 'abandoned', tuple(self.pending.pop(old)))
            self.last_done = t_ns
            return t_ns, group
        while len(self.pending) > self.max_pending:
            oldest = min(self.pending)
            self.overflow += 1
            self._drop(oldest, 'overflow', tuple(self.pending.pop(oldest)))
        return None

    def _drop(self, t_ns: int, reason: str, present: tuple[Any, ...]) -> None:
        if self.on_drop is not None:
            self.on_drop(t_ns, reason, present)


def report_drop(node: Any, interval: float = 1.0) -> Callable[[int, str, tuple[Any, ...]], None]:
    """An ``on_drop`` for :class:`StampCollector` that logs on ``node``: a refused (stale) message or
    an overflow as a warning, at most once per ``interval`` wall seconds (the collector counts them
    all); a tick abandoned after an upstream failure (already reported on ``/diagnostics`` by the
    node that failed) at debug level."""
    last = [-math.inf]

    def on_drop(t_ns: int, reason: str, present: tuple[Any, ...]) -> None:
        text = f'inputs of t = {t_ns * 1e-9:.3f} s dropped ({reason}; had {list(present)})'
        if reason == 'abandoned':
            node.get_logger().debug(text)
        elif time.monotonic() - last[0] >= interval:  # not rclpy's throttle: it inspects the stack
            last[0] = time.monotonic()
            node.get_logger().warn(text)

    return on_drop
