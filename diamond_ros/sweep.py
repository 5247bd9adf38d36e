"""The diamond's part of a sweep (``python -m closed_chain_sim.sweep``): its figures of merit, a
run's cost (:func:`cost`: the longest runs start first) and the registry's :class:`SweepSupport`
(the library path and the bag's figures are in :mod:`diamond_ros.library_run`, imported when a
run starts).

The figures size the two actuators for a trajectory, payload and controller (García Gálvez 2008,
ch. 5: the torques τ2, τ4 the motors must give, and how well the tool tracks the semi-ellipse):

# figure                 meaning                                                          unit
# tau_peak_<joint>       peak |τ| commanded to the actuator (feedforward + feedback)       N m
# rate_peak_<joint>      peak |θ̇| of the actuated joint in the reference's IK             rad/s
# error_rms, _max, _final the tracking error |measured − reference| of the tool point      m
# the cycle graph's (the pick-and-place cycles, docs/diamond-pick-and-place.md):
# cycles_per_minute      60 / the cycle time                                               1/min
# placement_error_max    the largest |measured − B| at the place stamps                    m
# saturated_ticks        ticks the drive clipped at tau_max                                1
# applied_tau_peak       max |τ| the drive applied                                         N m
# energy_per_cycle       Σ |τ_j θ̇_j| dt / cycles                                           J
"""

from __future__ import annotations

from closed_chain_sim.sweep.figures import Figure, SweepSupport

from .core import ACTUATED_JOINT_NAMES
from .runspec import DiamondRun

__all__ = ['CYCLE_FIGURES', 'FIGURES', 'SWEEP', 'cost']

#: the figures only the cycle graph has (NaN in a semi-ellipse run's row)
CYCLE_FIGURES = ('cycles_per_minute', 'placement_error_max', 'saturated_ticks', 'applied_tau_peak',
                 'energy_per_cycle')

#: every figure a diamond run reports (the columns of its rows)
FIGURES = (
    *(Figure(f'tau_peak_{joint}', 'N m', f'peak |commanded torque| of {joint}', 'actuator', joint, 'peak |tau|')
      for joint in ACTUATED_JOINT_NAMES),
    *(Figure(f'rate_peak_{joint}', 'rad/s', f'peak |joint rate (IK)| of {joint}', 'actuator', joint, 'peak |rate|')
      for joint in ACTUATED_JOINT_NAMES),
    Figure('error_rms', 'm', 'RMS tracking error of the tool point'),
    Figure('error_max', 'm', 'largest tracking error of the tool point'),
    Figure('error_final', 'm', 'tracking error at the last tick'),
    Figure('cycles_per_minute', '1/min', 'pick-and-place cycles per minute (cycle graph)'),
    Figure('placement_error_max', 'm', 'largest placement error at the place point B (cycle graph)'),
    Figure('saturated_ticks', '', 'ticks the drive clipped at tau_max (cycle graph)'),
    Figure('applied_tau_peak', 'N m', 'peak |torque| the drive applied (cycle graph)'),
    Figure('energy_per_cycle', 'J', 'actuator work per cycle (cycle graph)'),
)


def cost(run: DiamondRun) -> float:
    """A run's cost for the order of a sweep's tasks: the seconds of the semi-ellipse it simulates
    (the ticks), or the cycle graph's number of cycles (a sweep's cycle runs are ordered among
    themselves)."""
    return float(run.cycle.cycles) if run.graph.graph == 'cycle' else run.plan.duration


#: the diamond's entry in the sweep (on its registry entry, :mod:`diamond_ros.robot`)
SWEEP: SweepSupport[DiamondRun] = SweepSupport.of_module(FIGURES, 'diamond_ros.library_run', cost=cost)
