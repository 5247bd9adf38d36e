"""Parameters of the sim clock (:mod:`closed_chain_sim.runtime.clock.clock_node`), without rclpy: the
runner checks them and offers ``--window`` before any node exists."""

from __future__ import annotations

from closed_chain_sim.spec.execution import DEFAULT_WINDOW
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
REAL_TIME_FACTOR = ParamSpec('real_time_factor', 0.0, 'Free run: sim/wall speed; 0 = flat out', ge=0.0)
WAIT_FOR_SUBSCRIBERS = ParamSpec('wait_for_subscribers', 1, 'Matched subscriptions of /clock needed to start', ge=0)
STALL_TIMEOUT = ParamSpec('stall_timeout', 10.0, 'Wall seconds a lockstep tick may take before the run is declared '
                                                 'stalled', unit='s', gt=0.0)
CLOCK_PARAMS = (RATE_HZ, DURATION, LOCKSTEP, LOCKSTEP_TOPICS, WINDOW, REAL_TIME_FACTOR, WAIT_FOR_SUBSCRIBERS,
                STALL_TIMEOUT)
CLOCK = NodeDecl('sim_clock', 'closed_chain_sim.runtime.clock.clock_node:SimClockNode', CLOCK_PARAMS,
                 'Publishes integer-nanosecond ticks on /clock, in lockstep with the graph', common=())
