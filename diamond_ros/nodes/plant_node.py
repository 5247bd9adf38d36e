"""Diamond simulated plant: integrates the forward dynamics under the torque commands (García Gálvez 2008, §5.3).

The state (x, y, ẋ, ẏ) starts at rest at the first reference point (plus ``initial_offset``).  A
command stamped at tick k is held over [t_k, t_k+1] (zero-order hold, like a digital drive) and
the state at t_k+1 is published: ``/diamond/measured_pose`` (``PoseStamped``),
``/diamond/measured_joint_states`` (θ2..θ5 and rates), ``/diamond/measured_point`` (full point
for feedback) and ``/diamond/tracking_error`` (``Vector3Stamped``, measured − reference [m]).
When a step leaves the safe workspace the plant reports it (log + /diagnostics) and stops moving;
every later command is answered by the same report, so the lockstep clock is released tick by tick.
Inputs are paired by stamp (:class:`~closed_chain_sim.runtime.nodes.stamps.StampCollector`): the order in
which commands and references arrive does not matter, and memory stays bounded.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np
from geometry_msgs.msg import PoseStamped, Vector3Stamped
from sensor_msgs.msg import JointState

from closed_chain_sim.core.errors import ClosedChainError
from closed_chain_sim.core.types import F64
from closed_chain_sim.runtime.clock.ticks import period_ns, stamp, stamp_ns
from closed_chain_sim.runtime.nodes.node_main import run_node
from closed_chain_sim.runtime.nodes.qos import GRAPH_QOS
from closed_chain_sim.runtime.nodes.sim_node import SimNode
from closed_chain_sim.runtime.nodes.stamps import StampCollector, report_drop
from closed_chain_sim.runtime.wire.messages import joint_state, pose_stamped, vector3_stamped
from closed_chain_sim.spec.param import ParamValues
from closed_chain_sim_msgs.msg import ReferencePoint
from diamond_ros import specs
from diamond_ros.core import JOINT_NAMES, DiamondParams, forward_dynamics, ik_position, ik_velocity, step_fast
from diamond_ros.topics import TOPICS

from .common import plane_point, point_msg, robot_params, to_world


class PlantCore(NamedTuple):
    """The robot description, the hold interval [ns], the start offset (2,) [m], whether the
    command is interpolated (else held), and the integration tolerances."""

    p: DiamondParams
    dt_ns: int
    offset: F64
    linear_hold: bool
    rtol: float
    atol: float


class DiamondPlantNode(SimNode[PlantCore]):
    """Event-driven integration: one step per torque command."""

    DECL = specs.PLANT

    @classmethod
    def build_core(cls, values: ParamValues) -> PlantCore:
        """The plant's description, interval, offset, hold and tolerances.

        Raises:
            ValueError: a rate whose period is not a whole number of nanoseconds.
        """
        return PlantCore(robot_params(values), period_ns(values[specs.RATE_HZ]),
                         np.asarray(values[specs.INITIAL_OFFSET], dtype=np.float64),
                         values[specs.TORQUE_HOLD] == 'linear', values[specs.RTOL], values[specs.ATOL])

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.p, self.dt_ns, self.offset, self.linear_hold, self.rtol, self.atol = self.core
        self.state: np.ndarray | None = None        # (x, y, ẋ, ẏ) at self.t_ns
        self.t_ns = -1
        self.failed: str | None = None
        drop = report_drop(self)
        # A step from tick t needs the state at t and the command(s) of [t, t + dt]: the command of t
        # (zero-order hold), and with the linear hold also the command of t + dt ('next'). Whatever
        # the order of arrival (a command before the reference that starts the plant, a command
        # ahead of the state), the inputs wait in the collector until the step can be taken.
        self.steps = StampCollector(('state', 'command', 'next') if self.linear_hold else ('state', 'command'),
                                    on_drop=drop)
        self.errors = StampCollector(('reference', 'state'), on_drop=drop)  # tracking error at t
        self.pub_pose = self.create_publisher(PoseStamped, TOPICS['measured_pose'], GRAPH_QOS)
        self.pub_js = self.create_publisher(JointState, TOPICS['measured_joint_states'], GRAPH_QOS)
        self.pub_point = self.create_publisher(ReferencePoint, TOPICS['measured_point'], GRAPH_QOS)
        self.pub_err = self.create_publisher(Vector3Stamped, TOPICS['tracking_error'], GRAPH_QOS)
        self.create_subscription(ReferencePoint, TOPICS['reference_point'], self.on_reference, self.input_qos,
                                 raw=True)  # serialized: the tool point is read in place (plane_point)
        self.subscribe(JointState, TOPICS['torque_command'], self.on_command)

    def on_reference(self, data: bytes) -> None:
        """Start at the first reference (CDR bytes); pair references with states for the tracking error."""
        if self.failed is not None:
            return  # the state is frozen: no tracking error after the failure
        t_ns, q = plane_point(data)[:2]
        if self.state is None:
            self.t_ns = t_ns
            self._run(self._set_state(t_ns, np.concatenate((q + self.offset, np.zeros(2))), np.zeros(2)))
        self._publish_error(self.errors.add('reference', q, t_ns))

    def on_command(self, msg: JointState) -> None:
        """Queue a torque command; take every step its arrival makes possible."""
        t_ns = stamp_ns(msg.header.stamp)
        if self.failed is not None:
            self.diagnostics.error(self.failed, msg.header.stamp)  # releases the lockstep tick
            return
        tau = np.asarray(msg.effort, dtype=np.float64)
        if self.linear_hold:
            self._run(self.steps.add('next', tau, t_ns - self.dt_ns))
        self._run(self.steps.add('command', tau, t_ns))

    def _run(self, ready: tuple[int, dict[str, Any]] | None) -> None:
        """Integrate while a complete step is ready (a new state may complete a queued one)."""
        while ready is not None and self.failed is None:
            ready = self._step(*ready)

    def _step(self, t_ns: int, inputs: dict[str, Any]) -> tuple[int, dict[str, Any]] | None:
        """One tick [t, t + dt] under the held command(s); the step the new state completes, if any."""
        start, end = inputs['command'], inputs.get('next')
        try:
            state = step_fast(self.p, inputs['state'], start, self.dt_ns * 1e-9, rtol=self.rtol, atol=self.atol,
                         tau_end=end)
        except ClosedChainError as err:
            self.failed = f'plant stopped at t = {t_ns * 1e-9:.3f} s: {err}'
            self.diagnostics.error(self.failed, stamp(t_ns + (self.dt_ns if end is not None else 0)))
            return None
        return self._set_state(t_ns + self.dt_ns, state, start if end is None else end)

    def _set_state(self, t_ns: int, state: np.ndarray, tau: np.ndarray) -> tuple[int, dict[str, Any]] | None:
        """Publish the state at ``t_ns`` (accelerations under ``tau``); the step it completes, if any."""
        self.state, self.t_ns = state, t_ns
        q, qd = state[:2], state[2:]
        ik = ik_position(self.p, q)
        qdd = forward_dynamics(self.p, q, qd, tau)
        self.publish(self.pub_pose, pose_stamped(t_ns, to_world(q)))
        self.publish(self.pub_js, joint_state(t_ns, JOINT_NAMES, ik.theta, ik_velocity(self.p, ik, qd)))
        self.publish(self.pub_point, point_msg(t_ns, q, qd, qdd, 'measured'))
        self._publish_error(self.errors.add('state', q.copy(), t_ns))
        return self.steps.add('state', state, t_ns)

    def _publish_error(self, pair: tuple[int, dict[str, Any]] | None) -> None:
        if pair is not None:
            t_ns, group = pair
            self.publish(self.pub_err, vector3_stamped(t_ns, to_world(group['state'] - group['reference'])))

def main(args: list[str] | None = None) -> int:
    """``ros2 run closed_chain_sim diamond_plant``."""
    return run_node(DiamondPlantNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
