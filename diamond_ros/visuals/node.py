"""Diamond visuals node: ``/robot_description`` and ``/diamond/markers`` (one MarkerArray per tick).

Subscribes the joint states to draw (``source``: the IK's ``/diamond/joint_states`` or the plant's
``/diamond/measured_joint_states``) and, with ``torques``, ``/diamond/torque_command``, paired by
stamp. Draws (frame ``world``, the mechanism in the x–z plane): the bars by group, the pivots,
the tool point and its trace so far, τ2/τ4 as in-plane arrows at the elbows, the sim time; the
planned semi-ellipse is sent at tick 0 and every ``static_period`` seconds. Geometry:
:mod:`diamond_ros.visuals.markers`; URDF: :mod:`diamond_ros.visuals.urdf`.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np
from sensor_msgs.msg import JointState

from closed_chain_sim.core.errors import ShapeError
from closed_chain_sim.core.types import F64
from closed_chain_sim.core.validate import check_names
from closed_chain_sim.runtime.nodes.node_main import run_node
from closed_chain_sim.runtime.nodes.visuals_node import VisualsNode
from closed_chain_sim.runtime.wire import markers as mk
from closed_chain_sim.spec.param import ParamValues
from closed_chain_sim.visuals.geometry import arrow_segments
from diamond_ros import specs, topics
from diamond_ros.core import JOINT_NAMES, DiamondParams
from diamond_ros.visuals.markers import SEGMENTS, diamond_scene, plane_to_world, torque_arrows
from diamond_ros.visuals.urdf import BAR_RADIUS, JOINT_RADIUS, MATERIALS, diamond_urdf

from ..nodes.common import reference_trajectory, robot_params

SOURCES = {'measured': topics.MEASURED_JOINT_STATES, 'reference': topics.JOINT_STATES}
PATH_RGBA = (1.0, 0.85, 0.2, 0.9)
TRACE_RGBA = (0.9, 0.2, 0.6, 1.0)
TORQUE_RGBA = (0.95, 0.1, 0.1, 1.0)
TEXT_AT = (0.0, 0.0, 0.05)  # sim-time label above the base [m]


class VisualsCore(NamedTuple):
    """The robot, the planned path (K, 3) in world, and the drawing choices."""

    p: DiamondParams
    path: F64
    source: str
    torques: bool
    torque_scale: float
    trace_points: int
    static_period: float


class DiamondVisualsNode(VisualsNode[VisualsCore]):
    """One MarkerArray per tick of the drawn joint states."""

    DECL = specs.VISUALS
    MARKERS_TOPIC = topics.MARKERS
    DESCRIPTION_TOPIC = topics.ROBOT_DESCRIPTION

    @classmethod
    def build_core(cls, values: ParamValues) -> VisualsCore:
        """The robot, its planned path and the drawing choices."""
        p = robot_params(values)
        traj = reference_trajectory(values, p)
        path = plane_to_world(traj.sample(np.linspace(0.0, traj.duration, 200)).q)
        return VisualsCore(p, path, values[specs.SOURCE], values[specs.TORQUES], values[specs.TORQUE_SCALE],
                           values[specs.TRACE_POINTS], values[specs.STATIC_PERIOD])

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        core = self.core
        self.p, self.path = core.p, core.path
        self.torque_scale = core.torque_scale
        self.trace = np.empty((core.trace_points, 3))  # the tool's last points, oldest first
        self.traced = 0
        self.static_period_ns = round(core.static_period * 1e9)
        self.next_static_ns = 0
        self.link_colors = mk.vertex_colors([2 * len(pairs) for pairs in SEGMENTS.values()],
                                            [MATERIALS[g] for g in SEGMENTS])
        self.markers = mk.MarkerSet()

    def input_topics(self) -> dict[str, type]:
        """The drawn joint states, and the torque command with ``torques``."""
        out = {SOURCES[self.core.source]: JointState}
        if self.core.torques:
            out[topics.TORQUE_COMMAND] = JointState
        return out

    def urdf(self) -> str:
        """The URDF of the run's robot description."""
        return diamond_urdf(self.core.p)

    def draw(self, t_ns: int, msgs: dict[str, Any]) -> list[mk.Marker]:
        """Bars, pivots, tool, trace, torques, sim time (+ the path now and then)."""
        js = next(m for t, m in msgs.items() if t != topics.TORQUE_COMMAND)
        try:
            check_names('joint_states', js.name, JOINT_NAMES)
        except ShapeError as err:
            self.diagnostics.error(f'diamond visuals: {err}', js.header.stamp)
            return []
        scene = diamond_scene(self.p, np.asarray(js.position, dtype=np.float64))
        st, m = t_ns, self.markers
        links = np.concatenate(list(scene.segments.values()), axis=0)
        out = [m.line_list(st, 'links', links, MATERIALS['base'], 2 * BAR_RADIUS, self.link_colors),
               m.sphere_list(st, 'joints', scene.joints, MATERIALS['base'], 2 * JOINT_RADIUS),
               m.sphere_list(st, 'tool', scene.tool[None], TRACE_RGBA, 3 * JOINT_RADIUS)]
        if self.traced == len(self.trace):
            self.trace[:-1] = self.trace[1:]
        else:
            self.traced += 1
        self.trace[self.traced - 1] = scene.tool
        if self.traced >= 2:
            out.append(m.line_strip(st, 'tool_trace', self.trace[:self.traced], TRACE_RGBA, BAR_RADIUS))
        torque = msgs.get(topics.TORQUE_COMMAND)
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
