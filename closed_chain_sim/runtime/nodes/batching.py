"""Ticks solved in batches: a message-driven node hands the complete ticks queued in the clock
window to one batch call of its core (docs/decisions/speed-batching-nodes.md).

The sim clock runs up to ``window`` ticks ahead of the slowest gate (docs/decisions/runtime-lockstep-window.md), so an
IK or dynamics
node often has several complete ticks of input waiting. Solving them one call at a time pays the
core's per-call overhead every tick (about 1 ms a tick for the octopod's IK and dynamics, where the
batch form costs 0.3 ms a sample); :class:`TickBatcher` queues each complete tick and schedules a
flush as an executor task (``Executor.create_task``: rclpy's EventsExecutor runs it after the
events already waiting, so the flush finds every tick that was delivered meanwhile; the
wait-set executors run it next, which makes batches of one), then hands every queued tick to the
node at once. (The EventsExecutor of Jazzy does not support guard conditions.)

The grouping depends on timing, so it must never show in a result: a node batches only core
functions that give each sample the same bits in a batch of any size as alone (tested:
``test/octopod_ros/core/test_batch_invariance.py``), and the bags stay identical for every window and mode
(``test/test_window.py``).
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from typing import Any

__all__ = ['Tick', 'TickBatcher']

#: a complete tick: (stamp [ns], {input topic: message})
Tick = tuple[int, dict[str, Any]]

class TickBatcher:
    """Queues complete ticks and hands them to ``handle`` in batches of at most ``max_batch``.

    Args:
        node: the rclpy node; the flush runs as a task of its executor (at once without one).
        handle: called with the queued ticks, oldest first; one call at a time (a lock: executor
            tasks have no callback group, and the multi-threaded executor may run one beside the
            node's callbacks), so the node publishes its ticks in order.
        max_batch: a full queue is handed over at once, without waiting for the task.
    """

    def __init__(self, node: Any, handle: Callable[[list[Tick]], None], max_batch: int) -> None:
        self.node = node
        self.handle = handle
        self.max_batch = max_batch
        self.queue: list[Tick] = []
        self.batches = 0
        self.ticks = 0
        self._lock = threading.Lock()

    def add(self, t_ns: int, inputs: dict[str, Any]) -> None:
        """Queue one complete tick; the first one queued schedules the flush."""
        with self._lock:
            self.queue.append((t_ns, inputs))
            size = len(self.queue)
        if size >= self.max_batch:
            self.flush()
        elif size == 1:
            executor = self.node.executor
            if executor is None:
                self.flush()
            else:
                executor.create_task(self.flush)

    def flush(self) -> None:
        """Hand every queued tick to the node (nothing if the queue is empty)."""
        with self._lock:
            batch, self.queue = self.queue, []
            if batch:
                self.batches += 1
                self.ticks += len(batch)
                self.handle(batch)
