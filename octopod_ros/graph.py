"""The octopod's node graphs for the runner and the launch files.

``kinematics``: clock -> trajectory generator + gait scheduler -> IK.
``dynamics``: the same -> dynamics (static or dynamic Newton–Euler; minimum-norm torques, or the
contact QP with ``force_distribution='contact_qp'``).
``plant``: the same -> the MuJoCo plant executing the torques with one of the drive
:data:`CONTROLLERS` (feedforward + joint PD, PD only, feedforward only); with
``feedback='swing_pose'`` a controller node between the plan and the plant closes the loop on the
measured module poses (:mod:`octopod_ros.nodes.controller_node`).
All end with the visuals node (``/robot_description``, one MarkerArray per tick, the
foot forces in the dynamics and plant graphs), which draws the plan in the kinematics and dynamics
graphs and the plant's measured state in the plant graphs (its ``source``;
``visuals_source`` chooses the other). Everything the nodes publish is recorded,
with ``/clock``.

A graph is a chain of :class:`~closed_chain_sim.runtime.robot_graph.GraphNode` entries; a new
node is one more entry (its parameters reach it by name, its topics are recorded).
"""

from __future__ import annotations

import argparse
import json
from dataclasses import replace
from typing import Any

from closed_chain_sim.core.errors import ParameterError
from closed_chain_sim.core.validate import check_choice
from closed_chain_sim.runtime.graph import GraphSpec
from closed_chain_sim.runtime.params import ParamSpec, add_option
from closed_chain_sim.runtime.robot_graph import (
    GraphNode,
    assemble,
    digest,
    name_token,
    record_topics,
    run_name,
    tick_topics,
)

from . import topics
from .core.dynamics.contact_qp import DEFAULT_F_MIN, DEFAULT_MU, FORCE_DISTRIBUTIONS
from .core.plant.feedback import FEEDBACKS

TRAJECTORY = GraphNode('octopod_ros.nodes.trajectory_node:OctopodTrajectoryNode',
                       (topics.MODULE_POSE['module1'], topics.MODULE_POSE['module2'], topics.MODULE_REFERENCES))
GAIT = GraphNode('octopod_ros.nodes.gait_node:OctopodGaitNode', (topics.GAIT_PHASE, topics.FOOT_TARGETS))
IK = GraphNode('octopod_ros.nodes.ik_node:OctopodIKNode', (topics.JOINT_STATES, topics.JOINT_KINEMATICS))
DYNAMICS = GraphNode('octopod_ros.nodes.dynamics_node:OctopodDynamicsNode', (topics.TORQUE_COMMAND, topics.DYNAMICS))
VISUALS, DRAWN = 'octopod_ros.nodes.visuals_node:OctopodVisualsNode', ((topics.MARKERS,), (topics.ROBOT_DESCRIPTION,))
VISUALS_IK = GraphNode(VISUALS, *DRAWN, {'forces': False})
VISUALS_DYNAMICS = GraphNode(VISUALS, *DRAWN, {'forces': True})  # with the foot forces F07
VISUALS_PLANT = GraphNode(VISUALS, *DRAWN, {'forces': True, 'source': 'measured'})  # what the plant did
CONTROLLER = GraphNode('octopod_ros.nodes.controller_node:OctopodControllerNode', (topics.JOINT_COMMAND,))
PLANT = GraphNode('octopod_ros.nodes.plant_node:OctopodPlantNode',
                  (topics.MEASURED_JOINT_STATES, *topics.MEASURED_POSE_TOPICS, topics.CONTACTS, topics.TRACKING_ERROR))

CHAINS = {'kinematics': (TRAJECTORY, GAIT, IK, VISUALS_IK),
          'dynamics': (TRAJECTORY, GAIT, IK, DYNAMICS, VISUALS_DYNAMICS),
          'plant': (TRAJECTORY, GAIT, IK, DYNAMICS, PLANT, VISUALS_PLANT)}
FEEDBACK_CHAIN = (TRAJECTORY, GAIT, IK, DYNAMICS, CONTROLLER, PLANT, VISUALS_PLANT)
VISUALS_SOURCES = ('plan', 'measured')  # the visuals node's ``source`` choices
# the plant's tracking error of tick k is its last output of that tick (its measured pose of
# tick k + 1 is published earlier, so it cannot gate)
LOCKSTEP = {'kinematics': (topics.JOINT_STATES, topics.JOINT_KINEMATICS),
            'dynamics': (topics.TORQUE_COMMAND, topics.DYNAMICS),
            'plant': (topics.TRACKING_ERROR,)}
KINEMATIC_TOPICS = record_topics(CHAINS['kinematics'])
DYNAMIC_TOPICS = record_topics(CHAINS['dynamics'])
#: the recorded topics with one message per tick (all but ``/robot_description``)
KINEMATIC_TICK_TOPICS = tick_topics(CHAINS['kinematics'])
DYNAMIC_TICK_TOPICS = tick_topics(CHAINS['dynamics'])
PLANT_TOPICS = record_topics(CHAINS['plant'])
FEEDBACK_TOPICS = record_topics(FEEDBACK_CHAIN)
MODES = ('static', 'dynamic')
#: drive modes of the plant graph: the plant-node values they set (docs/decisions/octopod-plant-graph.md)
CONTROLLERS: dict[str, dict[str, Any]] = {
    'closed_loop': {'feedforward': True},                                              # τ_ff + PD
    'pd_only': {'feedforward': False},                                                 # PD, no τ_ff
    'open_loop': {'feedforward': True, 'kp': [0.0, 0.0, 0.0], 'kd': [0.0, 0.0, 0.0]},  # τ_ff only
}
#: plan and gait overrides of :func:`octopod_graph` (the trajectory and gait node parameters)
OVERRIDES = ('surface', 'curve', 'gamma_f', 'body_height', 'L_s', 'stride', 'h_sw', 'beta')


def octopod_graph(duration: float = 40.0, rate_hz: float = 100.0, mode: str = 'dynamic', graph: str = 'dynamics',
                  robot_description: str = '', *, force_distribution: str = 'min_norm', mu: float = DEFAULT_MU,
                  f_min: float = DEFAULT_F_MIN, controller: str = 'closed_loop', feedback: str = 'none',
                  plant: dict[str, Any] | None = None, visuals_source: str = '', **plan: Any) -> GraphSpec:
    """The graph of one walk, named after what was asked: curve, surface, duration, any other
    changed parameter, then the mode (and the contact QP with its non-default conditions), e.g.
    ``line_plane_40s_dynamic``, ``line_plane_10s_gamma_f0.75_static``,
    ``line_plane_4s_dynamic_contact_qp_mu0.8_fmin5``,
    ``curve-1f0c2a9e_surface-5b1d06c3_10s_kinematics`` (free-text expressions as a short hash,
    :func:`~closed_chain_sim.runtime.robot_graph.digest`) or, through the plant,
    ``line_plane_40s_dynamic_plant_closed_loop``, ``line_plane_40s_friction2_dynamic_plant_pd_only``,
    ``line_plane_40s_dynamic_contact_qp_plant_closed_loop_swing_pose``.

    Args:
        duration: walk duration = sim duration [s].
        rate_hz: tick rate of the clock and the plan [Hz].
        mode: ``'dynamic'`` or ``'static'`` (dynamics graph only).
        graph: ``'kinematics'``, ``'dynamics'`` or ``'plant'``.
        robot_description: robot YAML for the IK, dynamics and plant nodes ('' = default_params()).
        force_distribution, mu, f_min: the dynamics node's force distribution and contact conditions
            (``mu``, ``f_min`` are checked for ``min_norm`` too; a non-default value is named in the
            run either way, since the recorded contact violation depends on it).
        controller: plant graph: one of :data:`CONTROLLERS`.
        feedback: plant graph: ``'none'`` (the drives track the IK of the plan) or ``'swing_pose'``
            (the controller node re-solves the swing legs at the measured module poses,
            :func:`~octopod_ros.core.plant.feedback.swing_pose_targets`).
        plant: plant graph: plant-node parameters (``kp``, ``kd``, ``friction``, ``impratio``,
            ``internal_rate_hz``, ...; :class:`~octopod_ros.nodes.plant_node.OctopodPlantNode`);
            a value that differs from its default is named in the run.
        visuals_source: what the visuals node draws, ``'plan'`` or ``'measured'`` (the plant graph
            only); ``''``: the graph's own (measured with a plant, the plan otherwise). The
            non-default choice ends the run name (``..._visuals_plan``).
        **plan: plan overrides (``surface``, ``curve``, ``gamma_f``, ``body_height``, ``L_s``) and
            gait overrides (``stride``, ``h_sw``, ``beta``).

    Raises:
        ParameterError: unknown graph, mode, controller, feedback, visuals source or override,
            plant parameters or measured visuals without the plant graph, or gains given to the
            open loop (node parameters are checked by the runner).
    """
    check_choice('graph', graph, CHAINS)
    check_choice('mode', mode, MODES)
    unknown = set(plan) - set(OVERRIDES)
    if unknown:
        msg = f'octopod_graph: unknown override(s) {sorted(unknown)}; valid: {sorted(OVERRIDES)}'
        raise ParameterError(msg)
    plant_values = _plant_values(graph, controller, feedback, plant)
    if isinstance(plan.get('curve'), str):
        plan['curve'] = [plan['curve']]
    values: dict[str, Any] = {**plan, 'duration': duration, 'rate_hz': rate_hz}
    if robot_description:
        values['robot_description'] = robot_description
    if graph != 'kinematics':
        check_choice('force_distribution', force_distribution, FORCE_DISTRIBUTIONS)
        values.update(mode=mode, force_distribution=force_distribution, mu=mu, f_min=f_min)
    defaults = _defaults()
    curve, surface = values.get('curve', defaults['curve']), values.get('surface', defaults['surface'])
    from .nodes.common import CURVES

    curve_part = curve[0] if len(curve) == 1 and curve[0] in CURVES else f'curve-{digest(json.dumps(list(curve)))}'
    surface_part = 'plane' if surface == 'z' else f'surface-{digest(surface)}'
    named: tuple[str, ...] = ('curve', 'surface', 'duration', 'mode', 'force_distribution')
    last = 'kinematics' if graph == 'kinematics' else mode
    if graph != 'kinematics' and force_distribution != 'min_norm':  # the QP and its conditions follow the mode
        last += (f'_{force_distribution}' + (f'_mu{name_token(mu)}' if mu != DEFAULT_MU else '')
                 + (f'_fmin{name_token(f_min)}' if f_min != DEFAULT_F_MIN else ''))
        named += ('mu', 'f_min')
    extras = {k: v for k, v in values.items() if k not in named}
    if graph == 'plant':  # the drive mode and the feedback close the name; the plant values set by them do not
        last += f'_plant_{controller}' + ('' if feedback == 'none' else f'_{feedback}')
        extras.update({k: v for k, v in plant_values.items() if k not in {*CONTROLLERS[controller], 'drive_targets'}})
        values.update(plant_values)
    chain = FEEDBACK_CHAIN if graph == 'plant' and feedback != 'none' else CHAINS[graph]
    chain, last = _visuals(chain, graph, visuals_source, last)
    name = run_name(curve_part, surface_part, f'{duration:g}s', extras=extras, defaults=defaults, last=last)
    return assemble(name, chain, values, rate_hz=rate_hz, duration=duration, lockstep_topics=LOCKSTEP[graph])


def _visuals(chain: tuple[GraphNode, ...], graph: str, source: str, last: str) -> tuple[tuple[GraphNode, ...], str]:
    """The chain with the visuals node drawing ``source`` ('' = the graph's own), and the run name's
    last part (``_visuals_<source>`` when not the graph's own).

    Raises:
        ParameterError: an unknown source, or ``'measured'`` without the plant graph.
    """
    if source:
        check_choice('visuals_source', source, VISUALS_SOURCES)
    own = 'measured' if graph == 'plant' else 'plan'
    if not source or source == own:
        return chain, last
    if graph != 'plant':
        msg = f"visuals_source = 'measured' needs the plant graph (graph = {graph!r}): nothing is measured"
        raise ParameterError(msg)
    visuals = chain[-1]
    drawn = replace(visuals, fixed={**visuals.fixed, 'source': source})
    return (*chain[:-1], drawn), f'{last}_visuals_{source}'


def _plant_values(graph: str, controller: str, feedback: str, plant: dict[str, Any] | None) -> dict[str, Any]:
    """The plant-node values of a run: the drive mode's, the feedback's, then ``plant``.

    Raises:
        ParameterError: unknown controller or feedback, plant values without the plant graph,
            or gains for the open loop.
    """
    plant = dict(plant or {})
    if graph != 'plant' and (plant or controller != 'closed_loop' or feedback != 'none'):
        msg = f'controller, feedback and plant parameters {sorted(plant)} need the plant graph (graph = {graph!r})'
        raise ParameterError(msg)
    if graph != 'plant':
        return {}
    check_choice('controller', controller, CONTROLLERS)
    check_choice('feedback', feedback, FEEDBACKS)
    fixed = set(CONTROLLERS[controller]) & set(plant)
    if fixed:
        msg = f'controller = {controller!r} sets {sorted(fixed)} itself (Kp = Kd = 0 is the open loop); drop them'
        raise ParameterError(msg)
    targets = {'drive_targets': 'joint_command'} if feedback != 'none' else {}
    return {**CONTROLLERS[controller], **targets, **plant}


def _defaults() -> dict[str, Any]:
    """Parameter defaults of the octopod nodes by name (what a run name leaves out)."""
    from .nodes.dynamics_node import OctopodDynamicsNode
    from .nodes.gait_node import OctopodGaitNode
    from .nodes.plant_node import OctopodPlantNode

    return {**OctopodGaitNode.defaults(), **OctopodDynamicsNode.defaults(), **OctopodPlantNode.defaults()}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``run_graph octopod`` (help texts and defaults from the node parameters)."""
    from .nodes.common import GAIT_PARAMS, PLAN_PARAMS, ROBOT_PARAMS
    from .nodes.dynamics_node import OctopodDynamicsNode

    specs = {s.name: s for s in (*PLAN_PARAMS, *GAIT_PARAMS, *ROBOT_PARAMS, *OctopodDynamicsNode.PARAMS)}
    add_option(parser, specs['duration'], help='walk duration = sim duration [s]; > 0')
    add_option(parser, specs['rate_hz'], '--rate', help='tick rate of the clock and the plan [Hz]; > 0')
    parser.add_argument('--graph', default='dynamics', choices=list(CHAINS),
                        help='kinematics: trajectory + gait -> IK; dynamics: ... -> Newton–Euler dynamics; '
                             'plant: ... -> the MuJoCo plant executing the torques (default: dynamics)')
    add_option(parser, specs['mode'])
    add_option(parser, specs['force_distribution'])
    add_option(parser, specs['mu'])
    add_option(parser, specs['f_min'])
    add_option(parser, specs['surface'], help=f"{specs['surface'].help_text()}, e.g. 'z - 0.05*sin(2*x)'")
    add_option(parser, specs['curve'])
    for name in ('gamma_f', 'body_height', 'L_s', 'stride', 'h_sw', 'beta'):
        add_option(parser, specs[name], '--L-s' if name == 'L_s' else None)
    add_option(parser, specs['robot_description'])
    parser.add_argument('--controller', default='closed_loop', choices=list(CONTROLLERS),
                        help='plant graph: the drives, closed_loop = feedforward torque + joint PD, pd_only = PD '
                             'without the feedforward, open_loop = feedforward only (Kp = Kd = 0) '
                             '(default: closed_loop)')
    parser.add_argument('--feedback', default='none', choices=list(FEEDBACKS),
                        help='plant graph: none = the drives track the IK of the plan; swing_pose = the swing legs '
                             'track the IK at the measured module poses (feet land on the planned footholds) '
                             '(default: none)')
    for spec in _plant_specs():  # plant graph only
        add_option(parser, spec)
    parser.add_argument('--visuals-source', default='', choices=['', *VISUALS_SOURCES],
                        help="what the markers draw: plan or measured (the plant's state; plant graph only) "
                             "(default: measured in the plant graph, the plan otherwise)")


def _plant_specs() -> tuple[ParamSpec, ...]:
    """The plant-node parameters the runner exposes (the others come from the plan, or from
    ``--controller`` and ``--feedback``)."""
    from .nodes.plant_node import PLANT_PARAMS

    return tuple(s for s in PLANT_PARAMS if s.name not in ('drive_targets', 'feedforward'))


def graph_of_options(args: argparse.Namespace) -> GraphSpec:
    """The graph of parsed ``run_graph octopod`` options (only changed plan values are passed on)."""
    defaults = _defaults()
    plan = {k: getattr(args, k) for k in OVERRIDES if getattr(args, k) != defaults[k]}
    plant = {s.name: getattr(args, s.name) for s in _plant_specs() if getattr(args, s.name) != s.default}
    return octopod_graph(args.duration, args.rate_hz, args.mode, args.graph, args.robot_description,
                         force_distribution=args.force_distribution, mu=args.mu, f_min=args.f_min,
                         controller=args.controller, feedback=args.feedback, plant=plant,
                         visuals_source=args.visuals_source, **plan)


def graph_from_args(argv: list[str]) -> GraphSpec:
    """The graph of ``run_graph octopod`` options given as a list (``[]``: the defaults)."""
    parser = argparse.ArgumentParser(prog='run_graph octopod')
    add_arguments(parser)
    return graph_of_options(parser.parse_args(argv))
