"""The markers of a visuals node from numpy arrays (frame ``world``, sim-time stamps).

Many points per marker (``LINE_LIST``, ``SPHERE_LIST``, ``TRIANGLE_LIST``) rather than many
markers: an octopod tick is 10 markers. Every marker has lifetime 0 (until replaced) and a stable
``(ns, id)``, so a marker sent once or at a low rate (the path, the surface patch) stays in place
in RViz and Foxglove.

A marker is a ``visualization_msgs/msg/Marker`` of the suite's type store (a rosbags message),
built once per ``(ns, id)`` and updated in place every tick; its ``points`` and ``colors`` are
numpy arrays, (K, 3) float64 and (K, 4) float32, one row per ``Point`` or ``ColorRGBA``: the form
:class:`~closed_chain_sim.runtime.wire.cdr_writer.CdrWriter` serialises without a Python object per point
(bench/bench_visuals.py, docs/decisions/runtime-wire-type-store.md).  :func:`marker_array_cdr`
gives the bytes of a tick's ``MarkerArray``, which rclpy publishes as they are.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray
from rosbags.typesys.stores.ros2_jazzy import visualization_msgs__msg__Marker as Marker

from .cdr_writer import as_plain, cdr_writer
from .messages import WORLD_FRAME
from .typestore import default_message, suite_typestore

__all__ = ['MARKER_ARRAY', 'Marker', 'MarkerSet', 'marker_array', 'marker_array_cdr', 'vertex_colors']

MARKER, MARKER_ARRAY = 'visualization_msgs/msg/Marker', 'visualization_msgs/msg/MarkerArray'
# the Marker types drawn (the message's own constants)
CUBE, LINE_STRIP, LINE_LIST = Marker.CUBE, Marker.LINE_STRIP, Marker.LINE_LIST
SPHERE_LIST, TEXT_VIEW_FACING, TRIANGLE_LIST = Marker.SPHERE_LIST, Marker.TEXT_VIEW_FACING, Marker.TRIANGLE_LIST
NO_COLORS = np.zeros((0, 4), dtype=np.float32)


def vertex_colors(counts: Sequence[int], rgbas: Sequence[Sequence[float]]) -> NDArray[np.float32]:
    """(Σ counts, 4) per-vertex colours: ``counts[i]`` vertices of colour ``rgbas[i]``."""
    return np.repeat(np.asarray(rgbas, dtype=np.float32), counts, axis=0)


def _floats(values: Sequence[float] | np.ndarray, n: int) -> list[float]:
    return [float(v) for v in np.asarray(values, dtype=np.float64).reshape(n)]


def marker_array(markers: Sequence[Marker]) -> object:
    """The ``visualization_msgs/msg/MarkerArray`` (rosbags message) of ``markers``."""
    cls: Any = suite_typestore().types[MARKER_ARRAY]
    return cls(markers=list(markers))


def marker_array_cdr(markers: Sequence[Marker]) -> bytes:
    """The CDR bytes of the ``MarkerArray`` of ``markers`` (their point and colour rows included)."""
    return cdr_writer(suite_typestore(), MARKER_ARRAY)(marker_array(markers))


def plain_marker_array(markers: Sequence[Marker]) -> object:
    """The same ``MarkerArray`` with a ``Point`` / ``ColorRGBA`` message per row: the form rosbags'
    ``serialize_cdr`` and ``convert.from_bag_message`` take (the readable route; tests, bench)."""
    store = suite_typestore()
    return as_plain(store, MARKER_ARRAY, marker_array(markers))


class MarkerSet:
    """The markers of one node, each kept per ``(ns, id)`` and updated every tick.

    Every method returns the updated marker, stamped ``t_ns`` (ADD, lifetime 0); ``rgba`` and
    ``scale`` are taken from the first call for that ``(ns, id)``.
    """

    def __init__(self, frame_id: str = WORLD_FRAME) -> None:
        self.frame_id = frame_id
        self._markers: dict[tuple[str, int], Marker] = {}

    def get(self, t_ns: int, ns: str, kind: int, rgba: Sequence[float], scale: Sequence[float],
            marker_id: int = 0) -> Marker:
        """The marker ``(ns, marker_id)`` (created on first use) stamped ``t_ns`` [ns]."""
        m = self._markers.get((ns, marker_id))
        if m is None:
            m = default_message(suite_typestore(), MARKER)
            m.header.frame_id, m.ns, m.id, m.type, m.action = self.frame_id, ns, marker_id, kind, Marker.ADD
            m.pose.orientation.w = 1.0
            m.color.r, m.color.g, m.color.b, m.color.a = _floats(rgba, 4)
            m.scale.x, m.scale.y, m.scale.z = _floats(scale, 3)
            m.points, m.colors = np.zeros((0, 3)), NO_COLORS  # numpy rows, see the module docstring
            self._markers[ns, marker_id] = m
        m.header.stamp.sec, m.header.stamp.nanosec = divmod(t_ns, 1_000_000_000)
        return m

    def line_list(self, t_ns: int, ns: str, segments: np.ndarray, rgba: Sequence[float], width: float,
                  colors: NDArray[np.float32] | None = None) -> Marker:
        """``LINE_LIST`` of segments (S, 2, 3), optionally with per-vertex colours (2 S, 4)."""
        return _with_points(self.get(t_ns, ns, LINE_LIST, rgba, (width, 0.0, 0.0)), segments, colors)

    def line_strip(self, t_ns: int, ns: str, pts: np.ndarray, rgba: Sequence[float], width: float) -> Marker:
        """``LINE_STRIP`` through points (K, 3)."""
        return _with_points(self.get(t_ns, ns, LINE_STRIP, rgba, (width, 0.0, 0.0)), pts)

    def sphere_list(self, t_ns: int, ns: str, centres: np.ndarray, rgba: Sequence[float], diameter: float,
                    colors: NDArray[np.float32] | None = None) -> Marker:
        """``SPHERE_LIST`` of centres (K, 3), optionally with per-sphere colours (K, 4)."""
        m = self.get(t_ns, ns, SPHERE_LIST, rgba, (diameter, diameter, diameter))
        return _with_points(m, centres, colors)

    def triangle_list(self, t_ns: int, ns: str, vertices: np.ndarray, rgba: Sequence[float]) -> Marker:
        """``TRIANGLE_LIST`` of vertices (3 T, 3)."""
        return _with_points(self.get(t_ns, ns, TRIANGLE_LIST, rgba, (1.0, 1.0, 1.0)), vertices)

    def cubes(self, t_ns: int, ns: str, centres: np.ndarray, quats: np.ndarray, sizes: np.ndarray,
              rgba: Sequence[float]) -> list[Marker]:
        """One ``CUBE`` per centre (K, 3), unit quaternion (x, y, z, w) (K, 4), size (K, 3); ids 0..K−1."""
        out = []
        for k, (c, q, s) in enumerate(zip(np.asarray(centres).tolist(), np.asarray(quats).tolist(),
                                          np.asarray(sizes).tolist(), strict=True)):
            m = self.get(t_ns, ns, CUBE, rgba, s, k)
            p, o = m.pose.position, m.pose.orientation
            p.x, p.y, p.z = c
            o.x, o.y, o.z, o.w = q
            out.append(m)
        return out

    def text(self, t_ns: int, ns: str, text: str, at: Sequence[float], height: float,
             rgba: Sequence[float] = (1.0, 1.0, 1.0, 1.0)) -> Marker:
        """``TEXT_VIEW_FACING`` ``text`` at ``at`` (text height [m])."""
        m = self.get(t_ns, ns, TEXT_VIEW_FACING, rgba, (0.0, 0.0, height))
        m.text = text
        m.pose.position.x, m.pose.position.y, m.pose.position.z = _floats(at, 3)
        return m


def _with_points(m: Marker, pts: np.ndarray, colors: NDArray[np.float32] | None = None) -> Marker:
    m.points = np.asarray(pts, dtype=np.float64).reshape(-1, 3)  # type: ignore[assignment]  # numpy rows
    if colors is not None:
        m.colors = colors  # type: ignore[assignment]  # numpy rows (K, 4), see the module docstring
    return m
