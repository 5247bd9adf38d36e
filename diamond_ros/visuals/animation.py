"""Animation of a diamond run from its bag: the mechanism following its semi-ellipse in the world
x–z plane, with the tool trace, the planned path and the torque arrows (the idea of García
Gálvez 2008, Fig. 5.6), drawn from ``/diamond/markers``.

CLI: ``python -m diamond_ros.visuals.animation <bag_dir> [--out FILE.gif] [--png FILE.png]``.
"""

from __future__ import annotations

import sys
from pathlib import Path

from closed_chain_sim.visuals.animation import View, animation_cli, write_gif, write_png

TOPIC = '/diamond/markers'
VIEW = View(title='Diamond robot (García Gálvez 2008)', plane='xz', limits=None, size=(5.6, 4.4), pt_per_m=450.0)


def write_animation(bag_dir: Path | str, out_path: Path | str, *, fps: float = 15.0, max_frames: int = 60) -> Path:
    """GIF of the run in ``bag_dir`` (≤ ``max_frames`` evenly spaced ticks, ``fps`` frames/s).

    Raises:
        ValueError: the bag has no ``/diamond/markers`` (recorded by every diamond graph).
    """
    return write_gif(bag_dir, out_path, TOPIC, VIEW, fps=fps, max_frames=max_frames)


def write_frame(bag_dir: Path | str, out_path: Path | str, *, at: float = 0.5) -> Path:
    """One PNG frame at fraction ``at`` of the run (the README's picture)."""
    return write_png(bag_dir, out_path, TOPIC, VIEW, at=at)


if __name__ == '__main__':
    sys.exit(animation_cli('diamond_ros.visuals.animation', write_animation, write_frame))
