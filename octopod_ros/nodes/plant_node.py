"""Octopod simulated plant: MuJoCo executes the computed torques (issue 14, core in
:mod:`octopod_ros.core.plant`).

Subscribes ``/octopod/torque_command`` (τ_ff of the 24 drives), ``/octopod/joint_states`` (the
IK's angles and rates: the drives' targets q*, q̇*) and ``/octopod/module{1,2}/pose`` (the plan,
for the tracking error), paired by header stamp. The first complete tick places the robot, at
rest, in the planned pose with the IK's joint angles. Every tick k then publishes the plant's
state at t_k, stamped t_k, and integrates [t_k, t_k+1] under the command of tick k:

* ``/octopod/measured_joint_states`` (``sensor_msgs/JointState``): the 72 ``JOINT_NAMES`` (IK
  order), position [rad], velocity [rad/s], effort [N·m] (the drives' applied torque on θ2, θ6,
  θ19; 0 on the passive joints);
* ``/octopod/module{1,2}/measured_pose`` (``PoseStamped``): CG and frame c_j, as the planned pose;
* ``/octopod/contacts`` (``closed_chain_sim_msgs/FootContacts``): per foot, in contact, ground →
  foot force (world axes [N]), foot-tip position, slip since touchdown [m];
* ``/octopod/tracking_error`` (``Vector3Stamped``): module-1 CG, measured − planned [m].

A command for another tick than the plant's, bad names, or a diverging simulation are reported
on ``/diagnostics`` (which releases the lockstep tick); the plant then stops.
"""

from __future__ import annotations

import functools
from typing import Any

import numpy as np
from geometry_msgs.msg import Point, PoseStamped, Vector3Stamped
from scipy.spatial.transform import Rotation
from sensor_msgs.msg import JointState

from closed_chain_sim.core.errors import ClosedChainError, ParameterError
from closed_chain_sim.runtime.messages import header, joint_state, pose_stamped, vector3, vector3_stamped
from closed_chain_sim.runtime.node_main import run_node
from closed_chain_sim.runtime.qos import GRAPH_QOS
from closed_chain_sim.runtime.sim_node import ParamSpec, SimNode
from closed_chain_sim.runtime.ticks import stamp
from closed_chain_sim_msgs.msg import FootContacts
from octopod_ros.core import ACTUATED_INDEX, ACTUATED_JOINT_NAMES, JOINT_NAMES, ModuleState
from octopod_ros.core.plant import DriveGains, OctopodPlant, PlantCommand, PlantSample, PlantSettings, build_plant_model

from .common import LEG_NAMES, MODULE_NAMES, ROBOT_PARAMS, TOPICS, StampCollector, quat_xyzw, robot_params

POSE_TOPICS = tuple(TOPICS[f'{m}_pose'] for m in MODULE_NAMES)
INPUT_TOPICS = (TOPICS['torque_command'], TOPICS['joint_states'], *POSE_TOPICS)
_ACTUATED = [i * 9 + k for i in range(8) for k in ACTUATED_INDEX]  # flat (72,) index of the 24 drives

PLANT_PARAMS = (
    ParamSpec('surface', 'z', 'Walking surface F(x, y, z) = 0 (the plan\'s): the ground plane (planes only)'),
    ParamSpec('rate_hz', 100.0, 'Tick rate of the graph [Hz] (the command hold interval is 1/rate_hz)'),
    ParamSpec('internal_rate_hz', 1000.0, 'MuJoCo step and drive PD rate [Hz]; a whole number of steps per tick'),
    ParamSpec('kp', [300.0, 300.0, 300.0], 'Drive position gains of theta2, theta6, theta19 [N m/rad]'),
    ParamSpec('kd', [5.0, 5.0, 5.0], 'Drive velocity gains of theta2, theta6, theta19 [N m s/rad]'),
    ParamSpec('feedforward', True, 'Apply the commanded torque (false: PD only)'),
    ParamSpec('target', 'linear', "PD target between commands: 'linear' (q* + qd* t) or 'hold'"),
    ParamSpec('friction', 1.0, 'Foot-ground Coulomb friction coefficient'),
    ParamSpec('impratio', 10.0, 'Frictional / normal constraint impedance ratio (elliptic cone), >= 1'),
    ParamSpec('effort_limit', 0.0, 'Drive torque limit |tau| [N m] (0: unlimited)'),
)


def _pose(msg: PoseStamped) -> tuple[np.ndarray, np.ndarray]:
    p, q = msg.pose.position, msg.pose.orientation
    return np.array([p.x, p.y, p.z]), Rotation.from_quat([q.x, q.y, q.z, q.w]).as_matrix()


class OctopodPlantNode(SimNode):
    """One plant step per complete tick of inputs, stamped like them."""

    NODE_NAME = 'octopod_plant'
    PARAMS = (*ROBOT_PARAMS, *PLANT_PARAMS)

    @classmethod
    def build_core(cls, values: dict[str, Any]) -> Any:
        """(compiled plant model, tick period [ns]); every bound is checked here."""
        rate = values['rate_hz']
        if isinstance(rate, bool) or not isinstance(rate, float) or not rate > 0.0:
            msg = f'parameter rate_hz = {rate!r}: must be a float > 0'
            raise ParameterError(msg)
        limit = float(values['effort_limit'])
        try:
            settings = PlantSettings(rate_hz=values['internal_rate_hz'], friction=values['friction'],
                                     impratio=values['impratio'])
            gains = DriveGains(kp=tuple(values['kp']), kd=tuple(values['kd']), feedforward=values['feedforward'],
                               target=values['target'], effort_limit=None if limit == 0.0 else limit)
            pm = build_plant_model(robot_params(values), str(values['surface']), settings, gains)
        except ParameterError as err:
            msg = f'octopod_plant parameters: {err}'
            raise ParameterError(msg) from err
        dt_ns = round(1e9 / rate)
        steps = dt_ns * settings.rate_hz / 1e9
        if abs(steps - round(steps)) > 1e-9:
            msg = (f'parameter internal_rate_hz = {settings.rate_hz!r}: the tick 1/rate_hz = {dt_ns} ns must be '
                   f'a whole number of internal steps')
            raise ParameterError(msg)
        return pm, dt_ns

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.pm, self.dt_ns = self.core
        self.plant: OctopodPlant | None = None
        self.failed: str | None = None
        self.inputs = StampCollector(INPUT_TOPICS)
        self.pub_js = self.create_publisher(JointState, TOPICS['measured_joint_states'], GRAPH_QOS)
        self.pub_pose = [self.create_publisher(PoseStamped, TOPICS[f'{m}_measured_pose'], GRAPH_QOS)
                         for m in MODULE_NAMES]
        self.pub_contacts = self.create_publisher(FootContacts, TOPICS['contacts'], GRAPH_QOS)
        self.pub_err = self.create_publisher(Vector3Stamped, TOPICS['tracking_error'], GRAPH_QOS)
        for topic in INPUT_TOPICS:
            kind = PoseStamped if topic in POSE_TOPICS else JointState
            self.create_subscription(kind, topic, functools.partial(self._collect, topic), GRAPH_QOS)

    def _collect(self, topic: str, msg: Any) -> None:
        done = self.inputs.add(topic, msg)
        if done is not None:
            t_ns, g = done
            self.tick(t_ns, g[TOPICS['torque_command']], g[TOPICS['joint_states']], [g[t] for t in POSE_TOPICS])

    def tick(self, t_ns: int, command: JointState, joints: JointState, poses: list[PoseStamped]) -> None:
        """Publish the state at t_ns and integrate one tick under ``command``."""
        try:
            if self.failed is not None:
                raise ParameterError(self.failed)
            if list(command.name) != list(ACTUATED_JOINT_NAMES) or list(joints.name) != list(JOINT_NAMES):
                msg = 'torque_command / joint_states names do not match the octopod description'
                raise ParameterError(msg)
            planned = [_pose(p) for p in poses]
            q = np.asarray(joints.position, dtype=np.float64)
            qd = np.asarray(joints.velocity, dtype=np.float64)
            if self.plant is None:
                modules = ModuleState(x_c=np.stack([x for x, _ in planned]), R=np.stack([R for _, R in planned]))
                self.plant = OctopodPlant(self.pm, modules, q.reshape(8, 9), t0_ns=t_ns, dt_ns=self.dt_ns)
            if t_ns != self.plant.t_ns:
                msg = (f'command at t = {t_ns * 1e-9:.3f} s does not match the plant time '
                       f'{self.plant.t_ns * 1e-9:.3f} s (a tick was lost upstream)')
                raise ParameterError(msg)
            sample = self.plant.step(PlantCommand(tau_ff=np.asarray(command.effort, dtype=np.float64),
                                                  q_ref=q[_ACTUATED], qd_ref=qd[_ACTUATED]))
        except (ClosedChainError, ValueError) as err:
            self.failed = self.failed or f'octopod plant stopped at t = {t_ns * 1e-9:.3f} s: {err}'
            self.diagnostics.error(self.failed, stamp(t_ns))
            return
        self._publish(sample, planned[0][0])

    def _publish(self, s: PlantSample, planned_x1: np.ndarray) -> None:
        t_ns = s.t_ns
        effort = np.zeros(72)
        effort[_ACTUATED] = s.effort
        self.publish(self.pub_js, joint_state(t_ns, JOINT_NAMES, s.theta.ravel().tolist(),
                                              s.theta_dot.ravel().tolist(), effort.tolist()))
        for j, pub in enumerate(self.pub_pose):
            self.publish(pub, pose_stamped(t_ns, s.x[j].tolist(), quat_xyzw(s.R[j]).tolist()))
        self.publish(self.pub_contacts, FootContacts(
            header=header(t_ns), name=list(LEG_NAMES), in_contact=[bool(c) for c in s.in_contact],
            force=[vector3(f) for f in s.contact_force],
            position=[Point(x=float(p[0]), y=float(p[1]), z=float(p[2])) for p in s.feet],
            slip=[float(v) for v in s.slip]))
        self.publish(self.pub_err, vector3_stamped(t_ns, s.x[0] - planned_x1))


def main(args: list[str] | None = None) -> int:
    """``ros2 run closed_chain_sim octopod_plant``."""
    return run_node(OctopodPlantNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
