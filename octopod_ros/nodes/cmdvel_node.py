"""Octopod trajectory generator of the ``cmdvel`` drive: module references, gait phase and foot
targets planned online from body velocity commands (docs/live.md; :mod:`.cmdvel` says where the
commands come from).

The online planner (:mod:`octopod_ros.core.planning.online`) integrates module 1 on the surface
F = 0 from the commands of ``/octopod/cmd_vel`` tick by tick, places module 2 by the sphere–curve
rule on the trail walked so far (Silva Rico 2009, ch. IV) and runs the online wave gait, whose
footholds come from the planner's predicted horizon. So this one node publishes what the
trajectory and the gait nodes publish for a planned walk (``/octopod/module{1,2}/pose``,
``/octopod/module_references``, ``/octopod/gait_phase``, ``/octopod/foot_targets``), plus
``/octopod/body_command``: each command as it took effect (the recorded command stream).
Refused, clamped or scaled commands are WARN statuses on ``/diagnostics``; a zero command brings
the body to rest with all eight feet down.
"""

from __future__ import annotations

from typing import Any, NamedTuple

from geometry_msgs.msg import PoseStamped, Twist, TwistStamped, Vector3
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy

from closed_chain_sim.runtime.nodes.node_main import run_node
from closed_chain_sim.runtime.nodes.qos import GRAPH_QOS
from closed_chain_sim.runtime.nodes.sim_node import SimNode
from closed_chain_sim.runtime.wire.messages import float64_seq, header, pose_stamped
from closed_chain_sim.spec.param import ParamValues
from closed_chain_sim_msgs.msg import BodyReferences, FootTargets, GaitPhase
from octopod_ros import specs
from octopod_ros.core.planning import BodyCommand, OnlineConfig, OnlinePlanner, OnlineSample
from octopod_ros.topics import LEG_NAMES, MODULE_NAMES, TOPICS

from .cmdvel import online_config, read_commands
from .common import foot_targets_msg, module_references_msg, quat_xyzw, run_name_of

#: commands are taken from reliable and best-effort publishers alike (a best-effort subscription
#: matches both; a teleop sends a few messages a second)
COMMAND_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=100, reliability=ReliabilityPolicy.BEST_EFFORT)
#: frame of the commanded twist: module 1's tangent frame (x forward, y left, z the surface normal)
COMMAND_FRAME = 'module1'


class CmdVelCore(NamedTuple):
    """The cmdvel drive's validated inputs: the planner's configuration and a replayed stream."""

    config: OnlineConfig
    commands: tuple[BodyCommand, ...]  # parameter ``commands`` ('' : none, listen to cmd_vel)
    twist_stamped: bool


class OctopodCmdVelTrajectoryNode(SimNode[CmdVelCore]):
    """Module references, gait phase, foot targets and the applied commands per tick of ``/clock``,
    planned online from the velocity commands (module docstring)."""

    DECL = specs.TRAJECTORY_CMDVEL

    @classmethod
    def build_core(cls, values: ParamValues) -> CmdVelCore:
        """The planner's configuration and the replayed commands (read and checked here)."""
        config = online_config(values)
        OnlinePlanner(config)  # the start pose on the surface, checked before a node exists
        return CmdVelCore(config, read_commands(values.get(specs.COMMANDS), config.dt_ns),
                          bool(values.get(specs.TWIST_STAMPED)))

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.name = run_name_of(self.values)
        self.planner = OnlinePlanner(self.core.config)
        for cmd in self.core.commands:
            self.planner.submit(cmd)
        self.pub_poses = [self.create_publisher(PoseStamped, TOPICS[f'{m}_pose'], GRAPH_QOS) for m in MODULE_NAMES]
        self.pub_refs = self.create_publisher(BodyReferences, TOPICS['module_references'], GRAPH_QOS)
        self.pub_phase = self.create_publisher(GaitPhase, TOPICS['gait_phase'], GRAPH_QOS)
        self.pub_feet = self.create_publisher(FootTargets, TOPICS['foot_targets'], GRAPH_QOS)
        self.pub_commands = self.create_publisher(TwistStamped, TOPICS['body_command'], GRAPH_QOS)
        self.sub_cmd_vel = None
        if not self.core.commands:
            kind = TwistStamped if self.core.twist_stamped else Twist
            self.sub_cmd_vel = self.create_subscription(kind, TOPICS['cmd_vel'], self.on_command, COMMAND_QOS)

    def arrival_stamp_ns(self) -> int:
        """The stamp of a command arriving now: the last tick planned (0 before the first)."""
        return max(0, self.planner.next_tick_ns - self.planner.dt_ns)

    def on_command(self, msg: Twist | TwistStamped) -> None:
        """Queue a command of ``/octopod/cmd_vel`` at its stamp (a Twist: the last planned tick)."""
        stamp = self.arrival_stamp_ns()
        twist = msg
        if isinstance(msg, TwistStamped):
            own = int(msg.header.stamp.sec) * 1_000_000_000 + int(msg.header.stamp.nanosec)
            stamp = own or stamp
            twist = msg.twist
        self.planner.submit(BodyCommand(stamp, twist.linear.x, twist.linear.y, twist.angular.z))

    def on_tick(self, t_ns: int) -> None:
        """Plan up to the tick and publish it (a tick never comes twice; a skipped one is planned)."""
        if t_ns < self.planner.next_tick_ns or t_ns % self.planner.dt_ns:
            self.diagnostics.error(f'octopod trajectory: tick {t_ns} ns is off the plan grid or already planned',
                                   header(t_ns).stamp)
            return
        while True:
            try:
                sample = self.planner.step()
            except ValueError as err:  # module 2 cannot be placed on the trail (named)
                self.diagnostics.error(f'octopod trajectory: {err}', header(t_ns).stamp)
                return
            if sample.t_ns >= t_ns:
                break
        self._publish_sample(sample)

    def _publish_sample(self, s: OnlineSample) -> None:
        t_ns = s.t_ns
        stamp = header(t_ns).stamp
        for text in s.diagnostics:
            self.diagnostics.warn(f'octopod trajectory: {text}', stamp)
        for cmd in s.commands:
            self.publish(self.pub_commands, TwistStamped(header=header(cmd.stamp_ns, COMMAND_FRAME), twist=Twist(
                linear=Vector3(x=cmd.vx, y=cmd.vy, z=0.0), angular=Vector3(x=0.0, y=0.0, z=cmd.wz))))
        quat = quat_xyzw(s.R)
        for j, pub in enumerate(self.pub_poses):
            self.publish(pub, pose_stamped(t_ns, s.x[j], quat[j]))
        self.publish(self.pub_refs, module_references_msg(t_ns, s.x, quat, s.v, s.omega, s.a, s.alpha,
                                                          (s.s, s.s_d, s.s_dd), self.name))
        self.publish(self.pub_phase, GaitPhase(
            header=header(t_ns), step_index=int(s.step), leg_name=list(LEG_NAMES), stance=s.stance.tolist(),
            swing_progress=float64_seq(s.progress)))
        self.publish(self.pub_feet, foot_targets_msg(t_ns, s.feet_p, s.feet_v, s.feet_a))


def main(args: list[str] | None = None) -> int:
    """``ros2 run closed_chain_sim octopod_cmdvel_trajectory``."""
    return run_node(OctopodCmdVelTrajectoryNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
