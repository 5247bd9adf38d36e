"""Octopod visuals node: ``/robot_description``, ``/octopod/markers`` (one MarkerArray per tick)
and, with a full ROS install, ``/tf`` (world → module1 and the inter-module spherical joint).

Subscribes ``/octopod/module{1,2}/pose``, ``/octopod/joint_states``, ``/octopod/gait_phase`` and,
with ``forces``, ``/octopod/dynamics``, paired by stamp. Draws (frame ``world``): the module boxes
and the bars to the spherical joint, the leg links by group (from the core FK), the feet (stance
dark, swing yellow), the ground forces F07 as arrows, the sim time (and, with ``joints``, the joint
points as spheres); the planned CG path and the surface patch under the walk are sent at tick 0
and every ``static_period`` seconds.
Geometry: :mod:`octopod_ros.visuals.markers`; URDF: :mod:`octopod_ros.visuals.urdf`.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from geometry_msgs.msg import PoseStamped
from scipy.spatial.transform import Rotation
from sensor_msgs.msg import JointState

from closed_chain_sim.runtime import markers as mk
from closed_chain_sim.runtime.marker_cdr import MarkerFields
from closed_chain_sim.runtime.node_main import run_node
from closed_chain_sim.runtime.sim_node import ParamSpec
from closed_chain_sim.runtime.visuals_node import VisualsNode
from closed_chain_sim.visuals.geometry import arrow_segments
from closed_chain_sim_msgs.msg import DynamicsResult, GaitPhase
from octopod_ros import topics
from octopod_ros.core import JOINT_NAMES, ModuleState
from octopod_ros.visuals.markers import (
    force_arrows,
    octopod_scene,
    path_points,
    scene_model,
    surface_patch,
    triangles,
)
from octopod_ros.visuals.urdf import FOOT_RADIUS, LINK_RADIUS, MATERIALS, octopod_urdf, tf_chain

from .common import PLAN_PARAMS, ROBOT_PARAMS, robot_params, walk_plan

POSE_TOPICS = (topics.MODULE_POSE['module1'], topics.MODULE_POSE['module2'])
STANCE_RGBA, SWING_RGBA = (0.1, 0.1, 0.1, 1.0), (0.95, 0.75, 0.1, 1.0)
FORCE_RGBA, PATH_RGBA, SURFACE_RGBA = (0.9, 0.1, 0.1, 1.0), (0.2, 0.8, 0.3, 1.0), (0.55, 0.50, 0.42, 0.6)
TEXT_OFFSET = np.array([0.0, 0.0, 0.35])  # sim-time label above module 1 [m]
DESCRIPTION_PARAM = next(s for s in ROBOT_PARAMS if s.name == 'robot_description')


class OctopodVisualsNode(VisualsNode):
    """One MarkerArray (and /tf) per complete tick of poses, joint states, gait (and dynamics)."""

    NODE_NAME = 'octopod_visuals'
    MARKERS_TOPIC = topics.MARKERS
    DESCRIPTION_TOPIC = topics.ROBOT_DESCRIPTION
    PARAMS = (*PLAN_PARAMS, DESCRIPTION_PARAM,
              ParamSpec('forces', True, 'Draw the foot forces F07 of /octopod/dynamics (needs the dynamics node)'),
              ParamSpec('force_scale', 0.002, 'Arrow length per force', unit='m/N', gt=0.0),
              ParamSpec('joints', False, 'Also draw the 48 joint points as spheres (the links show them; '
                                         'each tick 20 % more points in the bag)'),
              ParamSpec('static_period', 2.0, 'Sim-time period of re-sending the path and the surface patch',
                        unit='s', gt=0.0))

    @classmethod
    def build_core(cls, values: dict[str, Any]) -> Any:
        """(robot's scene model, planned path (K, 3), surface triangles (3 T, 3), validated values)."""
        plan = walk_plan(values)
        return scene_model(robot_params(values)), path_points(plan), triangles(surface_patch(plan)), values

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.scene_model, self.path, self.surface, values = self.core
        self.force_scale = float(values['force_scale'])
        self.draw_joints = bool(values['joints'])
        self.static_period_ns = round(float(values['static_period']) * 1e9)
        self.next_static_ns = 0
        self.foot_colors = np.array([SWING_RGBA, STANCE_RGBA], dtype=np.float32)  # by stance flag
        self.markers = mk.MarkerSet()

    def input_topics(self) -> dict[str, type]:
        """Both module poses, the joint states, the gait phase (and the dynamics with ``forces``)."""
        out: dict[str, type] = dict.fromkeys(POSE_TOPICS, PoseStamped)
        out.update({topics.JOINT_STATES: JointState, topics.GAIT_PHASE: GaitPhase})
        if self.core[-1]['forces']:
            out[topics.DYNAMICS] = DynamicsResult
        return out

    def urdf(self) -> str:
        """The URDF of the run's robot description."""
        return octopod_urdf(self.core[0].model.params)

    @staticmethod
    def modules(msgs: dict[str, Any]) -> tuple[ModuleState, np.ndarray]:
        """Module CG positions (2, 3), rotations (2, 3, 3) and quaternions (x, y, z, w) (2, 4) of the
        tick's pose messages."""
        poses = [msgs[t].pose for t in POSE_TOPICS]
        x = np.array([[q.position.x, q.position.y, q.position.z] for q in poses])
        quat = np.array([[q.orientation.x, q.orientation.y, q.orientation.z, q.orientation.w] for q in poses])
        return ModuleState(x_c=x, R=Rotation.from_quat(quat).as_matrix()), quat

    def draw(self, t_ns: int, msgs: dict[str, Any]) -> list[MarkerFields]:
        """Modules, legs, joints, feet, forces, sim time (+ path and surface now and then)."""
        js = msgs[topics.JOINT_STATES]
        if list(js.name) != list(JOINT_NAMES):
            self.diagnostics.error('octopod visuals: /octopod/joint_states names do not match the description',
                                   js.header.stamp)
            return []
        ms, quat = self.modules(msgs)
        scene = octopod_scene(self.scene_model, ms, np.asarray(js.position, dtype=np.float64).reshape(8, 9))
        st, m = t_ns, self.markers
        out = m.cubes(st, 'modules', scene.box_centres, quat, scene.box_size, MATERIALS['module'])
        out.append(m.line_list(st, 'links/module', scene.bodies, MATERIALS['module'], 3 * LINK_RADIUS))
        out += [m.line_list(st, f'links/{group}', seg, MATERIALS[group], 2 * LINK_RADIUS)
                for group, seg in scene.segments.items()]  # a marker per colour: cheaper than vertex colours
        if self.draw_joints:
            out.append(m.sphere_list(st, 'joints', scene.joints, MATERIALS['hip'], 2.6 * LINK_RADIUS))
        feet = self.foot_colors[np.asarray(msgs[topics.GAIT_PHASE].stance, dtype=np.intp)]
        out.append(m.sphere_list(st, 'feet', scene.feet, STANCE_RGBA, 2 * FOOT_RADIUS, feet))
        dyn = msgs.get(topics.DYNAMICS)
        if dyn is not None:
            F07 = np.array([[f.x, f.y, f.z] for f in dyn.reaction_force[:8]])
            arrows = arrow_segments(force_arrows(scene.feet, F07, self.force_scale))
            out.append(m.line_list(st, 'forces/F07', arrows, FORCE_RGBA, LINK_RADIUS))
        out.append(m.text(st, 'sim_time', f't = {t_ns * 1e-9:.3f} s', ms.x_c[0] + TEXT_OFFSET, 0.06))
        if t_ns >= self.next_static_ns:
            self.next_static_ns = t_ns + self.static_period_ns
            out.append(m.line_strip(st, 'planned_path', self.path, PATH_RGBA, LINK_RADIUS))
            out.append(m.triangle_list(st, 'surface', self.surface, SURFACE_RGBA))
        return out

    def tf_transforms(self, t_ns: int, msgs: dict[str, Any]) -> list[tuple[str, str, Any, Any]]:  # noqa: ARG002
        """world → module1 and the spherical-joint chain (robot_state_publisher does the legs)."""
        ms, _ = self.modules(msgs)
        return [(parent, child, xyz, Rotation.from_matrix(R).as_quat())
                for parent, child, xyz, R in tf_chain(self.scene_model.model.params, ms.x_c, ms.R)]


def main(args: list[str] | None = None) -> int:
    """``ros2 run closed_chain_sim octopod_visuals``."""
    return run_node(OctopodVisualsNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
