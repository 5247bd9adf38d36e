"""CDR bytes of a ``visualization_msgs/MarkerArray`` written straight from numpy arrays.

The visuals nodes' fast path (bench/bench_visuals.py, docs/decisions/visuals-marker-cdr.md). Built as rclpy
objects, every ``geometry_msgs/Point`` of a marker costs a Python object and, on ``publish``, a
conversion through its Python properties: about 3 µs a point, most of a 244-point octopod tick.
In CDR a ``Point[]`` is a uint32 count then, 8-byte aligned, three float64 per point — the bytes
of a C-ordered (K, 3) float64 array — and a ``ColorRGBA[]`` the bytes of a (K, 4) float32 array.
:func:`marker_array_cdr` writes the whole MarkerArray in that layout and rclpy publishes the bytes
as they are (``Publisher.publish`` takes serialised bytes). Encoding: plain CDR little endian
(encapsulation ``00 01 00 00``, as rmw_fastrtps), every field aligned to its size from the start of
the payload, padding zeroed (rclpy's own serialiser leaves it unset), no trailing padding: the
bytes equal rosbags' ``serialize_cdr`` of the same message (tested, with rclpy reading them back).

Fields a :class:`MarkerFields` does not carry keep their defaults: action ADD, lifetime 0 (until
replaced), not frame-locked, no texture, UV coordinates or mesh.
"""

from __future__ import annotations

import struct
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from functools import cache
from typing import Any

import numpy as np
from numpy.typing import NDArray

from closed_chain_sim.core.types import F64

F32 = NDArray[np.float32]

ENCAPSULATION = b'\x00\x01\x00\x00'  # CDR little endian, options 0
_U32 = struct.Struct('<I')
_TIME = struct.Struct('<iI')                  # builtin_interfaces/Time, /Duration
_ID_TYPE_ACTION = struct.Struct('<3i')
# From the 8-aligned pose on: Pose (position 3, orientation 4) and scale 3 as float64, color (4
# float32), lifetime (Duration), frame_locked (bool), 3 bytes of padding and the points' count.
_BODY = struct.Struct('<10d4fiIB3xI')
ADD = 0
@dataclass(slots=True)
class MarkerFields:
    """What a visuals node sets of one ``visualization_msgs/Marker`` (frame, stamp, geometry)."""

    ns: str
    id: int
    type: int                       # Marker.LINE_LIST (5), SPHERE_LIST (7), CUBE (1), ...
    frame_id: str
    stamp_ns: int = 0               # header stamp [ns]
    position: tuple[float, ...] = (0.0, 0.0, 0.0)          # pose position [m]
    orientation: tuple[float, ...] = (0.0, 0.0, 0.0, 1.0)  # pose orientation x, y, z, w
    scale: tuple[float, ...] = (1.0, 1.0, 1.0)
    color: tuple[float, ...] = (1.0, 1.0, 1.0, 1.0)        # RGBA in [0, 1]
    points: F64 = field(default_factory=lambda: np.zeros((0, 3)))   # (K, 3) [m]
    colors: F32 | None = None      # (K, 4) per-point RGBA, or None (the marker's colour)
    text: str = ''


class _Writer:
    """A growing CDR payload: aligned primitive writes, offsets counted from ``origin`` (the end of
    the encapsulation header, or 0 for a chunk that goes to a 4-aligned offset)."""

    __slots__ = ('buf', 'origin')

    def __init__(self, head: bytes = b'') -> None:
        self.buf = bytearray(head)
        self.origin = len(head)

    def align(self, size: int) -> None:
        pad = -(len(self.buf) - self.origin) % size
        if pad:
            self.buf += bytes(pad)

    def pack(self, fmt: struct.Struct, size: int, *values: float) -> None:
        """``values`` packed by ``fmt``, its first member aligned to ``size`` bytes."""
        self.align(size)
        self.buf += fmt.pack(*values)

    def string(self, text: str) -> None:
        data = text.encode()
        self.pack(_U32, 4, len(data) + 1)
        self.buf += data
        self.buf += b'\x00'


def _chunk(write: Callable[[_Writer], None]) -> bytes:
    """The bytes ``write`` gives at a 4-aligned offset (4-byte fields, strings and sequences only:
    their padding depends on the offset modulo 4 alone)."""
    w = _Writer()
    write(w)
    return bytes(w.buf)


@cache
def _head(frame_id: str, ns: str, marker_id: int, kind: int) -> bytes:
    """header.frame_id, ns, id, type, action (after the 8-byte stamp)."""
    def write(w: _Writer) -> None:
        w.string(frame_id)
        w.string(ns)
        w.pack(_ID_TYPE_ACTION, 4, marker_id, kind, ADD)
    return _chunk(write)


def _texture_to_uv(w: _Writer) -> None:
    w.string('')                     # texture_resource
    w.pack(_TIME, 4, 0, 0)           # texture (sensor_msgs/CompressedImage): header.stamp,
    w.string('')                     #   header.frame_id,
    w.string('')                     #   format,
    w.pack(_U32, 4, 0)               #   data (uint8[])
    w.pack(_U32, 4, 0)               # uv_coordinates


def _after_text(w: _Writer) -> None:
    w.string('')                     # mesh_resource
    w.string('')                     # mesh_file.filename
    w.pack(_U32, 4, 0)               # mesh_file.data
    w.buf += b'\x00'                 # mesh_use_embedded_materials false


_TEXTURE_TO_UV, _AFTER_TEXT = _chunk(_texture_to_uv), _chunk(_after_text)


def _write_marker(w: _Writer, m: MarkerFields) -> None:
    """One Marker in its field order (visualization_msgs/msg/Marker, ROS 2 Jazzy); the parts that
    do not change between ticks are bytes computed once (:func:`_head`, the texture..uv chunk)."""
    w.pack(_TIME, 4, *divmod(m.stamp_ns, 1_000_000_000))     # header.stamp
    w.buf += _head(m.frame_id, m.ns, m.id, m.type)
    points = np.ascontiguousarray(m.points, dtype='<f8').reshape(-1, 3)
    w.pack(_BODY, 8, *m.position, *m.orientation, *m.scale, *m.color, 0, 0, 0, len(points))
    w.buf += points.tobytes()                                 # 8-aligned: _BODY ends on a multiple of 8
    colors = np.zeros((0, 4), '<f4') if m.colors is None else np.ascontiguousarray(m.colors, dtype='<f4')
    w.buf += _U32.pack(len(colors))                           # 4-aligned after the points
    w.buf += colors.tobytes()
    w.buf += _TEXTURE_TO_UV
    w.string(m.text)
    w.align(4)
    w.buf += _AFTER_TEXT


def marker_array_cdr(markers: Sequence[MarkerFields]) -> bytes:
    """The CDR bytes of ``visualization_msgs/MarkerArray(markers)``."""
    w = _Writer(ENCAPSULATION)
    w.pack(_U32, 4, len(markers))
    for m in markers:
        _write_marker(w, m)
    return bytes(w.buf)


def marker_array_message(markers: Sequence[MarkerFields]) -> Any:
    """The same ``MarkerArray`` as rclpy objects, field by field: the readable route that
    :func:`marker_array_cdr` is tested equal to (and the bench's baseline)."""
    from geometry_msgs.msg import Point
    from std_msgs.msg import ColorRGBA
    from visualization_msgs.msg import Marker, MarkerArray

    out = []
    for f in markers:
        m = Marker(ns=f.ns, id=f.id, type=f.type, action=ADD, text=f.text)
        m.header.frame_id = f.frame_id
        m.header.stamp.sec, m.header.stamp.nanosec = divmod(f.stamp_ns, 1_000_000_000)
        p, o, s = m.pose.position, m.pose.orientation, m.scale
        p.x, p.y, p.z = f.position
        o.x, o.y, o.z, o.w = f.orientation
        s.x, s.y, s.z = f.scale
        m.color = ColorRGBA(r=f.color[0], g=f.color[1], b=f.color[2], a=f.color[3])
        m.points = [Point(x=x, y=y, z=z) for x, y, z in np.asarray(f.points, dtype=np.float64).reshape(-1, 3).tolist()]
        if f.colors is not None:
            m.colors = [ColorRGBA(r=r, g=g, b=b, a=a) for r, g, b, a in np.asarray(f.colors, np.float32).tolist()]
        out.append(m)
    return MarkerArray(markers=out)
