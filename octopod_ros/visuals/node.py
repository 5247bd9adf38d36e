"""Octopod visuals node: ``/robot_description``, ``/octopod/markers`` (one MarkerArray per tick)
and, with a full ROS install, ``/tf`` (world → module1 and the inter-module spherical joint).

``source`` chooses the robot drawn (docs/decisions/visuals-plant-source.md):

* ``plan`` (the node's default; the kinematics and dynamics graphs): ``/octopod/module{1,2}/pose``,
  ``/octopod/joint_states``, ``/octopod/gait_phase`` (feet: planned stance dark, swing yellow)
  and, with ``forces``, the computed F07 of ``/octopod/dynamics``;
* ``measured`` (set by the plant graphs): the plant's ``/octopod/module{1,2}/measured_pose``,
  ``/octopod/measured_joint_states`` and ``/octopod/contacts`` (feet: in contact dark, off the
  ground yellow; with ``forces`` the measured contact forces as arrows) and, with ``ghost``, the
  planned feet and module CGs as faint points (the tracking error at a glance).

All inputs of a tick are paired by stamp. Draws (frame ``world``): the module boxes and the bars
to the spherical joint, the leg links by group (from the core FK), the feet, the forces, the sim
time (and, with ``joints``, the joint points as spheres); the planned CG path, the surface patch
under the walk and a ``source`` label are sent at tick 0 and every ``static_period`` seconds.
``/tf`` follows the drawn module poses.
Geometry: :mod:`octopod_ros.visuals.markers`; URDF: :mod:`octopod_ros.visuals.urdf`.
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any, NamedTuple

import numpy as np
from geometry_msgs.msg import PoseStamped
from scipy.spatial.transform import Rotation
from sensor_msgs.msg import JointState

from closed_chain_sim.core.errors import ShapeError
from closed_chain_sim.core.spatial import quaternions
from closed_chain_sim.core.types import F64
from closed_chain_sim.core.validate import check_names
from closed_chain_sim.runtime.nodes.batching import Tick
from closed_chain_sim.runtime.nodes.node_main import run_node
from closed_chain_sim.runtime.nodes.visuals_node import VisualsNode
from closed_chain_sim.runtime.wire import markers as mk
from closed_chain_sim.spec.param import ParamValues
from closed_chain_sim.visuals.geometry import arrow_segments
from closed_chain_sim_msgs.msg import DynamicsResult, FootContacts, GaitPhase
from octopod_ros import specs, topics
from octopod_ros.core import JOINT_NAMES, ModuleState, fk_foot
from octopod_ros.visuals.markers import (
    OctopodScene,
    SceneModel,
    force_arrows,
    octopod_scene,
    path_points,
    scene_model,
    scene_sample,
    surface_patch,
    triangles,
)
from octopod_ros.visuals.urdf import FOOT_RADIUS, LINK_RADIUS, MATERIALS, octopod_urdf, tf_chain

from ..nodes.common import pose_quaternions, robot_params, walk_plan

POSE_TOPICS = (topics.MODULE_POSE['module1'], topics.MODULE_POSE['module2'])
#: the module poses and joint states drawn, per ``source``
SOURCES = {'plan': (POSE_TOPICS, topics.JOINT_STATES),
           'measured': (topics.MEASURED_POSE_TOPICS, topics.MEASURED_JOINT_STATES)}
SOURCE_LABELS = {'plan': 'the plan (poses, IK, computed F07)', 'measured': "the plant's measured state"}
GHOST_LABEL = ' (planned feet, CGs: faint green)'
GHOST_RGBA = (0.2, 0.8, 0.3, 0.45)  # planned feet and CGs beside the measured robot
STANCE_RGBA, SWING_RGBA = (0.1, 0.1, 0.1, 1.0), (0.95, 0.75, 0.1, 1.0)
FORCE_RGBA, PATH_RGBA, SURFACE_RGBA = (0.9, 0.1, 0.1, 1.0), (0.2, 0.8, 0.3, 1.0), (0.55, 0.50, 0.42, 0.6)
TEXT_OFFSET = np.array([0.0, 0.0, 0.35])  # sim-time label above module 1 [m]


class VisualsCore(NamedTuple):
    """What the visuals node draws with: the robot's scene model, the planned path (K, 3), the
    surface triangles (3 T, 3), and its drawing choices."""

    scene_model: SceneModel
    path: F64
    surface: F64
    source: str
    ghost: bool
    forces: bool
    force_scale: float
    joints: bool
    static_period: float


class OctopodVisualsNode(VisualsNode[VisualsCore]):
    """One MarkerArray (and /tf) per complete tick of poses, joint states, gait (and dynamics)."""

    DECL = specs.VISUALS
    MARKERS_TOPIC = topics.MARKERS
    DESCRIPTION_TOPIC = topics.ROBOT_DESCRIPTION

    @classmethod
    def build_core(cls, values: ParamValues) -> VisualsCore:
        """The scene model, path, surface patch and drawing choices."""
        plan = walk_plan(values)
        source = values[specs.SOURCE]
        return VisualsCore(scene_model(robot_params(values)), path_points(plan), triangles(surface_patch(plan)),
                           source, source == 'measured' and values[specs.GHOST], values[specs.FORCES],
                           values[specs.FORCE_SCALE], values[specs.JOINTS], values[specs.STATIC_PERIOD])

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        core = self.core
        self.scene_model, self.path, self.surface = core.scene_model, core.path, core.surface
        self.source = core.source
        self.pose_topics, self.joints_topic = SOURCES[self.source]
        self.ghost = core.ghost
        self.force_scale = core.force_scale
        self.draw_joints = core.joints
        self.static_period_ns = round(core.static_period * 1e9)
        self.next_static_ns = 0
        self.foot_colors = np.array([SWING_RGBA, STANCE_RGBA], dtype=np.float32)  # by stance flag
        self.markers = mk.MarkerSet()

    def input_topics(self) -> dict[str, type]:
        """The drawn module poses and joint states; the gait phase (plan) or the contacts (measured);
        the dynamics with ``forces`` (plan); the planned poses and joint states with ``ghost``."""
        core = self.core
        pose_topics, joints_topic = SOURCES[core.source]
        out: dict[str, type] = dict.fromkeys(pose_topics, PoseStamped)
        out[joints_topic] = JointState
        if core.source == 'plan':
            out[topics.GAIT_PHASE] = GaitPhase
            if core.forces:
                out[topics.DYNAMICS] = DynamicsResult
            return out
        out[topics.CONTACTS] = FootContacts
        if core.ghost:
            out.update({**dict.fromkeys(POSE_TOPICS, PoseStamped), topics.JOINT_STATES: JointState})
        return out

    def urdf(self) -> str:
        """The URDF of the run's robot description."""
        return octopod_urdf(self.core.scene_model.model.params)

    def modules(self, msgs: dict[str, Any], pose_topics: tuple[str, ...] | None = None) -> tuple[ModuleState,
                                                                                                np.ndarray]:
        """Module CG positions (2, 3), rotations (2, 3, 3) and quaternions (x, y, z, w) (2, 4) of the
        tick's pose messages (``pose_topics``, default: the drawn ``source``'s)."""
        x, quat = pose_quaternions([msgs[t] for t in pose_topics or self.pose_topics])
        return ModuleState(x_c=x, R=Rotation.from_quat(quat).as_matrix()), quat

    def draw(self, t_ns: int, msgs: dict[str, Any]) -> list[mk.Marker]:
        """Modules, legs, joints, feet, forces, sim time (+ path and surface now and then)."""
        return next(self.draw_batch([(t_ns, msgs)]))

    def draw_batch(self, ticks: list[Tick]) -> Iterator[list[mk.Marker]]:
        """The markers of the queued ticks, one tick at a time: the core FK of every tick in one
        batch call (the same bits as alone: docs/decisions/speed-batching-nodes.md), then each tick's markers."""
        good = [j for j, (_, msgs) in enumerate(ticks) if self._inputs_ok(msgs)]
        if good:
            x, quat = (np.stack(a) for a in zip(*(pose_quaternions([ticks[j][1][t] for t in self.pose_topics])
                                                  for j in good), strict=True))
            ms = ModuleState(x_c=x, R=Rotation.from_quat(quat.reshape(-1, 4)).as_matrix().reshape(-1, 2, 3, 3))
            theta = np.stack([np.asarray(ticks[j][1][self.joints_topic].position, dtype=np.float64).reshape(8, 9)
                              for j in good])
            scenes = octopod_scene(self.scene_model, ms, theta)
        row = {j: i for i, j in enumerate(good)}
        for j, (t_ns, msgs) in enumerate(ticks):
            i = row.get(j)
            yield [] if i is None else self._markers(t_ns, msgs, scene_sample(scenes, i), x[i], quat[i])

    def _inputs_ok(self, msgs: dict[str, Any]) -> bool:
        """The joint names and the contacts (measured) match the description (else reported: False)."""
        js = msgs[self.joints_topic]
        try:
            check_names(self.joints_topic, js.name, JOINT_NAMES)
        except ShapeError as err:
            self.diagnostics.error(f'octopod visuals: {err}', js.header.stamp)
            return False
        contacts = msgs.get(topics.CONTACTS)
        return contacts is None or self._contacts_ok(contacts)

    def _markers(self, t_ns: int, msgs: dict[str, Any], scene: OctopodScene, x_c: np.ndarray,
                 quat: np.ndarray) -> list[mk.Marker]:
        """One tick's markers from its scene, module CGs (2, 3) and quaternions (2, 4)."""
        contacts = msgs.get(topics.CONTACTS)
        st, m = t_ns, self.markers
        out = m.cubes(st, 'modules', scene.box_centres, quat, scene.box_size, MATERIALS['module'])
        out.append(m.line_list(st, 'links/module', scene.bodies, MATERIALS['module'], 3 * LINK_RADIUS))
        out += [m.line_list(st, f'links/{group}', seg, MATERIALS[group], 2 * LINK_RADIUS)
                for group, seg in scene.segments.items()]  # a marker per colour: cheaper than vertex colours
        if self.draw_joints:
            out.append(m.sphere_list(st, 'joints', scene.joints, MATERIALS['hip'], 2.6 * LINK_RADIUS))
        down = msgs[topics.GAIT_PHASE].stance if contacts is None else contacts.in_contact
        feet = self.foot_colors[np.asarray(down, dtype=np.intp)]
        out.append(m.sphere_list(st, 'feet', scene.feet, STANCE_RGBA, 2 * FOOT_RADIUS, feet))
        dyn = msgs.get(topics.DYNAMICS)
        if dyn is not None:
            forces = np.asarray(dyn.reaction_force, dtype=np.float64)  # flat x, y, z per reaction
            if forces.size >= 3 * topics.N_LEGS:
                F07 = forces[:3 * topics.N_LEGS].reshape(topics.N_LEGS, 3)
                arrows = arrow_segments(force_arrows(scene.feet, F07, self.force_scale))
                out.append(m.line_list(st, 'forces/F07', arrows, FORCE_RGBA, LINK_RADIUS))
            else:
                self.diagnostics.error(f'octopod visuals: /octopod/dynamics has {forces.size} force values, '
                                       f'expected x, y, z of {topics.N_LEGS} feet first', dyn.header.stamp)
        out.append(m.text(st, 'sim_time', f't = {t_ns * 1e-9:.3f} s', x_c[0] + TEXT_OFFSET, 0.06))

        out += self._measured(st, msgs, scene.feet)
        if t_ns >= self.next_static_ns:
            self.next_static_ns = t_ns + self.static_period_ns
            out.append(m.line_strip(st, 'planned_path', self.path, PATH_RGBA, LINK_RADIUS))
            out.append(m.triangle_list(st, 'surface', self.surface, SURFACE_RGBA))
            label = f"drawn: {SOURCE_LABELS[self.source]}{GHOST_LABEL if self.ghost else ''}"
            out.append(m.text(st, 'source', label, self.path[0] + TEXT_OFFSET, 0.04))
        return out

    def _measured(self, t_ns: int, msgs: dict[str, Any], feet: np.ndarray) -> list[mk.Marker]:
        """Source measured: the contact forces at the drawn feet (with ``forces``) and the ghost of
        the plan (with ``ghost``); nothing for the plan."""
        out, m = [], self.markers
        contacts = msgs.get(topics.CONTACTS)
        if contacts is not None and self.core.forces:
            F = np.reshape(contacts.force, (-1, 3))  # flat x, y, z per foot
            arrows = arrow_segments(force_arrows(feet, F, self.force_scale))
            out.append(m.line_list(t_ns, 'forces/contact', arrows, FORCE_RGBA, LINK_RADIUS))
        if self.ghost:
            planned, _ = self.modules(msgs, POSE_TOPICS)
            theta = np.asarray(msgs[topics.JOINT_STATES].position, dtype=np.float64).reshape(8, 9)
            out.append(m.sphere_list(t_ns, 'plan/feet', fk_foot(self.scene_model.model, planned, theta), GHOST_RGBA,
                                     2 * FOOT_RADIUS))
            out.append(m.sphere_list(t_ns, 'plan/modules', planned.x_c, GHOST_RGBA, 4 * FOOT_RADIUS))
        return out

    def _contacts_ok(self, msg: Any) -> bool:
        """The contacts name the eight feet, one force (3 values) and flag each (else reported: False)."""
        if list(msg.name) == list(topics.LEG_NAMES) and len(msg.force) == 3 * len(msg.in_contact) == 3 * topics.N_LEGS:
            return True
        self.diagnostics.error(f'octopod visuals: {topics.CONTACTS} has feet {list(msg.name)} with '
                               f'{len(msg.force)} force values and {len(msg.in_contact)} flags, expected '
                               f'{list(topics.LEG_NAMES)} (3 values, 1 flag each)', msg.header.stamp)
        return False

    def tf_transforms(self, t_ns: int, msgs: dict[str, Any]) -> list[tuple[str, str, Any, Any]]:  # noqa: ARG002
        """world → module1 and the spherical-joint chain (robot_state_publisher does the legs)."""
        ms, _ = self.modules(msgs)
        return [(parent, child, xyz, quaternions(R))
                for parent, child, xyz, R in tf_chain(self.scene_model.model.params, ms.x_c, ms.R)]


def main(args: list[str] | None = None) -> int:
    """``ros2 run closed_chain_sim octopod_visuals``."""
    return run_node(OctopodVisualsNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
