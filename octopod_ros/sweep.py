"""The octopod's part of a sweep (``python -m closed_chain_sim.sweep``): its figures of merit,
the check of a spec before anything runs, the key of the work runs share (:func:`plan_key`: the
plan, its IK and its required friction are the same for every run of one walk, whatever its force
distribution, controller or plant), a run's cost (:func:`cost`: the ticks it simulates) and the
registry's :class:`SweepSupport` (the library path and the bag's figures are in
:mod:`octopod_ros.library_run`, imported when a run starts).

The figures are what a designer sizes an actuator and a body with (Silva Rico 2009, conclusions:
the torque each actuator must deliver and the force each body bears on the surfaces walked):

# figure                      meaning                                                   unit
# tau_peak_<joint>            peak |τ| commanded to the actuator (τ_ff of the dynamics)  N m
# rate_peak_<joint>           peak |θ̇| of the actuated joint in the plan's IK           rad/s
# effort_peak_<joint>         peak |τ| the plant's drive applied (τ_ff + PD)              N m
# F07_peak_<leg>              peak |F_07| ground -> foot of the force distribution       N
# F12_peak                    peak |F_12| module 1 -> module 2 at the spherical joint    N
# violation_ticks, _max       ticks outside the contact conditions (pull, f_min, μ); worst N
# cg_error_*, ..., pd_ff_ratio the plant's tracking (:data:`PLANT_METRICS`)              m, rad, N m
"""

from __future__ import annotations

import functools
from collections.abc import Mapping

from closed_chain_sim.core.errors import ParameterError
from closed_chain_sim.runtime.graph.graph import RosValue
from closed_chain_sim.sweep.figures import Figure, SweepSupport

from . import specs
from .core import ACTUATED_JOINT_NAMES, Curve, Surface
from .graph import octopod_graph
from .runspec import OctopodRun
from .topics import LEG_NAMES

__all__ = ['FIGURES', 'PLANT_METRICS', 'SWEEP', 'check', 'cost', 'plan_key']

#: the plant's figures (:func:`~octopod_ros.core.plant.plant_metrics` key -> column, unit, meaning)
PLANT_METRICS = {
    'final_error': ('cg_error_final', 'm', 'module-1 CG error |measured − planned| at the last tick'),
    'max_error': ('cg_error_max', 'm', 'largest module-1 CG error'),
    'rms_error': ('cg_error_rms', 'm', 'RMS module-1 CG error over the run'),
    'max_heading_error': ('heading_error_max', 'rad', 'largest |heading error| of module 1'),
    'max_roll_pitch_error': ('roll_pitch_error_max', 'rad', 'largest |roll| or |pitch| error of either module'),
    'max_stance_slip': ('stance_slip_max', 'm', 'largest slip of a touching stance foot'),
    'lost_contact_count': ('lost_contact_count', '', 'planned-stance feet without contact: episodes'),
    'lost_contact_time': ('lost_contact_time', 's', 'planned-stance feet without contact: total duration'),
    'rms_pd': ('rms_pd', 'N m', "RMS of the drives' PD share of the torque"),
    'rms_ff': ('rms_ff', 'N m', 'RMS of the commanded feedforward torque'),
    'pd_ff_ratio': ('pd_ff_ratio', '', 'rms_pd / rms_ff'),
}
_ACTUATOR_FIGURES = (('tau_peak', 'peak |tau|', 'N m', 'commanded torque (dynamics)'),
                     ('rate_peak', 'peak |rate|', 'rad/s', 'joint rate (plan IK)'),
                     ('effort_peak', 'peak |effort|', 'N m', 'torque the plant applied'))

#: every figure an octopod run reports (the columns of its rows)
FIGURES = (
    *(Figure(f'{prefix}_{joint}', unit, f'peak |{text}| of {joint}', 'actuator', joint, quantity)
      for prefix, quantity, unit, text in _ACTUATOR_FIGURES for joint in ACTUATED_JOINT_NAMES),
    *(Figure(f'F07_peak_{leg}', 'N', f'peak |F07| ground -> foot of {leg}', 'reaction', leg, 'peak |F|')
      for leg in LEG_NAMES),
    Figure('F12_peak', 'N', 'peak |F12| at the spherical joint', 'reaction', 'F12', 'peak |F|'),
    Figure('violation_ticks', '', 'ticks outside the contact conditions (pull, f_min, mu)'),
    Figure('violation_max', 'N', 'largest violation of the contact conditions'),
    Figure('mu_required_max', '', "the plan's required friction: the largest mu* over its ticks (inf: a tick no "
                                   'mu makes contact-feasible)'),
    Figure('mu_required_t', 's', 'when the plan needs mu_required_max'),
    *(Figure(column, unit, text) for column, unit, text in PLANT_METRICS.values()),
)


@functools.lru_cache(maxsize=256)
def _parse(flag: str, expressions: tuple[str, ...]) -> None:
    try:
        if flag == '--surface':
            Surface(expressions[0])
        else:
            Curve(*expressions)
    except ParameterError as err:
        msg = f'{flag}: {err}'
        raise ParameterError(msg) from err


def check(run: OctopodRun) -> None:
    """The walk's free-text expressions parse: the surface, and a curve given as three expressions
    (each distinct expression parsed once).

    Raises:
        ParameterError: an expression the parser refuses (``--surface`` or ``--curve`` named).
    """
    _parse('--surface', (run.plan.surface,))
    if len(run.plan.curve) == 3:
        _parse('--curve', run.plan.curve)


def plan_key(run: OctopodRun, values: Mapping[str, Mapping[str, RosValue]] | None = None) -> str:
    """What the plan, the IK and the required friction of ``run`` are functions of: the gait and IK
    nodes' parameter values in its graph (the nodes that build the plan and the robot model) and
    the part of the walk simulated. Runs of one key differ only past the IK (force distribution,
    friction of the contact QP, controller, plant).

    Args:
        values: each node's parameter values in the run's graph, by node name (None: built).
    """
    if values is None:
        values = {node.name: node.parameters for node in octopod_graph(run).nodes}
    return repr((values.get(specs.GAIT.name), values.get(specs.IK.name), run.simulated))


def cost(run: OctopodRun) -> float:
    """A run's cost for the order of a sweep's tasks: the seconds of walk it simulates (the ticks;
    its required friction, the IK and the dynamics are each per tick)."""
    return run.simulated


#: the octopod's entry in the sweep (on its registry entry, :mod:`octopod_ros.robot`)
SWEEP: SweepSupport[OctopodRun] = SweepSupport.of_module(FIGURES, 'octopod_ros.library_run', check, share=plan_key,
                                                         cost=cost)
