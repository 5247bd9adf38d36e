"""Animation of an octopod walk from its bag: the robot walking in 3D with its feet (on the ground
dark, in the air yellow), the ground forces, the planned path and the surface patch, the camera
following the modules, drawn from ``/octopod/markers``; 120 frames at 12 fps by default (the 40 s
walk in 10 s).

It draws what the run's visuals node drew, so its source is the markers' (the caption names it):
in a plant run the measured robot — the plant's module poses and joint angles, its contact forces,
feet dark while in contact, the planned feet and module CGs as faint green points — and the plan
(planned poses, IK, computed F07, planned stance) in the kinematics and dynamics runs
(:mod:`octopod_ros.visuals.node`, ``source``).

CLI: ``python -m octopod_ros.visuals.animation <bag_dir> [--out FILE.gif] [--png FILE.png --at 0.5]``.
"""

from __future__ import annotations

import sys

from closed_chain_sim.visuals.animation import RobotAnimation, View
from octopod_ros.topics import MARKERS

ANIMATION = RobotAnimation(
    MARKERS,
    View(title='Octopod walker (Silva Rico 2009)', plane=None, limits=((0.8, 0.8), (0.65, 0.65), (-0.05, 0.45)),
         follow=('modules', 'modules/1'), size=(6.4, 4.2), pt_per_m=260.0, elev=22.0, azim=-58.0, zoom=1.5),
    fps=12.0, max_frames=120)
write_animation = ANIMATION.write_animation
write_frame = ANIMATION.write_frame

if __name__ == '__main__':
    sys.exit(ANIMATION.main('octopod_ros.visuals.animation'))
