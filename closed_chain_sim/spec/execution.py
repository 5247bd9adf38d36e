"""The two sections every run spec has: how its graph is executed, and where its bag goes.

Neither changes what a run computes (the bag's payloads are the same for every window, executor
and process layout: docs/decisions/runtime-lockstep-window.md), so their fields are not part of
the run name; they are part of the spec written beside the bag, so a bag says how it was made.
"""

from __future__ import annotations

from dataclasses import dataclass

from .fields import Section, option, optional
from .param import ParamSpec

__all__ = ['DEFAULT_WINDOW', 'EXECUTORS', 'STORAGES', 'Execution', 'Output']

#: ticks the lockstep clock may run ahead of the oldest incomplete tick by default
#: (docs/decisions/runtime-lockstep-window.md)
DEFAULT_WINDOW = 32
EXECUTORS = ('events', 'single', 'multi')
STORAGES = ('mcap', 'sqlite3')

PROCESSES = ParamSpec('processes', False, 'One process per robot node (default: all in the runner process)')
EXECUTOR = ParamSpec('executor', 'events', 'Executor of the in-process nodes (events: rclpy EventsExecutor)',
                     choices=EXECUTORS)
THREADS = ParamSpec('threads', 4, 'Threads of the multi executor', ge=1)
WINDOW = ParamSpec('window', DEFAULT_WINDOW, 'Lockstep window: ticks the clock may run ahead of the oldest '
                                             'incomplete one (1: strict lockstep; the same bag for every window)',
                   ge=1)
STALL_TIMEOUT = ParamSpec('stall_timeout', 10.0, 'Wall seconds a tick may take before the run is declared stalled '
                                                 '(exit 1)', unit='s', gt=0.0)
STARTUP_TIMEOUT = ParamSpec('startup_timeout', 120.0, 'Wall seconds the graph may take to start', unit='s', gt=0.0)
TIMEOUT = ParamSpec('timeout', 600.0, 'Wall seconds the whole run may take', unit='s', gt=0.0)
OBSERVERS = ParamSpec('observers', 0, 'Before tick 0, wait for this many subscribers outside the graph on '
                                      '--observer-topic', ge=0)
OBSERVER_TOPIC = ParamSpec('observer_topic', '/clock', 'Topic the observers subscribe')
START_DELAY = ParamSpec('start_delay', 0.0, 'Wall seconds to wait before tick 0 (after the observers)', unit='s',
                        ge=0.0)
DOMAIN_ID = ParamSpec('domain_id', 0, 'ROS domain id of the run', ge=0, le=232)
PARAMETER_SERVICES = ParamSpec('parameter_services', False, 'Start the parameter services of the in-process nodes '
                                                            '(ros2 param; processes always have them)')
OUTPUT_DIR = ParamSpec('output_dir', 'output', 'Directory of the bag <output-dir>/<run-name>')
STORAGE = ParamSpec('storage', 'mcap', 'Bag storage plugin', choices=STORAGES)


@dataclass(frozen=True, kw_only=True)
class Execution(Section):
    """How the runner executes the graph (not part of the run name: the payloads do not depend on it)."""

    processes: bool = option(PROCESSES, named=False)
    executor: str = option(EXECUTOR, named=False)
    threads: int = option(THREADS, named=False)
    window: int = option(WINDOW, named=False)
    stall_timeout: float = option(STALL_TIMEOUT, named=False)
    startup_timeout: float = option(STARTUP_TIMEOUT, named=False)
    timeout: float = option(TIMEOUT, named=False)
    observers: int = option(OBSERVERS, named=False)
    observer_topic: str = option(OBSERVER_TOPIC, named=False)
    start_delay: float = option(START_DELAY, named=False)
    domain_id: int | None = optional(DOMAIN_ID, "the environment's ROS_DOMAIN_ID", named=False, node=False)
    parameter_services: bool = option(PARAMETER_SERVICES, named=False)


@dataclass(frozen=True, kw_only=True)
class Output(Section):
    """Where the bag goes and how it is stored (not part of the run name)."""

    output_dir: str | None = optional(OUTPUT_DIR, 'output/<robot>', named=False, node=False)
    storage: str = option(STORAGE, named=False)
