"""Diamond visuals node: ``/robot_description`` and ``/diamond/markers`` (one MarkerArray per tick).

Subscribes the joint states to draw (``source``: the IK's ``/diamond/joint_states`` or the plant's
``/diamond/measured_joint_states``) and, with ``torques``, ``/diamond/torque_command``, paired by
stamp. Draws (frame ``world``, the mechanism in the x–z plane): the bars by group, the pivots,
the tool point and its trace so far, τ2/τ4 as in-plane arrows at the elbows, the sim time; the
planned semi-ellipse is sent at tick 0 and every ``static_period`` seconds. Geometry:
:mod:`diamond_ros.visuals.markers`; URDF: :mod:`diamond_ros.visuals.urdf`.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from sensor_msgs.msg import JointState
from visualization_msgs.msg import Marker

from closed_chain_sim.core.errors import ParameterError
from closed_chain_sim.runtime import markers as mk
from closed_chain_sim.runtime.graph import NodeSpec
from closed_chain_sim.runtime.node_main import run_node
from closed_chain_sim.runtime.sim_node import ParamSpec
from closed_chain_sim.runtime.ticks import stamp
from closed_chain_sim.runtime.visuals_node import ROBOT_DESCRIPTION_TOPIC, VisualsNode
from closed_chain_sim.visuals.geometry import arrow_segments
from diamond_ros.core import JOINT_NAMES
from diamond_ros.visuals.markers import SEGMENTS, diamond_scene, plane_to_world, torque_arrows
from diamond_ros.visuals.urdf import BAR_RADIUS, JOINT_RADIUS, MATERIALS, diamond_urdf

from .common import NS, ROBOT_PARAMS, TOPICS, TRAJECTORY_PARAMS, reference_trajectory, robot_params

SOURCES = {'reference': TOPICS['joint_states'], 'measured': TOPICS['measured_joint_states']}
PATH_RGBA = (1.0, 0.85, 0.2, 0.9)
TRACE_RGBA = (0.9, 0.2, 0.6, 1.0)
TORQUE_RGBA = (0.95, 0.1, 0.1, 1.0)
TEXT_AT = (0.0, 0.0, 0.05)  # sim-time label above the base [m]


VISUALS_TOPICS = (f'{NS}/markers', ROBOT_DESCRIPTION_TOPIC)
"""What the visuals node adds to a graph's recorded topics."""


def visuals_spec(trajectory: dict[str, Any], *, measured: bool) -> NodeSpec:
    """The node of a graph: the reference's parameters; the plant's joint states and the torque
    arrows in a dynamics graph (``measured``), the IK's joint states otherwise."""
    return NodeSpec('diamond_ros.nodes.visuals_node:DiamondVisualsNode',
                    {**trajectory, 'source': 'measured' if measured else 'reference', 'torques': measured})


class DiamondVisualsNode(VisualsNode):
    """One MarkerArray per tick of the drawn joint states."""

    NODE_NAME = 'diamond_visuals'
    MARKERS_TOPIC = VISUALS_TOPICS[0]
    PARAMS = (*ROBOT_PARAMS, *TRAJECTORY_PARAMS,
              ParamSpec('source', 'reference', "Joint states drawn: 'reference' (IK) or 'measured' (plant)"),
              ParamSpec('torques', False, 'Draw tau2, tau4 of /diamond/torque_command as arrows'),
              ParamSpec('torque_scale', 0.5, 'Arrow length per torque [m/(N m)], > 0'),
              ParamSpec('trace_points', 2000, 'Tool-point trace: last points kept, >= 2'),
              ParamSpec('static_period', 1.0, 'Re-send the planned path every this many sim seconds, > 0'))

    @classmethod
    def build_core(cls, values: dict[str, Any]) -> Any:
        """(robot, planned path (K, 3) in world, validated values)."""
        if values['source'] not in SOURCES:
            msg = f"parameter source = {values['source']!r}: expected one of {sorted(SOURCES)}"
            raise ParameterError(msg)
        for name in ('torque_scale', 'static_period'):
            if not float(values[name]) > 0.0:
                msg = f'parameter {name} = {values[name]!r}: must be > 0'
                raise ParameterError(msg)
        if not int(values['trace_points']) >= 2:
            msg = f"parameter trace_points = {values['trace_points']!r}: must be >= 2"
            raise ParameterError(msg)
        p = robot_params(values)
        traj = reference_trajectory(values, p)
        path = plane_to_world(traj.sample(np.linspace(0.0, traj.duration, 200)).q)
        return p, path, values

    def __init__(self, **kwargs: Any) -> None:
        self.trace: list[np.ndarray] = []
        super().__init__(**kwargs)
        self.p, self.path, values = self.core
        self.torque_scale = float(values['torque_scale'])
        self.trace_points = int(values['trace_points'])
        self.static_period_ns = round(float(values['static_period']) * 1e9)
        self.next_static_ns = 0
        self.link_colors = mk.vertex_colors([2 * len(pairs) for pairs in SEGMENTS.values()],
                                            [MATERIALS[g] for g in SEGMENTS])
        self.markers = mk.MarkerSet()

    def input_topics(self) -> dict[str, type]:
        """The drawn joint states, and the torque command with ``torques``."""
        _, _, values = self.core
        out = {SOURCES[values['source']]: JointState}
        if values['torques']:
            out[TOPICS['torque_command']] = JointState
        return out

    def urdf(self) -> str:
        """The URDF of the run's robot description."""
        return diamond_urdf(self.core[0])

    def draw(self, t_ns: int, msgs: dict[str, Any]) -> list[Marker]:
        """Bars, pivots, tool, trace, torques, sim time (+ the path now and then)."""
        js = next(m for t, m in msgs.items() if t != TOPICS['torque_command'])
        if list(js.name) != list(JOINT_NAMES):
            self.diagnostics.error(f'diamond visuals: joint names {list(js.name)} are not {list(JOINT_NAMES)}',
                                   js.header.stamp)
            return []
        scene = diamond_scene(self.p, np.asarray(js.position, dtype=np.float64))
        st, m = stamp(t_ns), self.markers
        links = np.concatenate(list(scene.segments.values()), axis=0)
        out = [m.line_list(st, 'links', links, MATERIALS['base'], 2 * BAR_RADIUS, self.link_colors),
               m.sphere_list(st, 'joints', scene.joints, MATERIALS['base'], 2 * JOINT_RADIUS),
               m.sphere_list(st, 'tool', scene.tool[None], TRACE_RGBA, 3 * JOINT_RADIUS)]
        self.trace = [*self.trace[-(self.trace_points - 1):], scene.tool]
        if len(self.trace) >= 2:
            out.append(m.line_strip(st, 'tool_trace', np.array(self.trace), TRACE_RGBA, BAR_RADIUS))
        torque = msgs.get(TOPICS['torque_command'])
        if torque is not None:
            arrows = arrow_segments(torque_arrows(scene, np.asarray(torque.effort), self.torque_scale))
            out.append(m.line_list(st, 'torques', arrows, TORQUE_RGBA, 1.5 * BAR_RADIUS))
        out.append(m.text(st, 'sim_time', f't = {t_ns * 1e-9:.3f} s', TEXT_AT, 0.02))
        if t_ns >= self.next_static_ns:
            self.next_static_ns = t_ns + self.static_period_ns
            out.append(m.line_strip(st, 'planned_path', self.path, PATH_RGBA, BAR_RADIUS))
        return out


def main(args: list[str] | None = None) -> int:
    """``ros2 run closed_chain_sim diamond_visuals``."""
    return run_node(DiamondVisualsNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
