"""The diamond robot's node graphs for the runner.

``kinematics``: clock -> trajectory generator -> IK (issue 2).
``dynamics``: clock -> trajectory generator -> IK -> dynamics -> plant (issue 3), open loop or with
a feedback controller in the dynamics node.  Everything is recorded.
"""

from __future__ import annotations

import argparse
from typing import Any

from closed_chain_sim.core.errors import ParameterError
from closed_chain_sim.runtime.graph import GraphSpec, NodeSpec

from .nodes.common import TOPICS
from .nodes.visuals_node import VISUALS_TOPICS, visuals_spec

KINEMATIC_TOPICS = ('/clock', TOPICS['reference'], TOPICS['reference_point'], TOPICS['joint_states'],
                    TOPICS['joint_kinematics'])
DYNAMIC_TOPICS = (*KINEMATIC_TOPICS, TOPICS['torque_command'], TOPICS['dynamics'], TOPICS['measured_pose'],
                  TOPICS['measured_joint_states'], TOPICS['measured_point'], TOPICS['tracking_error'])
# Default feedback gains (docs/decisions.md): joint PD [N·m/rad, N·m·s/rad]; computed torque [1/s², 1/s].
DEFAULT_GAINS = {'none': (0.0, 0.0), 'pd': (5.0, 0.2), 'computed_torque': (400.0, 40.0)}
LOOP_NAMES = {'none': 'open_loop', 'pd': 'closed_loop', 'computed_torque': 'computed_torque'}


def diamond_graph(trajectory_set: str = 'T2', direction: str = 'right_to_left', *, duration: float = 3.0,
                  rate_hz: float = 100.0, graph: str = 'dynamics', controller: str = 'none',
                  gains: tuple[float, float] | None = None, robot: dict[str, Any] | None = None,
                  plant: dict[str, Any] | None = None) -> GraphSpec:
    """The graph of one run, named ``<set>_<direction>[_<open_loop|closed_loop|computed_torque>]``.

    Args:
        duration: traversal time T of the semi-ellipse = sim duration [s].
        graph: ``'kinematics'`` or ``'dynamics'``.
        controller: ``'none'``, ``'pd'`` or ``'computed_torque'`` (dynamics graph only).
        gains: (kp, kd); default :data:`DEFAULT_GAINS`.
        robot: robot-description overrides for every node (``inertia_about``, ``payload_mass``).
        plant: plant-only parameters (``initial_offset``, ``rtol``, ``atol``).
    """
    if graph not in ('kinematics', 'dynamics'):
        msg = f"graph = {graph!r}: expected 'kinematics' or 'dynamics'"
        raise ParameterError(msg)
    robot = dict(robot or {})
    traj = {'trajectory_set': trajectory_set, 'direction': direction, 'duration': float(duration), **robot}
    nodes = [NodeSpec('diamond_ros.nodes.trajectory_node:DiamondTrajectoryNode', traj),
             NodeSpec('diamond_ros.nodes.ik_node:DiamondIKNode', robot)]
    name = f'{trajectory_set}_{direction}'
    if graph == 'kinematics':
        return GraphSpec(run_name=name, nodes=(*nodes, visuals_spec(traj, measured=False)), rate_hz=rate_hz,
                         duration=float(duration), lockstep_topics=(TOPICS['joint_states'],),
                         record_topics=(*KINEMATIC_TOPICS, *VISUALS_TOPICS),
                         latched_topics=VISUALS_TOPICS[1:])
    if controller not in DEFAULT_GAINS:
        msg = f'controller = {controller!r}: expected one of {sorted(DEFAULT_GAINS)}'
        raise ParameterError(msg)
    kp, kd = gains if gains is not None else DEFAULT_GAINS[controller]
    nodes += [NodeSpec('diamond_ros.nodes.dynamics_node:DiamondDynamicsNode',
                       {**robot, 'controller': controller, 'kp': float(kp), 'kd': float(kd)}),
              NodeSpec('diamond_ros.nodes.plant_node:DiamondPlantNode',
                       {**robot, 'rate_hz': float(rate_hz),
                        'torque_hold': 'linear' if controller == 'none' else 'zoh', **(plant or {})}),
              visuals_spec(traj, measured=True)]
    return GraphSpec(run_name=f'{name}_{LOOP_NAMES[controller]}', nodes=tuple(nodes), rate_hz=rate_hz,
                     duration=float(duration),
                     lockstep_topics=(TOPICS['joint_states'], TOPICS['measured_joint_states']),
                     record_topics=(*DYNAMIC_TOPICS, *VISUALS_TOPICS), latched_topics=VISUALS_TOPICS[1:])


def graph_from_args(argv: list[str]) -> GraphSpec:
    """Parse the robot options of ``run_graph diamond ...``."""
    parser = argparse.ArgumentParser(prog='run_graph diamond')
    parser.add_argument('--set', dest='trajectory_set', default='T2', help='T1 or T2')
    parser.add_argument('--direction', default='right_to_left', help='right_to_left or left_to_right')
    parser.add_argument('--duration', type=float, default=3.0, help='traversal time [s]')
    parser.add_argument('--rate', type=float, default=100.0, help='tick rate [Hz]')
    parser.add_argument('--graph', default='dynamics', choices=['kinematics', 'dynamics'])
    parser.add_argument('--controller', default='none', help='none, pd or computed_torque')
    parser.add_argument('--kp', type=float, default=None)
    parser.add_argument('--kd', type=float, default=None)
    args = parser.parse_args(argv)
    gains = None if args.kp is None and args.kd is None else (
        args.kp or DEFAULT_GAINS.get(args.controller, (0.0, 0.0))[0],
        args.kd or DEFAULT_GAINS.get(args.controller, (0.0, 0.0))[1])
    return diamond_graph(args.trajectory_set, args.direction, duration=args.duration, rate_hz=args.rate,
                         graph=args.graph, controller=args.controller, gains=gains)
