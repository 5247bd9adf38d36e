"""Animation of an octopod walk from its bag: the robot walking in 3D with its feet (stance dark,
swing yellow), the ground forces, the planned path and the surface patch, the camera following
the modules, drawn from ``/octopod/markers``.

CLI: ``python -m octopod_ros.visuals.animation <bag_dir> [--out FILE.gif] [--png FILE.png]``.
"""

from __future__ import annotations

import sys
from pathlib import Path

from closed_chain_sim.visuals.animation import View, animation_cli, write_gif, write_png

TOPIC = '/octopod/markers'
VIEW = View(title='Octopod walker (Silva Rico 2009)', plane=None,
            limits=((0.8, 0.8), (0.65, 0.65), (-0.05, 0.45)), follow=('modules', 'modules/1'),
            size=(6.4, 4.2), pt_per_m=260.0, elev=22.0, azim=-58.0, zoom=1.5)


def write_animation(bag_dir: Path | str, out_path: Path | str, *, fps: float = 12.0, max_frames: int = 120) -> Path:
    """GIF of the walk in ``bag_dir`` (≤ ``max_frames`` evenly spaced ticks, ``fps`` frames/s).

    Raises:
        ValueError: the bag has no ``/octopod/markers`` (recorded by every octopod graph).
    """
    return write_gif(bag_dir, out_path, TOPIC, VIEW, fps=fps, max_frames=max_frames)


def write_frame(bag_dir: Path | str, out_path: Path | str, *, at: float = 0.5) -> Path:
    """One PNG frame at fraction ``at`` of the walk (the README's picture)."""
    return write_png(bag_dir, out_path, TOPIC, VIEW, at=at)


if __name__ == '__main__':
    sys.exit(animation_cli('octopod_ros.visuals.animation', write_animation, write_frame))
