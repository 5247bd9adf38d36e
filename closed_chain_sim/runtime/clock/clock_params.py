"""Parameters of the sim clock (:mod:`closed_chain_sim.runtime.clock.clock_node`), without rclpy: the
runner checks them and offers ``--window`` before any node exists."""

from __future__ import annotations

from closed_chain_sim.spec.execution import DEFAULT_REFILL, DEFAULT_WINDOW
from closed_chain_sim.spec.nodes import NodeDecl
from closed_chain_sim.spec.param import ParamSpec

__all__ = ['CLOCK', 'CLOCK_PARAMS', 'DEFAULT_WINDOW']

RATE_HZ = ParamSpec('rate_hz', 100.0, 'Tick rate; the period must be a whole number of ns', unit='Hz', gt=0.0)
DURATION = ParamSpec('duration', 3.0, 'Sim duration; ticks 0..n are published, n = round(duration * rate_hz)',
                     unit='s', gt=0.0)
LOCKSTEP = ParamSpec('lockstep', True, 'Advance only as the lockstep_topics deliver each tick (false: run free)')
LOCKSTEP_TOPICS = ParamSpec('lockstep_topics', ('',), 'Topics gating each tick (header stamps)')
WINDOW = ParamSpec('window', DEFAULT_WINDOW, 'Lockstep: published ticks that may be incomplete at once '
                                             '(1: strict lockstep, each tick after the previous one is complete)',
                   ge=1)
REFILL = ParamSpec('refill', DEFAULT_REFILL, 'Lockstep: a full window takes new ticks only once this many of its '
                                             'ticks are complete, then all at once (1: one tick as each completes; '
                                             'at most window; the same bag for every value)', ge=1)
REAL_TIME_FACTOR = ParamSpec('real_time_factor', 0.0, 'Free run: sim/wall speed; 0 = flat out', ge=0.0)
RATE = ParamSpec('rate', 0.0, 'Lockstep pacing: sim seconds per wall second (1: real time, so a person can watch '
                            'and drive); 0 = as fast as the graph goes', ge=0.0)
LAG_REPORT_PERIOD = ParamSpec('lag_report_period', 1.0, 'Paced: sim-time period of the lag report on /diagnostics',
                              unit='s', gt=0.0)
WAIT_FOR_SUBSCRIBERS = ParamSpec('wait_for_subscribers', 1, 'Matched subscriptions of /clock needed to start', ge=0)
STALL_TIMEOUT = ParamSpec('stall_timeout', 10.0, 'Wall seconds a lockstep tick may take before the run is declared '
                                                 'stalled', unit='s', gt=0.0)
CLOCK_PARAMS = (RATE_HZ, DURATION, LOCKSTEP, LOCKSTEP_TOPICS, WINDOW, REFILL, REAL_TIME_FACTOR, RATE, LAG_REPORT_PERIOD,
                WAIT_FOR_SUBSCRIBERS, STALL_TIMEOUT)
CLOCK = NodeDecl('sim_clock', 'closed_chain_sim.runtime.clock.clock_node:SimClockNode', CLOCK_PARAMS,
                 'Publishes integer-nanosecond ticks on /clock, in lockstep with the graph', common=())
