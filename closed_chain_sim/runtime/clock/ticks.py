"""Integer-tick sim time: conversions between ticks, nanoseconds and ROS stamps."""

from __future__ import annotations

import math

from builtin_interfaces.msg import Time as TimeMsg

from closed_chain_sim.core.errors import ParameterError

NS_PER_S = 1_000_000_000


def period_ns(rate_hz: float) -> int:
    """Tick period in integer nanoseconds; the rate must divide 1 s into whole nanoseconds.

    Raises:
        ParameterError: ``rate_hz`` is not a finite number > 0, or 1 s / rate_hz is not a whole
            number of nanoseconds (the message names the parameter).
    """
    if isinstance(rate_hz, bool) or not isinstance(rate_hz, (int, float)) or not math.isfinite(rate_hz) \
            or rate_hz <= 0.0:
        msg = f'parameter rate_hz = {rate_hz!r}: must be a finite number > 0 [Hz]'
        raise ParameterError(msg)
    ns = round(NS_PER_S / rate_hz)
    if ns <= 0 or abs(ns * rate_hz - NS_PER_S) > 1e-6 * NS_PER_S:
        msg = f'parameter rate_hz = {rate_hz!r}: the tick period must be a whole number of nanoseconds'
        raise ParameterError(msg)
    return ns


def tick_count(duration: float, period: int) -> int:
    """Ticks 0..n of a run of ``duration`` seconds at ``period`` ns: ``n + 1``.

    Raises:
        ParameterError: ``duration`` is not a finite number > 0 (the message names the parameter).
    """
    if isinstance(duration, bool) or not isinstance(duration, (int, float)) or not math.isfinite(duration) \
            or duration <= 0.0:
        msg = f'parameter duration = {duration!r} s: must be > 0'
        raise ParameterError(msg)
    return round(duration * NS_PER_S / period) + 1


def stamp(ns: int) -> TimeMsg:
    """``builtin_interfaces/Time`` of an integer nanosecond count."""
    return TimeMsg(sec=ns // NS_PER_S, nanosec=ns % NS_PER_S)


def stamp_ns(time_msg: TimeMsg) -> int:
    """Integer nanoseconds of a ``builtin_interfaces/Time``."""
    return int(time_msg.sec) * NS_PER_S + int(time_msg.nanosec)
