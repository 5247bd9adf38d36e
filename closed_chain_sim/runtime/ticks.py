"""Integer-tick sim time: conversions between ticks, nanoseconds and ROS stamps."""

from __future__ import annotations

from builtin_interfaces.msg import Time as TimeMsg

NS_PER_S = 1_000_000_000


def period_ns(rate_hz: float) -> int:
    """Tick period in integer nanoseconds; the rate must divide 1 s into whole nanoseconds."""
    ns = round(NS_PER_S / rate_hz)
    if ns <= 0 or abs(ns * rate_hz - NS_PER_S) > 1e-6 * NS_PER_S:
        msg = f'rate_hz = {rate_hz!r}: the tick period must be a whole number of nanoseconds'
        raise ValueError(msg)
    return ns


def stamp(ns: int) -> TimeMsg:
    """``builtin_interfaces/Time`` of an integer nanosecond count."""
    return TimeMsg(sec=ns // NS_PER_S, nanosec=ns % NS_PER_S)


def stamp_ns(time_msg: TimeMsg) -> int:
    """Integer nanoseconds of a ``builtin_interfaces/Time``."""
    return int(time_msg.sec) * NS_PER_S + int(time_msg.nanosec)
