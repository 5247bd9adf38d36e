"""Integer-tick sim time and the sim clock.

- :mod:`.ticks` (no rclpy node): ``NS_PER_S``, ``period_ns``, ``tick_count``, ``stamp``,
  ``stamp_ns`` — the tick grid in integer nanoseconds and ROS stamps of it;
- :mod:`.clock_params` (no rclpy): ``CLOCK``, ``CLOCK_PARAMS``, ``DEFAULT_WINDOW`` — the clock's
  declaration and parameters;
- :mod:`.clock_node`: ``SimClockNode``, ``main`` — ``/clock`` in lockstep with the graph.
"""

__all__ = ['clock_node', 'clock_params', 'ticks']
