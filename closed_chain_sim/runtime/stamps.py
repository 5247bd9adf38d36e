"""Sim-time stamp of any graph message: its header stamp, or the tick of a ``Clock``."""

from __future__ import annotations

from typing import Any

from .ticks import stamp_ns


def message_stamp_ns(msg: Any) -> int | None:
    """Stamp [ns] carried by ``msg`` (``header.stamp``, ``Clock.clock``, or the first marker's
    header of a ``visualization_msgs/MarkerArray``), or None."""
    header = getattr(msg, 'header', None)
    if header is not None:
        return stamp_ns(header.stamp)
    markers = getattr(msg, 'markers', None)
    if markers:  # MarkerArray has no header: its markers are stamped at the tick
        return stamp_ns(markers[0].header.stamp)
    clock = getattr(msg, 'clock', None)
    if clock is not None and hasattr(clock, 'nanosec'):
        return stamp_ns(clock)
    return None
