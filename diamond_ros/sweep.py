"""The diamond's part of a sweep (``python -m closed_chain_sim.sweep``): its figures of merit and
the registry's :class:`SweepSupport` (the library path and the bag's figures are in
:mod:`diamond_ros.library_run`, imported when a run starts).

The figures size the two actuators for a trajectory, payload and controller (García Gálvez 2008,
ch. 5: the torques τ2, τ4 the motors must give, and how well the tool tracks the semi-ellipse):

# figure                 meaning                                                          unit
# tau_peak_<joint>       peak |τ| commanded to the actuator (feedforward + feedback)       N m
# rate_peak_<joint>      peak |θ̇| of the actuated joint in the reference's IK             rad/s
# error_rms, _max, _final the tracking error |measured − reference| of the tool point      m
"""

from __future__ import annotations

from closed_chain_sim.sweep.figures import Figure, SweepSupport

from .core import ACTUATED_JOINT_NAMES
from .runspec import DiamondRun

__all__ = ['FIGURES', 'SWEEP']

#: every figure a diamond run reports (the columns of its rows)
FIGURES = (
    *(Figure(f'tau_peak_{joint}', 'N m', f'peak |commanded torque| of {joint}', 'actuator', joint, 'peak |tau|')
      for joint in ACTUATED_JOINT_NAMES),
    *(Figure(f'rate_peak_{joint}', 'rad/s', f'peak |joint rate (IK)| of {joint}', 'actuator', joint, 'peak |rate|')
      for joint in ACTUATED_JOINT_NAMES),
    Figure('error_rms', 'm', 'RMS tracking error of the tool point'),
    Figure('error_max', 'm', 'largest tracking error of the tool point'),
    Figure('error_final', 'm', 'tracking error at the last tick'),
)


#: the diamond's entry in the sweep (on its registry entry, :mod:`diamond_ros.robot`)
SWEEP: SweepSupport[DiamondRun] = SweepSupport.of_module(FIGURES, 'diamond_ros.library_run')
