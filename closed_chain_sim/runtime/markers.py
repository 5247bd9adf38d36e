"""The markers of a visuals node from numpy arrays (frame ``world``, sim-time stamps).

Many points per marker (``LINE_LIST``, ``SPHERE_LIST``, ``TRIANGLE_LIST``) rather than many
markers: an octopod tick is 10 markers. Every marker has lifetime 0 (until replaced) and a stable
``(ns, id)``, so a marker sent once or at a low rate (the path, the surface patch) stays in place
in RViz and Foxglove.

Speed (bench/bench_visuals.py, docs/decisions/visuals-marker-cdr.md): the markers are
:class:`~closed_chain_sim.runtime.marker_cdr.MarkerFields` holding numpy arrays, and the visuals
node writes the ``MarkerArray``'s CDR bytes from them directly
(:func:`~closed_chain_sim.runtime.marker_cdr.marker_array_cdr`): no Python object per point, and
rclpy publishes the bytes as they are.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from .marker_cdr import MarkerFields
from .messages import WORLD_FRAME

# visualization_msgs/Marker types (the message constants, without importing the message here)
CUBE, LINE_STRIP, LINE_LIST, SPHERE_LIST, TEXT_VIEW_FACING, TRIANGLE_LIST = 1, 4, 5, 7, 9, 11


def vertex_colors(counts: Sequence[int], rgbas: Sequence[Sequence[float]]) -> NDArray[np.float32]:
    """(Σ counts, 4) per-vertex colours: ``counts[i]`` vertices of colour ``rgbas[i]``."""
    return np.repeat(np.asarray(rgbas, dtype=np.float32), counts, axis=0)


def _floats(values: Sequence[float] | np.ndarray, n: int) -> tuple[float, ...]:
    return tuple(float(v) for v in np.asarray(values, dtype=np.float64).reshape(n))


class MarkerSet:
    """The markers of one node, each kept per ``(ns, id)`` and updated every tick.

    Every method returns the updated marker, stamped ``t_ns`` (ADD, lifetime 0); ``rgba`` and
    ``scale`` are taken from the first call for that ``(ns, id)``.
    """

    def __init__(self, frame_id: str = WORLD_FRAME) -> None:
        self.frame_id = frame_id
        self._markers: dict[tuple[str, int], MarkerFields] = {}

    def get(self, t_ns: int, ns: str, kind: int, rgba: Sequence[float], scale: Sequence[float],
            marker_id: int = 0) -> MarkerFields:
        """The marker ``(ns, marker_id)`` (created on first use) stamped ``t_ns`` [ns]."""
        m = self._markers.get((ns, marker_id))
        if m is None:
            m = MarkerFields(ns=ns, id=marker_id, type=kind, frame_id=self.frame_id, color=_floats(rgba, 4),
                             scale=_floats(scale, 3))
            self._markers[ns, marker_id] = m
        m.stamp_ns = t_ns
        return m

    def line_list(self, t_ns: int, ns: str, segments: np.ndarray, rgba: Sequence[float], width: float,
                  colors: NDArray[np.float32] | None = None) -> MarkerFields:
        """``LINE_LIST`` of segments (S, 2, 3), optionally with per-vertex colours (2 S, 4)."""
        return _with_points(self.get(t_ns, ns, LINE_LIST, rgba, (width, 0.0, 0.0)), segments, colors)

    def line_strip(self, t_ns: int, ns: str, pts: np.ndarray, rgba: Sequence[float], width: float) -> MarkerFields:
        """``LINE_STRIP`` through points (K, 3)."""
        return _with_points(self.get(t_ns, ns, LINE_STRIP, rgba, (width, 0.0, 0.0)), pts)

    def sphere_list(self, t_ns: int, ns: str, centres: np.ndarray, rgba: Sequence[float], diameter: float,
                    colors: NDArray[np.float32] | None = None) -> MarkerFields:
        """``SPHERE_LIST`` of centres (K, 3), optionally with per-sphere colours (K, 4)."""
        m = self.get(t_ns, ns, SPHERE_LIST, rgba, (diameter, diameter, diameter))
        return _with_points(m, centres, colors)

    def triangle_list(self, t_ns: int, ns: str, vertices: np.ndarray, rgba: Sequence[float]) -> MarkerFields:
        """``TRIANGLE_LIST`` of vertices (3 T, 3)."""
        return _with_points(self.get(t_ns, ns, TRIANGLE_LIST, rgba, (1.0, 1.0, 1.0)), vertices)

    def cubes(self, t_ns: int, ns: str, centres: np.ndarray, quats: np.ndarray, sizes: np.ndarray,
              rgba: Sequence[float]) -> list[MarkerFields]:
        """One ``CUBE`` per centre (K, 3), unit quaternion (x, y, z, w) (K, 4), size (K, 3); ids 0..K−1."""
        out = []
        for k, (c, q, s) in enumerate(zip(np.asarray(centres).tolist(), np.asarray(quats).tolist(),
                                          np.asarray(sizes).tolist(), strict=True)):
            m = self.get(t_ns, ns, CUBE, rgba, s, k)
            m.position, m.orientation = tuple(c), tuple(q)
            out.append(m)
        return out

    def text(self, t_ns: int, ns: str, text: str, at: Sequence[float], height: float,
             rgba: Sequence[float] = (1.0, 1.0, 1.0, 1.0)) -> MarkerFields:
        """``TEXT_VIEW_FACING`` ``text`` at ``at`` (text height [m])."""
        m = self.get(t_ns, ns, TEXT_VIEW_FACING, rgba, (0.0, 0.0, height))
        m.text = text
        m.position = _floats(at, 3)
        return m


def _with_points(m: MarkerFields, pts: np.ndarray, colors: NDArray[np.float32] | None = None) -> MarkerFields:
    m.points = np.asarray(pts, dtype=np.float64).reshape(-1, 3)
    if colors is not None:
        m.colors = colors
    return m
