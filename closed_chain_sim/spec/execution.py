"""The two sections every run spec has: how its graph is executed, and where its bag goes.

Neither changes what a run computes (the bag's payloads are the same for every window, executor
and process layout: docs/decisions/runtime-lockstep-window.md), so their fields are not part of
the run name; they are part of the spec written beside the bag, so a bag says how it was made.
"""

from __future__ import annotations

from dataclasses import dataclass

from .fields import Section, option, optional
from .param import ParamSpec

__all__ = ['DEFAULT_REFILL', 'DEFAULT_WINDOW', 'EXECUTORS', 'STORAGES', 'Execution', 'Output']

#: ticks the lockstep clock may run ahead of the oldest incomplete tick by default
#: (docs/decisions/runtime-lockstep-window.md)
DEFAULT_WINDOW = 32
#: complete ticks a full clock window waits for before it takes new ones, all at once, so the
#: batching nodes get batches (docs/decisions/speed-plant-tick.md)
DEFAULT_REFILL = 16
EXECUTORS = ('events', 'single', 'multi')
STORAGES = ('mcap', 'sqlite3')

PROCESSES = ParamSpec('processes', False, 'One process per robot node (default: all in the runner process)')
PROCESS_NODES: ParamSpec[tuple[str, ...]] = ParamSpec(
    'process_nodes', ('',), "Robot nodes (by name) that run as processes of their own beside the in-process rest, "
                           "e.g. a leaf node such as octopod_visuals on the second core ('': none; --processes: "
                           'every node)')
EXECUTOR = ParamSpec('executor', 'events', 'Executor of the in-process nodes (events: rclpy EventsExecutor)',
                     choices=EXECUTORS)
THREADS = ParamSpec('threads', 4, 'Threads of the multi executor', ge=1)
WINDOW = ParamSpec('window', DEFAULT_WINDOW, 'Lockstep window: ticks the clock may run ahead of the oldest '
                                             'incomplete one (1: strict lockstep; the same bag for every window)',
                   ge=1)
REFILL = ParamSpec('refill', DEFAULT_REFILL, 'Lockstep: a full window takes new ticks once this many are complete, '
                                             'then all at once (1: one as each completes; the same bag for every '
                                             'value)', ge=1)
STALL_TIMEOUT = ParamSpec('stall_timeout', 10.0, 'Wall seconds a tick may take before the run is declared stalled '
                                                 '(exit 1)', unit='s', gt=0.0)
STARTUP_TIMEOUT = ParamSpec('startup_timeout', 120.0, 'Wall seconds the graph may take to start', unit='s', gt=0.0)
TIMEOUT = ParamSpec('timeout', 600.0, 'Wall seconds the whole run may take', unit='s', gt=0.0)
OBSERVERS = ParamSpec('observers', 0, 'Before tick 0, wait for this many subscribers outside the graph on '
                                      '--observer-topic', ge=0)
OBSERVER_TOPIC = ParamSpec('observer_topic', '/clock', 'Topic the observers subscribe')
START_DELAY = ParamSpec('start_delay', 0.0, 'Wall seconds to wait before tick 0 (after the observers)', unit='s',
                        ge=0.0)
DOMAIN_ID = ParamSpec('domain_id', 0, 'ROS domain id of the run (refused if another graph is on it)', ge=0, le=232)
DOMAIN_POOL = ParamSpec('domain_pool', '70-100', 'ROS domain ids A-B a run without --domain-id leases a free one of '
                                                 '(one run per id on this machine)')
PARAMETER_SERVICES = ParamSpec('parameter_services', False, 'Start the parameter services of the in-process nodes '
                                                            '(ros2 param; processes always have them)')
PACE = ParamSpec('pace', 0.0, 'Pace the clock (its parameter rate) at this many sim seconds per wall second (1: real '
                            'time, to watch and drive); 0 = as fast as the graph goes', ge=0.0)
LIVE = ParamSpec('live', False, 'Serve every recorded topic to Foxglove/Lichtblick over the Foxglove WebSocket '
                                'protocol while the run goes, and take their commands (docs/live.md)')
LIVE_PORT = ParamSpec('live_port', 8765, 'TCP port of the live server (0: any free port)', ge=0, le=65535)
LIVE_HOST = ParamSpec('live_host', '127.0.0.1', 'Address the live server binds (another than loopback lets '
                                                'other machines see and drive the run)')
OUTPUT_DIR = ParamSpec('output_dir', 'output', 'Directory of the bag <output-dir>/<run-name>')
STORAGE = ParamSpec('storage', 'mcap', 'Bag storage plugin', choices=STORAGES)
MAX_BAG_SIZE = ParamSpec('max_bag_size', 0, 'MCAP: start a new bag file once the current one holds this many bytes '
                                            '(0: one file)', unit='B', ge=0)
MAX_BAG_DURATION = ParamSpec('max_bag_duration', 0.0, 'MCAP: start a new bag file once the current one spans this '
                                                      'much sim time (0: one file)', unit='s', ge=0.0)


@dataclass(frozen=True, kw_only=True)
class Execution(Section):
    """How the runner executes the graph (not part of the run name: the payloads do not depend on it)."""

    processes: bool = option(PROCESSES, named=False)
    process_nodes: tuple[str, ...] = option(PROCESS_NODES, named=False)
    executor: str = option(EXECUTOR, named=False)
    threads: int = option(THREADS, named=False)
    window: int = option(WINDOW, named=False)
    refill: int = option(REFILL, named=False)
    stall_timeout: float = option(STALL_TIMEOUT, named=False)
    startup_timeout: float = option(STARTUP_TIMEOUT, named=False)
    timeout: float = option(TIMEOUT, named=False)
    observers: int = option(OBSERVERS, named=False)
    observer_topic: str = option(OBSERVER_TOPIC, named=False)
    start_delay: float = option(START_DELAY, named=False)
    domain_id: int | None = optional(DOMAIN_ID, 'a free id of --domain-pool (with --observers: the environment\'s '
                                                'ROS_DOMAIN_ID)', named=False, node=False)
    domain_pool: str = option(DOMAIN_POOL, named=False)
    parameter_services: bool = option(PARAMETER_SERVICES, named=False)
    pace: float = option(PACE, named=False)
    live: bool = option(LIVE, named=False)
    live_port: int = option(LIVE_PORT, named=False)
    live_host: str = option(LIVE_HOST, named=False)

    def own_process(self, node: str) -> bool:
        """The robot node ``node`` runs as a process of its own (``processes``, or named in
        ``process_nodes``)."""
        return self.processes or node in self.process_nodes


@dataclass(frozen=True, kw_only=True)
class Output(Section):
    """Where the bag goes and how it is stored (not part of the run name)."""

    output_dir: str | None = optional(OUTPUT_DIR, 'output/<robot>', named=False, node=False)
    storage: str = option(STORAGE, named=False)
    max_bag_size: int = option(MAX_BAG_SIZE, named=False)
    max_bag_duration: float = option(MAX_BAG_DURATION, named=False)
