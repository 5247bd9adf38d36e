"""The diamond robot's node graph for the runner (issue 2: trajectory -> IK; issue 3 adds
dynamics -> plant)."""

from __future__ import annotations

import argparse

from closed_chain_sim.runtime.graph import GraphSpec, NodeSpec

from .nodes.common import TOPICS

KINEMATIC_TOPICS = ('/clock', TOPICS['reference'], TOPICS['reference_point'], TOPICS['joint_states'],
                    TOPICS['joint_kinematics'])


def diamond_graph(trajectory_set: str = 'T2', direction: str = 'right_to_left', *,
                  duration: float = 3.0, rate_hz: float = 100.0) -> GraphSpec:
    """Clock -> trajectory generator -> IK, all recorded (``<set>_<direction>``)."""
    traj = {'trajectory_set': trajectory_set, 'direction': direction, 'duration': float(duration)}
    nodes = (
        NodeSpec('diamond_ros.nodes.trajectory_node:DiamondTrajectoryNode', traj),
        NodeSpec('diamond_ros.nodes.ik_node:DiamondIKNode', {}),
    )
    return GraphSpec(run_name=f'{trajectory_set}_{direction}', nodes=nodes, rate_hz=rate_hz,
                     duration=float(duration), lockstep_topics=(TOPICS['joint_states'],),
                     record_topics=KINEMATIC_TOPICS)


def graph_from_args(argv: list[str]) -> GraphSpec:
    """Parse the robot options of ``run_graph diamond ...``."""
    parser = argparse.ArgumentParser(prog='run_graph diamond')
    parser.add_argument('--set', dest='trajectory_set', default='T2')
    parser.add_argument('--direction', default='right_to_left')
    parser.add_argument('--duration', type=float, default=3.0)
    parser.add_argument('--rate', type=float, default=100.0, help='tick rate [Hz]')
    args = parser.parse_args(argv)
    return diamond_graph(args.trajectory_set, args.direction, duration=args.duration, rate_hz=args.rate)
