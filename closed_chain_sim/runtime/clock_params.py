"""Parameters of the sim clock (:mod:`closed_chain_sim.runtime.clock_node`), without rclpy: the
runner checks them and offers ``--window`` before any node exists."""

from __future__ import annotations

from .params import ParamSpec

#: ticks the lockstep clock may run ahead of the oldest incomplete tick by default
#: (docs/decisions/runtime-lockstep-window.md)
DEFAULT_WINDOW = 32

CLOCK_PARAMS = (
    ParamSpec('rate_hz', 100.0, 'Tick rate; the period must be a whole number of ns', unit='Hz', gt=0.0),
    ParamSpec('duration', 3.0, 'Sim duration; ticks 0..n are published, n = round(duration * rate_hz)',
              unit='s', gt=0.0),
    ParamSpec('lockstep', True, 'Advance only as the lockstep_topics deliver each tick (false: run free)'),
    ParamSpec('lockstep_topics', [''], 'Topics gating each tick (header stamps)'),
    ParamSpec('window', DEFAULT_WINDOW, 'Lockstep: published ticks that may be incomplete at once '
                                        '(1: strict lockstep, each tick after the previous one is complete)', ge=1),
    ParamSpec('real_time_factor', 0.0, 'Free run: sim/wall speed; 0 = flat out', ge=0.0),
    ParamSpec('wait_for_subscribers', 1, 'Matched subscriptions of /clock needed to start', ge=0),
    ParamSpec('stall_timeout', 10.0, 'Wall seconds a lockstep tick may take before the run is declared stalled',
              unit='s', gt=0.0),
)
