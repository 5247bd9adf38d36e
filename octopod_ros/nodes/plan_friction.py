"""The plan's required μ per tick for the balance controller's report, optionally computed ahead
in a helper process.

μ* of a tick (:func:`~octopod_ros.core.dynamics.required_mu.required_mu`: the least friction
coefficient of a contact-feasible distribution on the plan's Newton–Euler system, an extension of
Silva Rico 2009, §3.3; docs/decisions/octopod-dynamics-required-mu.md) is a function of the plan
and the robot alone, ~3 ms a tick: about a quarter of a balance plant tick. The controller needs it
only to report it, so it need not be computed in the control chain's process:

* :class:`PlanFriction` holds the table of a walk and fills it in blocks of :data:`CHUNK` ticks
  aligned on multiples of :data:`CHUNK` (a tick's block, hence its bits, does not depend on the
  order the ticks are asked in, nor on who computes it);
* with ``ahead`` it hands the blocks of the next :data:`AHEAD` tasks of :data:`TASK` ticks to one
  helper process (:func:`helper`, spawned by a run, dying with its process, stopped at the run's
  end: :func:`close_helper`) while the graph ticks,
  so on a machine with a second core the report costs the control chain nothing
  (docs/decisions/speed-plant-tick.md). Until the helper has started, or if it fails, the blocks
  are computed here: the same function on the same arrays, the same bits.

This module imports no rclpy (the helper imports it to run :func:`task_mu`).
"""

from __future__ import annotations

import functools
import multiprocessing
import os
from concurrent.futures import BrokenExecutor, CancelledError, Future, ProcessPoolExecutor

import numpy as np

from closed_chain_sim.core.types import F64
from closed_chain_sim.runtime.nodes.node_main import die_with
from octopod_ros.core.dynamics.newton_euler import assemble_blocks
from octopod_ros.core.dynamics.required_mu import required_mu
from octopod_ros.core.dynamics.walk_contact import plan_normals
from octopod_ros.core.dynamics.walk_dynamics import walk_kinematics
from octopod_ros.core.kinematics.body import BodyKinematics
from octopod_ros.core.params import OctopodParams
from octopod_ros.core.planning.plan import Plan

__all__ = ['AHEAD', 'CHUNK', 'TASK', 'PlanFriction', 'block_mu', 'helper', 'task_mu']

CHUNK = 10
"""Ticks per :func:`required_mu` call (a block); blocks start at multiples of it."""
TASK = 50
"""Ticks per helper task (whole blocks)."""
AHEAD = 4
"""Helper tasks in flight beyond the tick asked (a run stopped early wastes at most these)."""


def block_mu(params: OctopodParams, kin: BodyKinematics, stance: np.ndarray, normals: F64) -> F64:
    """μ* of a block of ticks (pyramid cone, f_min 0, as
    :func:`~octopod_ros.core.dynamics.walk_contact.walk_required_mu`)."""
    return required_mu(assemble_blocks(params, kin, stance), normals).mu


def _part(kin: BodyKinematics, sl: slice) -> BodyKinematics:
    return BodyKinematics(*(np.ascontiguousarray(np.asarray(f)[sl]) for f in kin))


def task_mu(params: OctopodParams, kin: BodyKinematics, stance: np.ndarray, normals: F64, chunk: int) -> F64:
    """μ* of the ticks of ``kin`` in blocks of ``chunk`` from its first tick (a helper task)."""
    n = stance.shape[0]
    return np.concatenate([block_mu(params, _part(kin, slice(s, s + chunk)), stance[s:s + chunk],
                                    normals[s:s + chunk]) for s in range(0, n, chunk)])


@functools.lru_cache(maxsize=1)
def helper() -> tuple[ProcessPoolExecutor, Future[int]]:
    """This process' helper (one worker, a fresh interpreter that dies with this process) and the
    future of its first answer (done once the helper runs)."""
    pool = ProcessPoolExecutor(max_workers=1, mp_context=multiprocessing.get_context('spawn'),
                               initializer=die_with, initargs=(os.getpid(),))
    return pool, pool.submit(os.getpid)


def close_helper() -> None:
    """Stop this process' helper, if it runs (at the end of a run: :meth:`PlanFriction.cancel`).

    A worker of a process pool (the demo's, a sweep's) joins its child processes when it exits,
    before the executors' own exit handlers would stop them: a helper still waiting for tasks then
    holds that worker, and the pool that waits for it, for ever. The next run starts a new one."""
    if helper.cache_info().currsize:
        pool, _ = helper()
        helper.cache_clear()
        pool.shutdown(wait=True, cancel_futures=True)


class PlanFriction:
    """The plan's required μ per tick, computed on demand in blocks of :data:`CHUNK` ticks (a run
    stopped early pays for the ticks it simulates only; checking a graph's parameters pays
    nothing), with ``ahead`` by the :func:`helper` process up to :data:`AHEAD` tasks beyond the
    tick asked."""

    def __init__(self, params: OctopodParams, plan: Plan, *, ahead: bool = False) -> None:
        self.params = params
        self.kin = walk_kinematics(params, plan)
        self.stance = np.asarray(plan.stance, dtype=bool)
        self.normals = plan_normals(plan)
        self.mu = np.full(self.stance.shape[0], np.nan)
        self.ahead = ahead
        self.pending: dict[int, Future[F64]] = {}  # task number -> its helper's result
        self._submitted = -1  # the task whose successors were handed out last

    def at(self, k: int) -> float:
        """μ* of tick ``k`` (its block computed first if needed)."""
        task = k // TASK
        if np.isnan(self.mu[k]) and task in self.pending:
            self._take(task)
        if np.isnan(self.mu[k]):
            start = k - k % CHUNK
            sl = slice(start, min(self.mu.size, start + CHUNK))
            self.mu[sl] = block_mu(self.params, _part(self.kin, sl), self.stance[sl], self.normals[sl])
        if self.ahead and task != self._submitted:  # once per task: the next ones handed out
            self._submitted = task if self._submit(task + 1) else -1
        return float(self.mu[k])

    def _take(self, task: int) -> None:
        future = self.pending.pop(task)
        if future.cancel():  # not started (a loaded helper): computed here instead
            return
        try:
            mu = future.result()
        except (BrokenExecutor, CancelledError):  # the helper died: compute here from now on
            self.ahead = False
            return
        sl = self._task_slice(task)
        self.mu[sl] = np.where(np.isnan(self.mu[sl]), mu, self.mu[sl])

    def _task_slice(self, task: int) -> slice:
        return slice(task * TASK, min(self.mu.size, (task + 1) * TASK))

    def _submit(self, first: int) -> bool:
        """Hand tasks ``first`` .. ``first + AHEAD - 1`` to the helper (those not done nor pending);
        False while the helper is starting (its first tasks would make the ticks wait)."""
        pool, ready = helper()
        if not ready.done():
            return False
        for task in range(first, first + AHEAD):
            sl = self._task_slice(task)
            if sl.start >= self.mu.size or task in self.pending or not np.isnan(self.mu[sl]).any():
                continue
            try:
                self.pending[task] = pool.submit(task_mu, self.params, _part(self.kin, sl), self.stance[sl],
                                                 self.normals[sl], CHUNK)
            except RuntimeError:  # the helper broke or was shut down
                self.ahead = False
                return False
        return True

    def cancel(self) -> None:
        """The run ended: drop the helper's tasks not started yet, stop the helper (:func:`close_helper`;
        the tasks it finished stay pending, taken by a later run of this walk)."""
        for task in [t for t, f in self.pending.items() if f.cancel()]:
            del self.pending[task]
        close_helper()
