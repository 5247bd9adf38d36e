"""Octopod controller: the drives' joint targets with body-pose feedback (core in
:mod:`octopod_ros.core.plant.feedback`).

Subscribes ``/octopod/joint_states`` (the IK of the plan: q*, q̇*), ``/octopod/gait_phase``
(stance), ``/octopod/foot_targets`` (the planned foot tips, one ``FootTargets``) and the feedback edge
``/octopod/module{1,2}/measured_pose`` (the plant's state at the same tick, published before the
plant needs this tick's command), all paired by header stamp. Publishes
``/octopod/joint_command`` (``sensor_msgs/JointState``: the 24 ``ACTUATED_JOINT_NAMES``, position
q* [rad], velocity q̇* [rad/s]), which the plant tracks with ``drive_targets = 'joint_command'``.

``feedback = 'swing_pose'``: a swing leg's targets are its IK at the *measured* module poses and
its planned foot target, so the foot lands on the planned world foothold; stance legs keep the
plan's angles. ``'none'`` passes the plan's targets through. A swing leg that cannot reach its
target from the measured pose (the body far off the plan) keeps the plan's angles for that tick,
and a swing leg that would switch assembly mode makes the whole tick fall back to the plan's
targets; both with a warning, the run goes on.
"""

from __future__ import annotations

import functools
from typing import Any, NamedTuple

import numpy as np
from geometry_msgs.msg import PoseStamped
from sensor_msgs.msg import JointState

from closed_chain_sim.core.errors import BranchJumpError, ShapeError
from closed_chain_sim.core.validate import check_names
from closed_chain_sim.runtime.nodes.node_main import run_node
from closed_chain_sim.runtime.nodes.qos import GRAPH_QOS
from closed_chain_sim.runtime.nodes.sim_node import SimNode
from closed_chain_sim.runtime.nodes.stamps import StampCollector, report_drop
from closed_chain_sim.runtime.wire.messages import joint_state
from closed_chain_sim.spec.param import ParamValues
from closed_chain_sim_msgs.msg import FootTargets, GaitPhase
from octopod_ros import specs
from octopod_ros.core import ACTUATED_INDEX, ACTUATED_JOINT_NAMES, JOINT_NAMES, ModuleState, OctopodModel, build_model
from octopod_ros.core.plant.feedback import swing_pose_targets
from octopod_ros.topics import LEG_NAMES, MEASURED_POSE_TOPICS, TOPICS

from .common import foot_arrays, pose_arrays, robot_params

INPUTS = (TOPICS['joint_states'], TOPICS['gait_phase'], TOPICS['foot_targets'], *MEASURED_POSE_TOPICS)


class ControllerCore(NamedTuple):
    """The robot model, and whether the swing legs get body-pose feedback."""

    model: OctopodModel
    feedback: bool


class OctopodControllerNode(SimNode[ControllerCore]):
    """One joint command per complete tick of plan and measurement, stamped like them."""

    DECL = specs.CONTROLLER

    @classmethod
    def build_core(cls, values: ParamValues) -> ControllerCore:
        """The robot model and the feedback switch."""
        return ControllerCore(build_model(robot_params(values)), values[specs.FEEDBACK] != 'none')

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.model, self.feedback = self.core
        self.previous: np.ndarray | None = None
        self.inputs = StampCollector(INPUTS, on_drop=report_drop(self))
        self.pub = self.create_publisher(JointState, TOPICS['joint_command'], GRAPH_QOS)
        types = {TOPICS['joint_states']: JointState, TOPICS['gait_phase']: GaitPhase,
                 TOPICS['foot_targets']: FootTargets,
                 **dict.fromkeys(MEASURED_POSE_TOPICS, PoseStamped)}
        for topic, kind in types.items():
            self.subscribe(kind, topic, functools.partial(self._collect, topic))

    def _collect(self, topic: str, msg: Any) -> None:
        done = self.inputs.add(topic, msg)
        if done is not None:
            t_ns, g = done
            self.command(t_ns, g[TOPICS['joint_states']], g[TOPICS['gait_phase']], g[TOPICS['foot_targets']],
                         [g[t] for t in MEASURED_POSE_TOPICS])

    def command(self, t_ns: int, joints: JointState, gait: GaitPhase, feet: FootTargets,
                measured: list[PoseStamped]) -> None:
        """Publish the drives' targets of tick ``t_ns``."""
        try:
            check_names('joint_states', joints.name, JOINT_NAMES)
            check_names('gait_phase', gait.leg_name, LEG_NAMES)
        except ShapeError as err:
            self.diagnostics.error(f'octopod controller at t = {t_ns * 1e-9:.3f} s: {err}', joints.header.stamp)
            return
        theta = np.asarray(joints.position, dtype=np.float64).reshape(8, 9)
        if self.feedback:
            x, R = pose_arrays(measured)
            try:
                out = swing_pose_targets(self.model, ModuleState(x_c=x, R=R), foot_arrays(feet)[0],
                                         np.array(gait.stance, dtype=bool), theta, previous=self.previous)
            except (BranchJumpError, ShapeError) as err:
                self.get_logger().warn(f't = {t_ns * 1e-9:.3f} s: swing feedback off for this tick, the plan\'s '
                                       f'targets sent: {err}')
            else:
                theta = out.theta
                if out.fallback.any():
                    legs = [LEG_NAMES[i] for i in np.flatnonzero(out.fallback)]
                    self.get_logger().warn(f't = {t_ns * 1e-9:.3f} s: {legs} out of reach from the measured '
                                           f'pose: the plan\'s targets sent for them')
        self.previous = theta
        rates = np.asarray(joints.velocity, dtype=np.float64).reshape(8, 9)
        self.publish(self.pub, joint_state(t_ns, ACTUATED_JOINT_NAMES, theta[:, ACTUATED_INDEX].ravel(),
                                           rates[:, ACTUATED_INDEX].ravel()))


def main(args: list[str] | None = None) -> int:
    """``ros2 run closed_chain_sim octopod_controller``."""
    return run_node(OctopodControllerNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
