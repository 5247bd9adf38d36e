"""``visualization_msgs/Marker`` builders from numpy arrays (frame ``world``, sim-time stamps).

Many points per marker (``LINE_LIST``, ``SPHERE_LIST``, ``TRIANGLE_LIST``) rather than many
markers: an octopod tick is 10 markers. Every marker has lifetime 0 (until
replaced) and a stable ``(ns, id)``, so a marker sent once or at a low rate (the path, the surface
patch) stays in place in RViz and Foxglove.

Speed (bench/bench_visuals.py): a :class:`MarkerSet` builds each ``(ns, id)`` marker once and
then only replaces its stamp, points, colours or pose (``publish`` serialises at once, so reuse is
safe; a Marker carries 13 nested messages, 10× the cost of its points' list here). Points are built
with the generated classes' public ``check_fields=False``, so a ``ROS_PYTHON_CHECK_FIELDS=1``
debugging session does not slow them 2.5×: every value comes from ``ndarray.tolist()``. Every
subscriber pays the deserialisation of each point and nested message again (the recorder: about
as much as building them), so per-vertex colours are used only where they save markers.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from builtin_interfaces.msg import Time
from geometry_msgs.msg import Point, Vector3
from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import Marker

from .messages import WORLD_FRAME


def points(arr: np.ndarray) -> list[Point]:
    """(K, 3) (or (..., 3), flattened) -> K ``geometry_msgs/Point``."""
    return [Point(x=x, y=y, z=z, check_fields=False)
            for x, y, z in np.asarray(arr, dtype=np.float64).reshape(-1, 3).tolist()]


def color(rgba: Sequence[float]) -> ColorRGBA:
    """``std_msgs/ColorRGBA`` of four floats in [0, 1]."""
    r, g, b, a = (float(v) for v in rgba)
    return ColorRGBA(r=r, g=g, b=b, a=a)


def vertex_colors(counts: Sequence[int], rgbas: Sequence[Sequence[float]]) -> list[ColorRGBA]:
    """Per-vertex colours: ``counts[i]`` vertices of colour ``rgbas[i]`` (one object per colour)."""
    out: list[ColorRGBA] = []
    for n, rgba in zip(counts, rgbas, strict=True):
        out += [color(rgba)] * n
    return out


class MarkerSet:
    """The markers of one node, each built once per ``(ns, id)`` and updated every tick.

    Every method returns the updated marker, stamped ``stamp`` (ADD, lifetime 0); ``rgba`` and
    ``scale`` are taken from the first call for that ``(ns, id)``.
    """

    def __init__(self, frame_id: str = WORLD_FRAME) -> None:
        self.frame_id = frame_id
        self._markers: dict[tuple[str, int], Marker] = {}

    def get(self, stamp: Time, ns: str, kind: int, rgba: Sequence[float], scale: Sequence[float],
            marker_id: int = 0) -> Marker:
        """The marker ``(ns, marker_id)`` (created on first use) with the new stamp."""
        msg = self._markers.get((ns, marker_id))
        if msg is None:
            msg = Marker(ns=ns, id=marker_id, type=kind, action=Marker.ADD, color=color(rgba))
            msg.header.frame_id = self.frame_id
            msg.scale = Vector3(x=float(scale[0]), y=float(scale[1]), z=float(scale[2]))
            msg.pose.orientation.w = 1.0
            self._markers[ns, marker_id] = msg
        msg.header.stamp = stamp
        return msg

    def line_list(self, stamp: Time, ns: str, segments: np.ndarray, rgba: Sequence[float], width: float,
                  colors: list[ColorRGBA] | None = None) -> Marker:
        """``LINE_LIST`` of segments (S, 2, 3), optionally with per-vertex colours (2 S)."""
        return self._with_points(self.get(stamp, ns, Marker.LINE_LIST, rgba, (width, 0.0, 0.0)), segments, colors)

    def line_strip(self, stamp: Time, ns: str, pts: np.ndarray, rgba: Sequence[float], width: float) -> Marker:
        """``LINE_STRIP`` through points (K, 3)."""
        return self._with_points(self.get(stamp, ns, Marker.LINE_STRIP, rgba, (width, 0.0, 0.0)), pts)

    def sphere_list(self, stamp: Time, ns: str, centres: np.ndarray, rgba: Sequence[float], diameter: float,
                    colors: list[ColorRGBA] | None = None) -> Marker:
        """``SPHERE_LIST`` of centres (K, 3), optionally with per-sphere colours (K)."""
        m = self.get(stamp, ns, Marker.SPHERE_LIST, rgba, (diameter, diameter, diameter))
        return self._with_points(m, centres, colors)

    def triangle_list(self, stamp: Time, ns: str, vertices: np.ndarray, rgba: Sequence[float]) -> Marker:
        """``TRIANGLE_LIST`` of vertices (3 T, 3)."""
        return self._with_points(self.get(stamp, ns, Marker.TRIANGLE_LIST, rgba, (1.0, 1.0, 1.0)), vertices)

    def cubes(self, stamp: Time, ns: str, centres: np.ndarray, quats: np.ndarray, sizes: np.ndarray,
              rgba: Sequence[float]) -> list[Marker]:
        """One ``CUBE`` per centre (K, 3), unit quaternion (x, y, z, w) (K, 4), size (K, 3); ids 0..K−1."""
        out = []
        for k, (c, q, s) in enumerate(zip(np.asarray(centres).tolist(), np.asarray(quats).tolist(),
                                          np.asarray(sizes).tolist(), strict=True)):
            m = self.get(stamp, ns, Marker.CUBE, rgba, s, k)
            _set_pose(m, c, q)
            out.append(m)
        return out

    def text(self, stamp: Time, ns: str, text: str, at: Sequence[float], height: float,
             rgba: Sequence[float] = (1.0, 1.0, 1.0, 1.0)) -> Marker:
        """``TEXT_VIEW_FACING`` ``text`` at ``at`` (text height [m])."""
        m = self.get(stamp, ns, Marker.TEXT_VIEW_FACING, rgba, (0.0, 0.0, height))
        m.text = text
        _set_pose(m, [float(v) for v in at], (0.0, 0.0, 0.0, 1.0))
        return m

    @staticmethod
    def _with_points(m: Marker, pts: np.ndarray, colors: list[ColorRGBA] | None = None) -> Marker:
        m.points = points(pts)
        if colors is not None:
            m.colors = colors
        return m


def _set_pose(m: Marker, xyz: Sequence[float], quat: Sequence[float]) -> None:
    p, o = m.pose.position, m.pose.orientation
    p.x, p.y, p.z = xyz
    o.x, o.y, o.z, o.w = quat
