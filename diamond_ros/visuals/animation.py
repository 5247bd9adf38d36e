"""Animation of a diamond run from its bag: the mechanism following its semi-ellipse in the world
x–z plane, with the tool trace, the planned path and the torque arrows (the idea of García
Gálvez 2008, Fig. 5.6), drawn from ``/diamond/markers``; 60 frames at 15 fps by default.

CLI: ``python -m diamond_ros.visuals.animation <bag_dir> [--out FILE.gif] [--png FILE.png --at 0.5]``.
"""

from __future__ import annotations

import sys

from closed_chain_sim.visuals.animation import RobotAnimation, View
from diamond_ros.topics import MARKERS

ANIMATION = RobotAnimation(
    MARKERS,
    View(title='Diamond robot (García Gálvez 2008)', plane='xz', limits=None, size=(5.6, 4.4), pt_per_m=450.0),
    fps=15.0, max_frames=60)
write_animation = ANIMATION.write_animation
write_frame = ANIMATION.write_frame

if __name__ == '__main__':
    sys.exit(ANIMATION.main('diamond_ros.visuals.animation'))
