"""The octopod's node graphs for the runner.

``kinematics``: clock -> trajectory generator + gait scheduler -> IK.
``dynamics``: the same -> dynamics (static or dynamic Newton–Euler, minimum-norm torques).
``plant``: the same -> the MuJoCo plant executing the torques (issue 14), with one of the
:data:`CONTROLLERS` (feedforward + PD, PD only, feedforward only).
Everything the graph publishes is recorded, with ``/clock``.
"""

from __future__ import annotations

import argparse
from typing import Any

from closed_chain_sim.core.errors import ParameterError
from closed_chain_sim.runtime.graph import GraphSpec, NodeSpec

from .nodes.common import FOOT_TARGET_TOPICS, GAIT_PARAMS, PLAN_PARAMS, TOPICS

PLANNER_TOPICS = (TOPICS['module1_pose'], TOPICS['module2_pose'], TOPICS['module1_reference_point'],
                  TOPICS['module2_reference_point'], TOPICS['gait_phase'], *FOOT_TARGET_TOPICS)
KINEMATIC_TOPICS = ('/clock', *PLANNER_TOPICS, TOPICS['joint_states'], TOPICS['joint_kinematics'])
DYNAMIC_TOPICS = (*KINEMATIC_TOPICS, TOPICS['torque_command'], TOPICS['dynamics'])
PLANT_TOPICS = (TOPICS['measured_joint_states'], TOPICS['module1_measured_pose'], TOPICS['module2_measured_pose'],
                TOPICS['contacts'], TOPICS['tracking_error'])
#: plant drive modes: parameter overrides of the plant node (docs/decisions.md, issue 14)
CONTROLLERS: dict[str, dict[str, Any]] = {
    'closed_loop': {'feedforward': True},                                       # τ_ff + PD
    'pd_only': {'feedforward': False},                                          # PD, no τ_ff
    'open_loop': {'feedforward': True, 'kp': [0.0, 0.0, 0.0], 'kd': [0.0, 0.0, 0.0]},  # τ_ff only
}
_PLAN_KEYS = {p.name for p in PLAN_PARAMS}
_GAIT_KEYS = {p.name for p in GAIT_PARAMS}


def octopod_graph(duration: float = 40.0, rate_hz: float = 100.0, mode: str = 'dynamic', graph: str = 'dynamics',
                  robot_description: str = '', controller: str = 'closed_loop', plant: dict[str, Any] | None = None,
                  run_name: str | None = None, **plan: Any) -> GraphSpec:
    """The graph of one walk, named e.g. ``line_plane_40s_dynamic`` (``..._kinematics``).

    Args:
        duration: walk duration = sim duration [s].
        rate_hz: tick rate of the clock and the plan [Hz].
        mode: ``'dynamic'`` or ``'static'`` (dynamics graph only).
        graph: ``'kinematics'``, ``'dynamics'`` or ``'plant'``.
        robot_description: robot YAML for the IK and dynamics nodes ('' = default_params()).
        controller: plant graph only, one of :data:`CONTROLLERS`.
        plant: plant graph only, further plant-node parameters (e.g. ``{'friction': 0.8}``).
        run_name: the bag's name (default from the curve, surface, duration and graph).
        **plan: plan overrides (``surface``, ``curve``, ``gamma_f``, ``body_height``, ``L_s``) and
            gait overrides (``stride``, ``h_sw``, ``beta``).

    Raises:
        ParameterError: unknown graph, mode or override (node parameters are checked by the runner).
    """
    if graph not in ('kinematics', 'dynamics', 'plant'):
        msg = f"graph = {graph!r}: expected 'kinematics', 'dynamics' or 'plant'"
        raise ParameterError(msg)
    if controller not in CONTROLLERS:
        msg = f'controller = {controller!r}: expected one of {sorted(CONTROLLERS)}'
        raise ParameterError(msg)
    if mode not in ('static', 'dynamic'):
        msg = f"mode = {mode!r}: expected 'static' or 'dynamic'"
        raise ParameterError(msg)
    unknown = set(plan) - _PLAN_KEYS - _GAIT_KEYS
    if unknown:
        msg = f'octopod_graph: unknown override(s) {sorted(unknown)}; valid: {sorted(_PLAN_KEYS | _GAIT_KEYS)}'
        raise ParameterError(msg)
    floats = {k: float(v) if isinstance(v, int) and not isinstance(v, bool) else v for k, v in plan.items()}
    if isinstance(floats.get('curve'), str):
        floats['curve'] = [floats['curve']]
    walk = {k: v for k, v in floats.items() if k in _PLAN_KEYS}
    walk.update(duration=float(duration), rate_hz=float(rate_hz))
    gait = {k: v for k, v in floats.items() if k in _GAIT_KEYS}
    robot = {'L_s': float(walk.get('L_s', 0.22)), 'robot_description': robot_description}
    nodes = [NodeSpec('octopod_ros.nodes.trajectory_node:OctopodTrajectoryNode', walk),
             NodeSpec('octopod_ros.nodes.gait_node:OctopodGaitNode', {**walk, **gait}),
             NodeSpec('octopod_ros.nodes.ik_node:OctopodIKNode', robot)]
    curve = walk.get('curve', ['line'])
    surface = walk.get('surface', 'z')
    name = (f"{curve[0] if len(curve) == 1 else 'curve'}_{'plane' if surface == 'z' else 'surface'}_"
            f'{duration:g}s')
    if graph == 'kinematics':
        return GraphSpec(run_name=run_name or f'{name}_kinematics', nodes=tuple(nodes), rate_hz=float(rate_hz),
                         duration=float(duration),
                         lockstep_topics=(TOPICS['joint_states'], TOPICS['joint_kinematics']),
                         record_topics=KINEMATIC_TOPICS)
    nodes.append(NodeSpec('octopod_ros.nodes.dynamics_node:OctopodDynamicsNode', {**robot, 'mode': mode}))
    if graph == 'dynamics':
        return GraphSpec(run_name=run_name or f'{name}_{mode}', nodes=tuple(nodes), rate_hz=float(rate_hz),
                         duration=float(duration),
                         lockstep_topics=(TOPICS['torque_command'], TOPICS['dynamics']),
                         record_topics=DYNAMIC_TOPICS)
    nodes.append(NodeSpec('octopod_ros.nodes.plant_node:OctopodPlantNode', {
        **robot, 'surface': surface, 'rate_hz': float(rate_hz), **CONTROLLERS[controller], **(plant or {})}))
    return GraphSpec(run_name=run_name or f'{name}_plant_{controller}', nodes=tuple(nodes), rate_hz=float(rate_hz),
                     duration=float(duration), lockstep_topics=PLANT_TOPICS,
                     record_topics=(*DYNAMIC_TOPICS, *PLANT_TOPICS))


def graph_from_args(argv: list[str]) -> GraphSpec:
    """Parse the robot options of ``run_graph octopod ...``."""
    parser = argparse.ArgumentParser(prog='run_graph octopod')
    parser.add_argument('--duration', type=float, default=40.0, help='walk duration [s]')
    parser.add_argument('--rate', type=float, default=100.0, help='tick rate [Hz]')
    parser.add_argument('--graph', default='dynamics', choices=['kinematics', 'dynamics', 'plant'])
    parser.add_argument('--controller', default='closed_loop', choices=sorted(CONTROLLERS),
                        help='plant graph: feedforward + PD, PD only or feedforward only')
    parser.add_argument('--mode', default='dynamic', help='dynamic or static')
    parser.add_argument('--surface', default=None, help="surface F(x, y, z), e.g. 'z - 0.05*sin(2*x)'")
    parser.add_argument('--curve', nargs='+', default=None, help="built-in name or three expressions in gamma")
    parser.add_argument('--gamma-f', dest='gamma_f', type=float, default=None)
    parser.add_argument('--body-height', dest='body_height', type=float, default=None)
    parser.add_argument('--L-s', dest='L_s', type=float, default=None)
    parser.add_argument('--stride', type=float, default=None)
    parser.add_argument('--h-sw', dest='h_sw', type=float, default=None)
    parser.add_argument('--beta', type=float, default=None)
    parser.add_argument('--robot-description', default='', help='robot YAML (default: default_params())')
    args = parser.parse_args(argv)
    overrides = {k: getattr(args, k) for k in ('surface', 'curve', 'gamma_f', 'body_height', 'L_s', 'stride',
                                               'h_sw', 'beta') if getattr(args, k) is not None}
    return octopod_graph(args.duration, args.rate, args.mode, args.graph, args.robot_description,
                         controller=args.controller, **overrides)
