"""Animations (GIF) and single frames (PNG) of a run, drawn from the markers recorded in its bag.

The robots' ``write_animation`` (``diamond_ros.visuals.animation``, ``octopod_ros.visuals.animation``)
choose a :class:`View`; this module reads at most ``max_frames`` ticks of the markers topic
(:func:`~closed_chain_sim.runtime.bags.bag_markers.read_marker_frames`), builds the matplotlib artists
once and only updates their data per frame (Agg canvas, no ``pyplot`` state), and encodes the
frames with Pillow (one adaptive palette per frame, GIF loop). Sim time is shown on every frame,
and the caption names what the markers were drawn from when the run's visuals node said so (a
``source`` text marker: the octopod's plan or the plant's measured state).
Format decision: GIF via Pillow (already a matplotlib dependency, pinned) —
docs/decisions/visuals-animations.md.

Marker kinds drawn: LINE_LIST (per-vertex colours), LINE_STRIP, SPHERE_LIST (per-point colours),
CUBE (edges) and, static in 3D, TRIANGLE_LIST (the surface patch, clipped to the view).
"""

from __future__ import annotations

import concurrent.futures
import multiprocessing
import os
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any, cast

import numpy as np

from closed_chain_sim.core.types import F64
from closed_chain_sim.runtime.bags.bag_markers import MarkerData, MarkerFrames, read_marker_frames

NICE = 10  # niceness of the AnimationWorker's process (the demo's runs go first)

LINE_STRIP, LINE_LIST, CUBE, SPHERE_LIST, TRIANGLE_LIST = 4, 5, 1, 7, 11  # visualization_msgs/Marker types


@dataclass(frozen=True)
class View:
    """How a robot is shown.

    Attributes:
        title: the first line of the caption (the run name is added).
        plane: 'xz' for a 2D view of the world x–z plane (the diamond), None for 3D.
        limits: ((x0, x1), (y0, y1), (z0, z1)) world box shown; in 3D with ``follow`` the x, y
            ranges are half-widths around the followed point; None (2D only): the box of every
            drawn point of the run plus a 5 % margin.
        follow: marker keys whose pose positions (averaged) the 3D view follows, or ().
        size: figure size [in] at ``dpi``.
        elev, azim: 3D camera angles [deg].
        zoom: 3D box zoom (matplotlib ``set_box_aspect``).
        pt_per_m: drawn size of a marker's width (line width, sphere diameter) [pt per m].
        skip: marker namespaces not drawn (e.g. 'sim_time': the caption shows it).
    """

    title: str
    plane: str | None
    limits: tuple[tuple[float, float], tuple[float, float], tuple[float, float]] | None
    follow: tuple[str, ...] = ()
    size: tuple[float, float] = (6.4, 4.0)
    dpi: int = 80
    elev: float = 22.0
    azim: float = -60.0
    pt_per_m: float = 400.0
    zoom: float = 1.0
    skip: tuple[str, ...] = ('sim_time',)


class _Scene:
    """Artists of one view, created on first use per marker key and updated per frame."""

    def __init__(self, view: View, data: MarkerFrames, caption: str) -> None:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        self.limits = limits = view.limits or _bounds(data)
        static = data.static
        self.view = view
        self.fig = Figure(figsize=view.size, dpi=view.dpi)
        self.canvas = FigureCanvasAgg(self.fig)
        three_d = view.plane is None
        self.ax: Any = cast(Any, self.fig.add_axes((-0.05, -0.12, 1.1, 1.12) if three_d else (0.12, 0.09, 0.85, 0.78),
                                                   projection='3d' if three_d else None))
        if three_d:
            self.ax.computed_zorder = False  # draw in the order below: ground, path, body, legs, forces
        self.text = self.fig.text(0.02, 0.97, caption, va='top', fontsize=9, family='monospace')
        self.artists: dict[Any, Any] = {}
        self.static = {k: m for k, m in static.items() if m.kind in (LINE_STRIP, TRIANGLE_LIST)}
        (x0, x1), (y0, y1), (z0, z1) = limits
        if three_d:
            self.ax.view_init(elev=view.elev, azim=view.azim)
            follow = bool(view.follow)  # the x, y limits are then half-widths
            self.ax.set_box_aspect((x0 + x1 if follow else x1 - x0, y0 + y1 if follow else y1 - y0, z1 - z0),
                                   zoom=view.zoom)
            if not follow:
                self.ax.set_xlim(x0, x1)
                self.ax.set_ylim(y0, y1)
            self.ax.set_zlim(z0, z1)
            self.ax.set_axis_off()  # the surface patch is the ground; 3D axes would double the render time
        else:
            self.ax.set_xlim(x0, x1)
            self.ax.set_ylim(z0, z1)
            self.ax.set_aspect('equal')
            self.ax.set_xlabel('x [m]', fontsize=8)
            self.ax.set_ylabel('z [m]', fontsize=8)
            self.ax.tick_params(labelsize=7)
            self.ax.grid(alpha=0.3)

    # -- projection helpers ------------------------------------------------------------------
    def _xy(self, pts: F64) -> F64:
        return pts[..., [0, 2]] if self.view.plane == 'xz' else pts

    def _window(self, frame: dict[str, MarkerData]) -> tuple[F64, F64] | None:
        """(lo, hi) (3,) of the 3D box followed this frame, or None (fixed limits)."""
        if self.view.plane is not None or not self.view.follow:
            return None
        centres = [frame[k].position for k in self.view.follow if k in frame]
        c = np.mean(centres, axis=0) if centres else np.zeros(3)
        (hx, _), (hy, _), (z0, z1) = self.limits
        return np.array([c[0] - hx, c[1] - hy, z0]), np.array([c[0] + hx, c[1] + hy, z1])

    # -- artists ---------------------------------------------------------------------------
    @staticmethod
    def _zorder(key: Any) -> int:
        name = key[0] if isinstance(key, tuple) else key
        return {'surface': 0, 'planned_path': 1, 'modules': 2, 'forces': 5, 'torques': 5}.get(name.split('/')[0], 3)

    def _lines(self, key: Any, width: float, dashed: bool = False) -> Any:
        if key not in self.artists:
            if self.view.plane is None:
                from mpl_toolkits.mplot3d.art3d import Line3DCollection

                coll = Line3DCollection([], linewidths=width, linestyles='--' if dashed else '-',
                                        zorder=self._zorder(key))
                self.ax.add_collection3d(coll, autolim=False, axlim_clip=True)
            else:
                from matplotlib.collections import LineCollection

                coll = LineCollection([], linewidths=width, linestyles='--' if dashed else '-')
                self.ax.add_collection(coll)
            self.artists[key] = coll
        return self.artists[key]

    def _polys(self, key: str, rgba: F64, edge: tuple[float, ...] | None = None) -> Any:
        if key not in self.artists:
            from mpl_toolkits.mplot3d.art3d import Poly3DCollection

            poly = Poly3DCollection([], facecolors=tuple(rgba), edgecolors=edge or (*tuple(0.7 * rgba[:3]), 1.0),
                                    linewidths=0.3, zorder=self._zorder(key))
            self.ax.add_collection3d(poly, autolim=False, axlim_clip=True)
            self.artists[key] = poly
        return self.artists[key]

    def _dots(self, key: Any, rgba: F64, size: float) -> Any:
        if key not in self.artists:
            style: dict[str, Any] = {'linestyle': 'none', 'marker': 'o', 'markersize': size, 'color': tuple(rgba),
                     'markeredgewidth': 0.0, 'zorder': 4}
            self.artists[key] = self.ax.plot([], [], [], axlim_clip=True, **style)[0] if self.view.plane is None \
                else self.ax.plot([], [], **style)[0]
        return self.artists[key]

    def _set_points(self, line: Any, pts: F64) -> None:
        if self.view.plane is None:
            line.set_data_3d(pts[:, 0], pts[:, 1], pts[:, 2])
        else:
            xy = self._xy(pts)
            line.set_data(xy[:, 0], xy[:, 1])

    def _segments(self, key: str, m: MarkerData, segs: F64, colors: F64) -> None:
        width = 1.0 if m.kind == CUBE else max(0.8, m.scale[0] * self.view.pt_per_m)  # a CUBE's scale is its size
        coll = self._lines(key, width)
        coll.set_segments(list(self._xy(segs)))
        coll.set_colors(colors)

    def draw(self, t_ns: int, frame: dict[str, MarkerData], caption: str) -> None:
        """Update every artist to ``frame`` and render it on the canvas."""
        window = self._window(frame)
        for key, m in frame.items():
            if key.split('/')[0] in self.view.skip or key in self.static:
                continue
            if m.kind == LINE_LIST:
                segs = m.points.reshape(-1, 2, 3)
                colors = m.colors[0::2] if m.colors is not None else np.broadcast_to(m.rgba, (len(segs), 4))
                self._segments(key, m, segs, colors)
            elif m.kind == LINE_STRIP:
                segs = np.stack([m.points[:-1], m.points[1:]], axis=1)
                self._segments(key, m, segs, np.broadcast_to(m.rgba, (len(segs), 4)))
            elif m.kind == SPHERE_LIST:
                colors = m.colors if m.colors is not None else np.broadcast_to(m.rgba, (len(m.points), 4))
                size = max(2.0, m.scale[0] * self.view.pt_per_m)
                for rgba in np.unique(colors, axis=0):  # one artist per colour (stance / swing feet)
                    pts = m.points[(colors == rgba).all(axis=1)]
                    self._set_points(self._dots((key, tuple(rgba)), rgba, size), pts)
                self._hide_missing(key, colors)
            elif m.kind == CUBE and self.view.plane is None:
                self._polys(key, m.rgba).set_verts(list(_box_faces(m)))
            elif m.kind == CUBE:
                faces = _box_faces(m)
                edges = np.stack([faces, np.roll(faces, -1, axis=1)], axis=2).reshape(-1, 2, 3)
                self._segments(key, m, edges, np.broadcast_to(m.rgba, (len(edges), 4)))
        self._draw_static(window)
        if window is not None:
            self.ax.set_xlim(window[0][0], window[1][0])
            self.ax.set_ylim(window[0][1], window[1][1])
        self.text.set_text(f'{caption}\nt = {t_ns * 1e-9:6.2f} s')
        self.canvas.draw()

    def _hide_missing(self, key: str, colors: F64) -> None:
        """Empty the dot artists of ``key`` whose colour is absent this frame."""
        present = {tuple(c) for c in np.unique(colors, axis=0)}
        for art_key, art in self.artists.items():
            if isinstance(art_key, tuple) and art_key[0] == key and art_key[1] not in present:
                self._set_points(art, np.empty((0, 3)))

    def _draw_static(self, window: tuple[F64, F64] | None) -> None:
        for key, m in self.static.items():
            if m.kind == TRIANGLE_LIST and self.view.plane is None:
                tris = m.points.reshape(-1, 3, 3)
                if window is not None:
                    c = tris.mean(axis=1)
                    inside = np.all((c[:, :2] >= window[0][:2]) & (c[:, :2] <= window[1][:2]), axis=1)
                    tris = tris[inside]
                self._polys(key, m.rgba, edge=(0.4, 0.37, 0.3, 0.5)).set_verts(list(tris))
            elif m.kind == LINE_STRIP:
                pts = m.points
                if window is not None:
                    out = np.any((pts[:, :2] < window[0][:2]) | (pts[:, :2] > window[1][:2]), axis=1)
                    pts = np.where(out[:, None], np.nan, pts)
                segs = np.stack([pts[:-1], pts[1:]], axis=1)
                segs = segs[~np.isnan(segs).any(axis=(1, 2))]
                coll = self._lines(key, 1.2, dashed=True)
                coll.set_segments(list(self._xy(segs)))
                coll.set_colors(np.broadcast_to(m.rgba, (len(segs), 4)))

    def image(self) -> Any:
        """The rendered canvas as a Pillow RGB image."""
        from PIL import Image

        w, h = self.canvas.get_width_height()
        return Image.frombuffer('RGBA', (w, h), self.canvas.buffer_rgba(), 'raw', 'RGBA', 0, 1).convert('RGB')


_FACES = np.array([[0, 1, 3, 2], [4, 5, 7, 6], [0, 1, 5, 4], [2, 3, 7, 6], [0, 2, 6, 4], [1, 3, 7, 5]])
"""Corner indices of the six faces of a box whose corner i has coordinates (bit 2, bit 1, bit 0) of i."""


def _box_faces(m: MarkerData) -> F64:
    """(6, 4, 3) faces of a CUBE marker (pose, scale) in world coordinates."""
    from scipy.spatial.transform import Rotation

    corners = np.array([[i, j, k] for i in (-0.5, 0.5) for j in (-0.5, 0.5) for k in (-0.5, 0.5)]) * m.scale
    world = np.asarray(corners @ Rotation.from_quat(m.quat).as_matrix().T + m.position, dtype=np.float64)
    faces: F64 = world[_FACES]
    return faces


def _bounds(data: MarkerFrames) -> tuple[tuple[float, float], tuple[float, float], tuple[float, float]]:
    """The box of every point drawn in ``data`` (frames and static markers), 5 % margin."""
    pts = np.concatenate([m.points for frame in (*data.frames, data.static) for m in frame.values()
                          if len(m.points)] or [np.zeros((1, 3))])
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    pad = 0.05 * np.maximum(hi - lo, 1e-3).max()
    return tuple((float(a - pad), float(b + pad)) for a, b in zip(lo, hi, strict=True))  # type: ignore[return-value]


def _frames(bag_dir: Path | str, topic: str, max_frames: int, view: View) -> tuple[MarkerFrames, str]:
    """The frames and the caption: title, run name, and the drawn ``source`` if the markers name it."""
    data = read_marker_frames(bag_dir, topic, max_frames)
    source = data.static.get('source')
    return data, f'{view.title} — {Path(bag_dir).name}' + (f'\n{source.text}' if source is not None else '')


def write_gif(bag_dir: Path | str, out_path: Path | str, topic: str, view: View, *, fps: float = 12.0,
              max_frames: int = 120) -> Path:
    """Render up to ``max_frames`` evenly spaced ticks of ``topic`` into a looping GIF.

    Returns:
        ``out_path``.

    Raises:
        ValueError: the bag has no ``topic`` messages, or ``fps`` / ``max_frames`` not positive.
    """
    if not (fps > 0 and max_frames >= 1):
        msg = f'fps = {fps!r}, max_frames = {max_frames!r}: both must be positive'
        raise ValueError(msg)
    data, caption = _frames(bag_dir, topic, max_frames, view)
    scene = _Scene(view, data, caption)
    images = []
    for t_ns, frame in zip(data.t_ns.tolist(), data.frames, strict=True):
        scene.draw(t_ns, frame, caption)
        images.append(scene.image().quantize(colors=96, method=2, dither=0))  # FASTOCTREE, no dithering
    out = Path(out_path)
    out.parent.mkdir(parents=True, exist_ok=True)
    images[0].save(out, save_all=True, append_images=images[1:], duration=round(1000.0 / fps), loop=0,
                   disposal=1)
    return out


def write_png(bag_dir: Path | str, out_path: Path | str, topic: str, view: View, *, at: float = 1.0) -> Path:
    """One frame as PNG: the tick at fraction ``at`` of the run (0 = first, 1 = last)."""
    data, caption = _frames(bag_dir, topic, 101, view)
    k = round(min(max(at, 0.0), 1.0) * (len(data.frames) - 1))
    scene = _Scene(view, data, caption)
    scene.draw(int(data.t_ns[k]), data.frames[k], caption)
    out = Path(out_path)
    out.parent.mkdir(parents=True, exist_ok=True)
    scene.image().quantize(colors=128, method=2, dither=0).save(out, optimize=True)
    return out


class AnimationWorker:
    """Renders animations in one worker process while the caller goes on (e.g. the next demo run).

    ``submit(fn, *args)`` queues ``fn(*args)`` (a module-level function); ``wait()`` returns the
    results in order (a failed render raises there). A fresh interpreter (``spawn``) is used: the
    caller may hold ROS/DDS threads that must not be forked. The worker runs at niceness
    :data:`NICE`, so a graph running meanwhile keeps the CPU it needs.
    """

    def __init__(self) -> None:
        self._pool = concurrent.futures.ProcessPoolExecutor(
            max_workers=1, mp_context=multiprocessing.get_context('spawn'),
            initializer=os.nice, initargs=(NICE,))  # below the runs: their wall times stay theirs
        self._futures: list[concurrent.futures.Future[Any]] = []

    def submit(self, fn: Callable[..., Any], *args: Any, **kwargs: Any) -> None:
        """Queue ``fn(*args, **kwargs)``."""
        self._futures.append(self._pool.submit(fn, *args, **kwargs))

    def wait(self) -> list[Any]:
        """Results of every submitted call, in order; shuts the worker down."""
        try:
            return [f.result() for f in self._futures]
        finally:
            self._pool.shutdown()


@dataclass(frozen=True)
class RobotAnimation:
    """A robot's animation: its markers topic, its view and its defaults (see the robots' modules)."""

    topic: str
    view: View
    fps: float
    max_frames: int

    def write_animation(self, bag_dir: Path | str, out_path: Path | str, *, fps: float | None = None,
                        max_frames: int | None = None) -> Path:
        """GIF of the run in ``bag_dir``: ≤ ``max_frames`` evenly spaced ticks at ``fps`` frames/s.

        Raises:
            ValueError: the bag has no markers topic of this robot (every graph records it).
        """
        return write_gif(bag_dir, out_path, self.topic, self.view, fps=fps or self.fps,
                         max_frames=max_frames or self.max_frames)

    def write_frame(self, bag_dir: Path | str, out_path: Path | str, *, at: float = 0.5) -> Path:
        """One PNG frame at fraction ``at`` of the run (the README's pictures)."""
        return write_png(bag_dir, out_path, self.topic, self.view, at=at)

    def main(self, prog: str, argv: list[str] | None = None) -> int:
        """``<prog> <bag_dir> [--out GIF] [--png PNG] [--at F] [--fps N] [--max-frames N]``; exit code."""
        import argparse
        import sys

        parser = argparse.ArgumentParser(prog=f'python -m {prog}', description='Animation (GIF) or one frame '
                                         '(PNG) of a run, drawn from the markers recorded in its bag.')
        parser.add_argument('bag_dir', type=Path)
        parser.add_argument('--out', type=Path, default=None, help='GIF path (default: <bag_dir>/animation.gif)')
        parser.add_argument('--png', type=Path, default=None, help='write one PNG frame instead')
        parser.add_argument('--at', type=float, default=0.5, help='frame of --png as a fraction of the run')
        parser.add_argument('--fps', type=float, default=None, help=f'frames per second (default {self.fps:g})')
        parser.add_argument('--max-frames', type=int, default=None, help=f'default {self.max_frames}')
        args = parser.parse_args(argv)
        try:
            if args.png is not None:
                print(self.write_frame(args.bag_dir, args.png, at=args.at))
            else:
                print(self.write_animation(args.bag_dir, args.out or args.bag_dir / 'animation.gif', fps=args.fps,
                                           max_frames=args.max_frames))
        except (ValueError, FileNotFoundError) as err:
            print(f'{prog}: error: {err}', file=sys.stderr)
            return 2
        return 0
