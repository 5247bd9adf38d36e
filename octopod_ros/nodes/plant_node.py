"""Octopod simulated plant: MuJoCo executes the computed torques (core in
:mod:`octopod_ros.core.plant`).

Subscribes ``/octopod/module{1,2}/pose`` and ``/octopod/joint_states`` (the plan and its IK),
``/octopod/torque_command`` (τ_ff of the 24 drives) and, with ``drive_targets = 'joint_command'``,
``/octopod/joint_command`` (the controller node's targets), all paired by header stamp. The
drives' targets q*, q̇* are the IK's angles and rates (``drive_targets = 'joint_states'``) or the
controller's; with ``drive_targets = 'controller'`` (the balance controller) the whole command —
τ_ff (``effort``), q*, q̇* — comes from ``/octopod/joint_command`` and ``/octopod/torque_command`` is
not read. The first tick of the plan places the robot, at rest, in the planned pose with the
IK's joint angles. Tick k then publishes the plant's state at t_k, stamped t_k, and integrates
[t_k, t_k+1] under the command of tick k:

* ``/octopod/module{1,2}/measured_pose`` (``PoseStamped``): CG and frame c_j, as the planned pose.
  The pose of t_k is known once [t_k−1, t_k] is integrated, so it is published then (at start-up
  for t_0), *before* the command of tick k exists: a controller can wait for it (the feedback edge);
  with ``drive_targets = 'controller'`` the rest of the state of t_k goes with it
  (:meth:`~octopod_ros.core.plant.OctopodPlant.measure`): ``/octopod/module{1,2}/measured_twist``
  (``TwistStamped``, CG velocity and angular velocity, world axes) and
  ``/octopod/feedback_joint_states`` (the 72 joints' angles and rates);
* ``/octopod/measured_joint_states`` (``sensor_msgs/JointState``): the 72 ``JOINT_NAMES`` (IK
  order), position [rad], velocity [rad/s], effort [N·m] (the drives' applied torque at t_k on θ2,
  θ6, θ19; 0 on the passive joints);
* ``/octopod/contacts`` (``closed_chain_sim_msgs/FootContacts``): per foot, in contact, ground →
  foot force at t_k (world axes [N]), foot-tip position (flat, 3 per foot), slip since touchdown [m];
* ``/octopod/tracking_error`` (``Vector3Stamped``): module-1 CG, measured − planned [m]; the last
  output of tick k (the lockstep gate).

A command for another tick than the plant's (a tick lost upstream), bad names, or a diverging
simulation are reported on ``/diagnostics`` (which releases the lockstep tick); the plant then
stops, and every later tick reports the same error. So is a robot that fell, left its workspace
or diverged (:mod:`octopod_ros.core.plant.outcome`, the ``fall_*`` parameters): its status carries
the ``outcome`` value the runner ends the run on.

The ground (docs/terrain.md, :func:`plant_ground_of`): the plane of an affine ``surface``, else
:func:`~octopod_ros.core.plant.plan_ground` of the planned walk (the node plans it from the plan's
and the gait's parameters, as the trajectory and gait nodes do): an exact sphere or a height field,
with the unmodelled bumps of ``roughness_*``. A surface refused there is refused before any
process starts (the run's parameter check builds this node's core).

Disturbances the controller is not told of (parameters ``push*``, ``payload``, ``friction``): a
push on a module CG (impulse along a direction over a window), a mass fixed to module 1, the
ground's friction.
"""

from __future__ import annotations

import functools
from typing import Any, NamedTuple

import numpy as np
from geometry_msgs.msg import PoseStamped, Twist, TwistStamped, Vector3Stamped
from sensor_msgs.msg import JointState

from closed_chain_sim.core.errors import ClosedChainError, ParameterError
from closed_chain_sim.core.validate import check_names
from closed_chain_sim.runtime.clock.ticks import period_ns, stamp
from closed_chain_sim.runtime.nodes.node_main import run_node
from closed_chain_sim.runtime.nodes.qos import GRAPH_QOS
from closed_chain_sim.runtime.nodes.sim_node import SimNode
from closed_chain_sim.runtime.nodes.stamps import StampCollector, report_drop
from closed_chain_sim.runtime.wire.messages import (
    float64_seq,
    header,
    joint_state,
    pose_stamped,
    vector3,
    vector3_stamped,
)
from closed_chain_sim.spec.param import ParamValues
from closed_chain_sim_msgs.msg import FootContacts
from octopod_ros import specs
from octopod_ros.core import ACTUATED_INDEX, ACTUATED_JOINT_NAMES, JOINT_NAMES, ModuleState, Surface
from octopod_ros.core.planning.surface_forms import plane_form
from octopod_ros.core.plant import (
    DriveGains,
    OctopodPlant,
    Payload,
    PlantCommand,
    PlantModel,
    PlantSample,
    PlantSettings,
    Push,
    Roughness,
    build_plant_model,
    ground_plane,
    plan_ground,
)
from octopod_ros.core.plant.ground import Ground
from octopod_ros.core.plant.outcome import FallLimits, OutcomeWatch, check_step
from octopod_ros.topics import LEG_NAMES, MEASURED_POSE_TOPICS, MEASURED_TWIST_TOPICS, MODULE_NAMES, TOPICS

from .common import pose_arrays, robot_params, walk_plan

POSE_TOPICS = tuple(TOPICS[f'{m}_pose'] for m in MODULE_NAMES)
PLAN_INPUTS = (*POSE_TOPICS, TOPICS['joint_states'])
_ACTUATED = [i * 9 + k for i in range(8) for k in ACTUATED_INDEX]  # flat (72,) index of the 24 drives


class PlantCore(NamedTuple):
    """The compiled plant model, the tick period [ns], and where the drives' command comes from
    (``drive_targets``: :data:`~octopod_ros.specs.DRIVE_TARGETS`)."""

    model: PlantModel
    dt_ns: int
    drive_targets: str
    limits: FallLimits

    @property
    def from_controller(self) -> bool:
        """The drive targets come from the controller node (its targets or its whole command)."""
        return self.drive_targets != 'joint_states'


def disturbances(values: ParamValues) -> tuple[tuple[Push, ...], Payload | None]:
    """The push and the payload of the plant parameters (none at 0).

    Raises:
        ParameterError: a push direction of zero length (``push_direction`` named).
    """
    pushes: tuple[Push, ...] = ()
    impulse = values[specs.PUSH]
    if impulse > 0.0:
        direction = np.asarray(values[specs.PUSH_DIRECTION], dtype=np.float64)
        norm = float(np.linalg.norm(direction))
        if norm < 1e-9:
            msg = f'parameter push_direction = {list(direction)!r}: must not be zero with push = {impulse:g} N s'
            raise ParameterError(msg)
        duration = values[specs.PUSH_DURATION]
        force = direction / norm * impulse / duration
        pushes = (Push(module=values[specs.PUSH_MODULE], force=(float(force[0]), float(force[1]), float(force[2])),
                       start=values[specs.PUSH_AT], duration=duration),)
    mass = values[specs.PAYLOAD]
    return pushes, (Payload(mass=mass) if mass > 0.0 else None)


def plant_ground_of(values: ParamValues, foot_radius: float) -> Ground:
    """The plant's ground (docs/terrain.md): the plane of an affine ``surface`` without bumps, else
    :func:`~octopod_ros.core.plant.plan_ground` of the planned walk (an exact sphere, a height
    field within 0.5 mm, the bumps of ``roughness_*`` on it).

    Raises:
        ParameterError: the plan or the ground refuses the surface (the reason named).
    """
    amplitude = values[specs.ROUGHNESS_AMPLITUDE]
    surface = values[specs.SURFACE]
    if amplitude == 0.0 and plane_form(Surface(surface)) is not None:
        return ground_plane(surface)
    rough = None if amplitude == 0.0 else Roughness(amplitude=amplitude, wavelength=values[specs.ROUGHNESS_WAVELENGTH],
                                                    seed=values[specs.ROUGHNESS_SEED])
    try:
        plan = walk_plan(values)
    except ClosedChainError as err:  # a geometry the planner refuses: the gait node names it too
        msg = f'surface {surface!r}: the plant builds its ground from the planned walk, which fails: {err}'
        raise ParameterError(msg) from err
    return plan_ground(plan, roughness=rough, foot_radius=foot_radius)


class OctopodPlantNode(SimNode[PlantCore]):
    """One plant step per complete tick of inputs, stamped like them."""

    DECL = specs.PLANT

    @classmethod
    def build_core(cls, values: ParamValues) -> PlantCore:
        """The plant model, tick period and target source.

        Raises:
            ParameterError: a ground ``plan_ground`` refuses (the surface and the reason named), a
                constraint time constant
                shorter than two internal steps, or a tick that is not a whole number of
                internal steps (the parameter named).
        """
        dt_ns = period_ns(values[specs.RATE_HZ])
        limit = values[specs.EFFORT_LIMIT]
        check_step(values[specs.INTERNAL_RATE_HZ])
        try:
            pushes, payload = disturbances(values)
            settings = PlantSettings(rate_hz=values[specs.INTERNAL_RATE_HZ], friction=values[specs.FRICTION],
                                     impratio=values[specs.IMPRATIO],
                                     noslip_iterations=values[specs.NOSLIP_ITERATIONS], pushes=pushes,
                                     payload=payload)
            gains = DriveGains(kp=values[specs.KP], kd=values[specs.KD], feedforward=values[specs.FEEDFORWARD],
                               target=values[specs.TARGET], effort_limit=None if limit == 0.0 else limit)
            pm = build_plant_model(robot_params(values), plant_ground_of(values, settings.foot_radius), settings,
                                   gains)
        except ParameterError as err:
            msg = f'octopod_plant parameters: {err}'
            raise ParameterError(msg) from err
        steps = dt_ns * settings.rate_hz / 1e9
        if abs(steps - round(steps)) > 1e-9:
            msg = (f'parameter internal_rate_hz = {settings.rate_hz!r} Hz: the tick 1/rate_hz = {dt_ns} ns must be '
                   f'a whole number of internal steps')
            raise ParameterError(msg)
        limits = FallLimits(max_tilt=values[specs.FALL_TILT], max_drop=values[specs.FALL_DROP],
                            min_feet=values[specs.FALL_MIN_FEET], low_contact_time=values[specs.FALL_TIME],
                            max_offset=values[specs.WORKSPACE_OFFSET])
        return PlantCore(pm, dt_ns, values[specs.DRIVE_TARGET], limits)

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.pm, self.dt_ns, targets, limits = self.core
        self.whole_command = targets == 'controller'
        self.watch = OutcomeWatch(limits)
        self.plant: OctopodPlant | None = None
        self.failed: str | None = None
        drop = report_drop(self)
        commands = {'joint_states': (TOPICS['torque_command'],),
                    'joint_command': (TOPICS['torque_command'], TOPICS['joint_command']),
                    'controller': (TOPICS['joint_command'],)}[targets]
        self.plan_in = StampCollector(PLAN_INPUTS, on_drop=drop)
        self.command_in = StampCollector(commands, on_drop=drop)
        self.steps = StampCollector(('plan', 'command'), on_drop=drop)
        self.pub_js = self.create_publisher(JointState, TOPICS['measured_joint_states'], GRAPH_QOS)
        self.pub_pose = [self.create_publisher(PoseStamped, t, GRAPH_QOS) for t in MEASURED_POSE_TOPICS]
        self.pub_contacts = self.create_publisher(FootContacts, TOPICS['contacts'], GRAPH_QOS)
        self.pub_err = self.create_publisher(Vector3Stamped, TOPICS['tracking_error'], GRAPH_QOS)
        if self.whole_command:  # the rest of the state before the command: the balance controller's input
            self.pub_twist = [self.create_publisher(TwistStamped, t, GRAPH_QOS) for t in MEASURED_TWIST_TOPICS]
            self.pub_feedback = self.create_publisher(JointState, TOPICS['feedback_joint_states'], GRAPH_QOS)
        for topic in PLAN_INPUTS:
            kind = PoseStamped if topic in POSE_TOPICS else JointState
            self.subscribe(kind, topic, functools.partial(self._collect, self.plan_in, 'plan', topic))
        for topic in commands:
            self.subscribe(JointState, topic, functools.partial(self._collect, self.command_in, 'command', topic))

    def _collect(self, inputs: StampCollector, label: str, topic: str, msg: Any) -> None:
        done = inputs.add(topic, msg)
        if done is None:
            return
        t_ns, group = done
        if label == 'plan' and self.plant is None and self.failed is None:
            self.start(t_ns, group)
        ready = self.steps.add(label, group, t_ns)
        if ready is not None:
            t_ns, g = ready
            self.tick(t_ns, g['plan'], g['command'])

    def start(self, t_ns: int, plan: dict[str, Any]) -> None:
        """Place the robot at rest in the planned pose of ``t_ns`` and publish that pose as measured."""
        x, R = pose_arrays([plan[t] for t in POSE_TOPICS])
        modules = ModuleState(x_c=x, R=R)
        try:
            joints = plan[TOPICS['joint_states']]
            check_names('joint_states', joints.name, JOINT_NAMES)
            theta = np.asarray(joints.position, dtype=np.float64).reshape(8, 9)
            self.plant = OctopodPlant(self.pm, modules, theta, t0_ns=t_ns, dt_ns=self.dt_ns)
        except (ClosedChainError, ValueError) as err:
            self.failed = f'octopod plant cannot start at t = {t_ns * 1e-9:.3f} s: {err}'
            self.diagnostics.error(self.failed, stamp(t_ns))
            return
        self._publish_pose(self.plant)

    def tick(self, t_ns: int, plan: dict[str, Any], command: dict[str, Any]) -> None:
        """Publish the state at ``t_ns`` and integrate one tick under its command."""
        try:
            if self.failed is not None:
                raise ParameterError(self.failed)
            if self.plant is None or t_ns != self.plant.t_ns:
                at = 'not started' if self.plant is None else f'at {self.plant.t_ns * 1e-9:.3f} s'
                msg = f'command at t = {t_ns * 1e-9:.3f} s does not match the plant ({at}: a tick was lost upstream)'
                raise ParameterError(msg)
            sample = self.plant.step(self._command(plan, command))
        except (ClosedChainError, ValueError) as err:
            self.failed = self.failed or f'octopod plant stopped at t = {t_ns * 1e-9:.3f} s: {err}'
            self.diagnostics.error(self.failed, stamp(t_ns))
            return
        x_plan, R_plan = pose_arrays([plan[t] for t in POSE_TOPICS])
        outcome = self.watch.update(t_ns * 1e-9, x_plan, R_plan, sample.x, sample.R, sample.in_contact, sample.v)
        if outcome is not None:  # fell, left the workspace, diverged: this tick is the last one
            self.failed = outcome.message
            self.diagnostics.error(outcome.message, stamp(t_ns), **outcome.values())
            return
        self._publish_pose(self.plant)  # the pose of the next tick: the feedback edge
        self._publish(sample, x_plan[0])

    def _command(self, plan: dict[str, Any], command: dict[str, Any]) -> PlantCommand:
        """The drives' command: τ_ff and the targets of :attr:`drive_targets`, checked by name."""
        targets = command.get(TOPICS['joint_command'])
        tau = command[TOPICS['joint_command' if self.whole_command else 'torque_command']]
        check_names('joint_command' if self.whole_command else 'torque_command', tau.name, ACTUATED_JOINT_NAMES)
        if targets is None:
            joints = plan[TOPICS['joint_states']]
            check_names('joint_states', joints.name, JOINT_NAMES)
            q, qd = (np.asarray(a, dtype=np.float64)[_ACTUATED] for a in (joints.position, joints.velocity))
        else:
            check_names('joint_command', targets.name, ACTUATED_JOINT_NAMES)
            q, qd = (np.asarray(a, dtype=np.float64) for a in (targets.position, targets.velocity))
        return PlantCommand(tau_ff=np.asarray(tau.effort, dtype=np.float64), q_ref=q, qd_ref=qd)

    def _publish_pose(self, plant: OctopodPlant) -> None:
        """The measured module poses of the plant's current time, stamped with it (with the whole
        command from the controller, also the twists and joint states of that time)."""
        pose = plant.module_pose()
        xyzw = pose.quat_wxyz[:, [1, 2, 3, 0]]
        for j, pub in enumerate(self.pub_pose):
            self.publish(pub, pose_stamped(plant.t_ns, pose.x[j].tolist(), xyzw[j].tolist()))
        if not self.whole_command:
            return
        state = plant.measure()
        for j, pub in enumerate(self.pub_twist):
            self.publish(pub, TwistStamped(header=header(plant.t_ns), twist=Twist(
                linear=vector3(state.v[j].tolist()), angular=vector3(state.omega[j].tolist()))))
        self.publish(self.pub_feedback, joint_state(plant.t_ns, JOINT_NAMES, state.theta.ravel(),
                                                    state.theta_dot.ravel()))

    def _publish(self, s: PlantSample, planned_x1: np.ndarray) -> None:
        t_ns = s.t_ns
        effort = np.zeros(72)
        effort[_ACTUATED] = s.effort
        self.publish(self.pub_js, joint_state(t_ns, JOINT_NAMES, s.theta, s.theta_dot, effort))
        self.publish(self.pub_contacts, FootContacts(
            header=header(t_ns), name=list(LEG_NAMES), in_contact=s.in_contact.tolist(),
            force=float64_seq(s.contact_force), position=float64_seq(s.feet), slip=float64_seq(s.slip)))
        self.publish(self.pub_err, vector3_stamped(t_ns, s.x[0] - planned_x1))


def main(args: list[str] | None = None) -> int:
    """``ros2 run closed_chain_sim octopod_plant``."""
    return run_node(OctopodPlantNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
