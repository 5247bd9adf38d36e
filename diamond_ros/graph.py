"""The diamond robot's node graphs for the runner and the launch files.

``kinematics``: clock -> trajectory generator -> IK.
``dynamics``: clock -> trajectory generator -> IK -> dynamics -> plant, open loop or with
a feedback controller in the dynamics node.  Both end with the visuals node
(``/robot_description`` and one MarkerArray per tick of the IK's joint states, or of the plant's
with the torque arrows).  Everything the nodes publish is recorded.

A graph is a chain of :class:`~closed_chain_sim.runtime.robot_graph.GraphNode` entries; a new
node is one more entry (its parameters reach it by name, its topics are recorded).
"""

from __future__ import annotations

import argparse
from typing import Any

from closed_chain_sim.core.errors import ParameterError
from closed_chain_sim.core.validate import check_choice
from closed_chain_sim.runtime.graph import GraphSpec
from closed_chain_sim.runtime.params import add_option
from closed_chain_sim.runtime.robot_graph import GraphNode, assemble, record_topics, run_name, tick_topics

from . import topics

TRAJECTORY = GraphNode('diamond_ros.nodes.trajectory_node:DiamondTrajectoryNode',
                       (topics.REFERENCE, topics.REFERENCE_POINT))
IK = GraphNode('diamond_ros.nodes.ik_node:DiamondIKNode', (topics.JOINT_STATES, topics.JOINT_KINEMATICS))
DYNAMICS = GraphNode('diamond_ros.nodes.dynamics_node:DiamondDynamicsNode', (topics.TORQUE_COMMAND, topics.DYNAMICS))
PLANT = GraphNode('diamond_ros.nodes.plant_node:DiamondPlantNode',
                  (topics.MEASURED_POSE, topics.MEASURED_JOINT_STATES, topics.MEASURED_POINT, topics.TRACKING_ERROR))
VISUALS, DRAWN = 'diamond_ros.nodes.visuals_node:DiamondVisualsNode', ((topics.MARKERS,), (topics.ROBOT_DESCRIPTION,))
VISUALS_IK = GraphNode(VISUALS, *DRAWN, {'source': 'reference', 'torques': False})  # draws the IK's joint states
VISUALS_PLANT = GraphNode(VISUALS, *DRAWN, {'source': 'measured', 'torques': True})  # the plant's, with torques

CHAINS = {'kinematics': (TRAJECTORY, IK, VISUALS_IK), 'dynamics': (TRAJECTORY, IK, DYNAMICS, PLANT, VISUALS_PLANT)}
LOCKSTEP = {'kinematics': (topics.JOINT_STATES,), 'dynamics': (topics.JOINT_STATES, topics.MEASURED_JOINT_STATES)}
KINEMATIC_TOPICS = record_topics(CHAINS['kinematics'])
DYNAMIC_TOPICS = record_topics(CHAINS['dynamics'])
#: the recorded topics with one message per tick (all but ``/robot_description``)
KINEMATIC_TICK_TOPICS = tick_topics(CHAINS['kinematics'])
DYNAMIC_TICK_TOPICS = tick_topics(CHAINS['dynamics'])

# Default feedback gains (docs/decisions/diamond-controllers.md): joint PD [N·m/rad, N·m·s/rad]; computed torque [1/s²,
# 1/s].
DEFAULT_GAINS = {'none': (0.0, 0.0), 'pd': (5.0, 0.2), 'computed_torque': (400.0, 40.0)}
LOOP_NAMES = {'none': 'open_loop', 'pd': 'closed_loop', 'computed_torque': 'computed_torque'}
DEFAULT_DURATION, DEFAULT_RATE = 3.0, 100.0


def diamond_graph(trajectory_set: str = 'T2', direction: str = 'right_to_left', *,
                  duration: float = DEFAULT_DURATION, rate_hz: float = DEFAULT_RATE, graph: str = 'dynamics',
                  controller: str = 'none', gains: tuple[float, float] | None = None,
                  robot: dict[str, Any] | None = None, plant: dict[str, Any] | None = None) -> GraphSpec:
    """The graph of one run, named ``<set>_<direction>[_<what else was asked>]_<loop>``, e.g.
    ``T2_right_to_left_open_loop`` or ``T2_right_to_left_5s_kp10_closed_loop``.

    Args:
        duration: traversal time T of the semi-ellipse = sim duration [s].
        graph: ``'kinematics'`` or ``'dynamics'``.
        controller: ``'none'``, ``'pd'`` or ``'computed_torque'`` (dynamics graph only).
        gains: (kp, kd); default :data:`DEFAULT_GAINS`.
        robot: robot-description overrides for every node (``inertia_about``, ``payload_mass``).
        plant: plant-only parameters (``initial_offset``, ``torque_hold``, ``rtol``, ``atol``).

    Raises:
        ParameterError: unknown graph or controller, or an override no node declares (node
            parameters are checked by the runner).
    """
    check_choice('graph', graph, CHAINS)
    robot, plant = dict(robot or {}), dict(plant or {})
    values: dict[str, Any] = {'trajectory_set': trajectory_set, 'direction': direction, 'duration': duration,
                              **robot}
    extras: dict[str, Any] = {**robot, **plant}
    if graph == 'dynamics':
        check_choice('controller', controller, sorted(DEFAULT_GAINS))
        kp, kd = gains if gains is not None else DEFAULT_GAINS[controller]
        values.update(controller=controller, kp=kp, kd=kd, rate_hz=rate_hz,
                      torque_hold='linear' if controller == 'none' else 'zoh', **plant)
        extras.update(kp=kp, kd=kd)
    elif plant:
        msg = f'plant parameters {sorted(plant)} need the dynamics graph'
        raise ParameterError(msg)
    parts = [trajectory_set, direction]
    parts += [f'{duration:g}s'] if duration != DEFAULT_DURATION else []
    parts += [f'{rate_hz:g}hz'] if rate_hz != DEFAULT_RATE else []
    kp0, kd0 = DEFAULT_GAINS.get(controller, (0.0, 0.0))
    name = run_name(*parts, extras=extras, defaults={**_defaults(), 'kp': kp0, 'kd': kd0},
                    last=LOOP_NAMES[controller] if graph == 'dynamics' else '')
    return assemble(name, CHAINS[graph], values, rate_hz=rate_hz, duration=duration, lockstep_topics=LOCKSTEP[graph])


def _defaults() -> dict[str, Any]:
    """Parameter defaults of the diamond nodes by name (what a run name leaves out)."""
    from .nodes.dynamics_node import DiamondDynamicsNode
    from .nodes.plant_node import DiamondPlantNode

    return {**DiamondDynamicsNode.defaults(), **DiamondPlantNode.defaults()}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``run_graph diamond`` (help texts and defaults from the node parameters)."""
    from .nodes.common import ROBOT_PARAMS, TRAJECTORY_PARAMS
    from .nodes.dynamics_node import DiamondDynamicsNode
    from .nodes.plant_node import DiamondPlantNode

    traj = {s.name: s for s in (*TRAJECTORY_PARAMS, *ROBOT_PARAMS)}
    dyn = {s.name: s for s in DiamondDynamicsNode.PARAMS}
    plant = {s.name: s for s in DiamondPlantNode.PARAMS}
    add_option(parser, traj['trajectory_set'], '--set')
    add_option(parser, traj['direction'])
    add_option(parser, traj['duration'], help='traversal time T = sim duration [s]; > 0')
    add_option(parser, plant['rate_hz'], '--rate', dest='rate_hz', help='tick rate of the clock [Hz]')
    parser.add_argument('--graph', default='dynamics', choices=list(CHAINS),
                        help='kinematics: trajectory -> IK; dynamics: ... -> dynamics -> plant '
                             '(default: dynamics)')
    add_option(parser, dyn['controller'])
    for gain in ('kp', 'kd'):
        add_option(parser, dyn[gain], default=None,
                   help=f'{dyn[gain].help_text()} (default: per controller, pd {DEFAULT_GAINS["pd"]}, '
                        f'computed_torque {DEFAULT_GAINS["computed_torque"]} as (kp, kd))')
    add_option(parser, traj['payload_mass'])
    add_option(parser, traj['inertia_about'])
    add_option(parser, plant['initial_offset'])


def graph_of_options(args: argparse.Namespace) -> GraphSpec:
    """The graph of parsed ``run_graph diamond`` options."""
    default_kp, default_kd = DEFAULT_GAINS.get(args.controller, (0.0, 0.0))
    gains = None if args.kp is None and args.kd is None else (
        default_kp if args.kp is None else args.kp, default_kd if args.kd is None else args.kd)
    robot = {'payload_mass': args.payload_mass, 'inertia_about': args.inertia_about}
    plant = {'initial_offset': list(args.initial_offset)} if args.graph == 'dynamics' else {}
    defaults = _defaults()
    return diamond_graph(args.trajectory_set, args.direction, duration=args.duration, rate_hz=args.rate_hz,
                         graph=args.graph, controller=args.controller, gains=gains,
                         robot={k: v for k, v in robot.items() if v != defaults[k]},
                         plant={k: v for k, v in plant.items() if v != defaults[k]})


def graph_from_args(argv: list[str]) -> GraphSpec:
    """The graph of ``run_graph diamond`` options given as a list (``[]``: the defaults)."""
    parser = argparse.ArgumentParser(prog='run_graph diamond')
    add_arguments(parser)
    return graph_of_options(parser.parse_args(argv))
