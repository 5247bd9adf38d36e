"""Base of the robots' visuals nodes: ``/robot_description``, one MarkerArray per tick, ``/tf``.

A subclass lists its inputs (topic → message type) and draws one tick from the messages of that
tick (paired by header stamp, as every graph node computes from stamps,
docs/decisions/runtime-stamp-keyed-nodes.md), or the ticks queued in the clock window at once
(``draw_batch``, the same markers; docs/decisions/speed-batching-nodes.md):

* ``/robot_description`` (``std_msgs/String``, the URDF of the run's robot description), reliable
  and transient-local with depth 1 as robot_state_publisher offers it, published once, as soon as
  every input has a matched publisher (the robot graph lists it as a latched topic: the runner
  starts the clock once it is recorded, so the node sees every tick);
* ``<ns>/markers`` (``visualization_msgs/MarkerArray``, frame ``world``), one per tick, every
  marker stamped at the tick;
* ``/tf`` (``tf2_msgs/TFMessage``) with the transforms the URDF cannot derive from the joint
  states (``tf_transforms``), only where ``tf2_msgs`` is importable (a full ROS install): else one
  debug log and nothing.

The wall time of the drawing and publishing per tick is kept in :attr:`VisualsNode.cost_s`.
"""

from __future__ import annotations

import functools
import time
from collections.abc import Iterator
from typing import Any, ClassVar, TypeVar

from rclpy.clock import Clock
from rclpy.clock_type import ClockType
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from std_msgs.msg import String
from visualization_msgs.msg import MarkerArray

from closed_chain_sim.spec.nodes import MAX_BATCH

from ..clock.ticks import stamp
from ..wire.markers import Marker, marker_array_cdr
from .batching import Tick, TickBatcher
from .qos import GRAPH_QOS
from .sim_node import SimNode
from .stamps import StampCollector, report_drop

# robot_state_publisher's profile for robot_description: reliable, transient-local, keep last 1.
DESCRIPTION_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1, reliability=ReliabilityPolicy.RELIABLE,
                             durability=DurabilityPolicy.TRANSIENT_LOCAL)


CoreT = TypeVar('CoreT')


class VisualsNode(SimNode[CoreT]):
    """Pairs its inputs by stamp and publishes one MarkerArray per complete tick (override ``draw``)."""

    MARKERS_TOPIC: ClassVar[str] = ''       # the robot's topics module spells both
    DESCRIPTION_TOPIC: ClassVar[str] = ''

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.inputs: dict[str, type] = self.input_topics()
        self.collector = StampCollector(tuple(self.inputs), on_drop=report_drop(self))
        self.batcher = TickBatcher(self, self._draw_ticks, self.values[MAX_BATCH])
        self.cost_s = 0.0
        self.ticks = 0
        self.pub_markers = self.create_publisher(MarkerArray, self.MARKERS_TOPIC, GRAPH_QOS)
        self.pub_description = self.create_publisher(String, self.DESCRIPTION_TOPIC, DESCRIPTION_QOS)
        self.pub_tf = self._tf_publisher()
        self.subs = [self.subscribe(cls, topic, functools.partial(self._collect, topic))
                     for topic, cls in self.inputs.items()]
        # The description goes out once every input has a publisher matched: the runner starts the
        # clock once the recorder has it (a latched topic of the graph), so no tick is missed here
        # (the markers are not a lockstep gate), even with every node in a process of its own.
        self._description = String(data=self.urdf())
        self._connect_timer = self.create_timer(0.01, self._publish_description_when_connected,
                                                clock=Clock(clock_type=ClockType.STEADY_TIME))

    # -- to override -----------------------------------------------------------------------
    def input_topics(self) -> dict[str, type]:
        """Topic -> message type of the inputs of one tick (all header-stamped)."""
        raise NotImplementedError

    def urdf(self) -> str:
        """The URDF text of the run's robot."""
        raise NotImplementedError

    def draw(self, t_ns: int, msgs: dict[str, Any]) -> list[Marker]:
        """The markers of tick ``t_ns`` from its input messages (topic -> message)."""
        raise NotImplementedError

    def draw_batch(self, ticks: list[Tick]) -> Iterator[list[Marker]]:
        """The markers of each queued tick, oldest first, one tick at a time (a tick's markers are
        serialised before the next is drawn: :class:`~.markers.MarkerSet` updates its markers in
        place). Override to compute the ticks in one batch: the markers must be the same as
        ``draw`` gives for each tick alone."""
        for t_ns, msgs in ticks:
            yield self.draw(t_ns, msgs)

    def tf_transforms(self, t_ns: int, msgs: dict[str, Any]) -> list[tuple[str, str, Any, Any]]:  # noqa: ARG002
        """(parent, child, xyz (3,), quaternion xyzw (4,)) for ``/tf`` at tick ``t_ns``; none by default."""
        return []

    # -- wiring ----------------------------------------------------------------------------
    def _publish_description_when_connected(self) -> None:
        if all(sub.get_publisher_count() > 0 for sub in self.subs):
            self.pub_description.publish(self._description)
            self.destroy_timer(self._connect_timer)

    def _tf_publisher(self) -> Any:
        try:
            from tf2_msgs.msg import TFMessage
        except ImportError:
            # debug, not info: the pip wheels never have it, and a run's output stays its summary
            self.get_logger().debug('tf2_msgs is not importable (no full ROS install): /tf is not published; '
                                    'the markers and /robot_description are')
            return None
        return self.create_publisher(TFMessage, '/tf', GRAPH_QOS)

    def _collect(self, topic: str, msg: Any) -> None:
        done = self.collector.add(topic, msg)
        if done is not None:
            self.batcher.add(*done)

    def _draw_ticks(self, ticks: list[Tick]) -> None:
        wall0 = time.perf_counter()
        for (t_ns, msgs), markers in zip(ticks, self.draw_batch(ticks), strict=True):
            # the MarkerArray's CDR bytes, points and colours from the markers' arrays (published as they are)
            self.publish(self.pub_markers, marker_array_cdr(markers))
            self.diagnostics.output(stamp(t_ns))  # a MarkerArray has no header: the periodic OK from the tick
            if self.pub_tf is not None:
                self.publish(self.pub_tf, self._tf_message(t_ns, self.tf_transforms(t_ns, msgs)))
        self.cost_s += time.perf_counter() - wall0
        self.ticks += len(ticks)

    def _tf_message(self, t_ns: int, transforms: list[tuple[str, str, Any, Any]]) -> Any:
        from geometry_msgs.msg import TransformStamped
        from tf2_msgs.msg import TFMessage

        out = []
        for parent, child, xyz, quat in transforms:
            tr = TransformStamped(child_frame_id=child)
            tr.header.stamp, tr.header.frame_id = stamp(t_ns), parent
            tr.transform.translation.x, tr.transform.translation.y, tr.transform.translation.z = (float(v) for v in xyz)
            r = tr.transform.rotation
            r.x, r.y, r.z, r.w = (float(v) for v in quat)
            out.append(tr)
        return TFMessage(transforms=out)

    def destroy_node(self) -> None:
        """Log the drawing cost, then destroy the node."""
        if self.ticks:
            self.get_logger().debug(f'{self.ticks} ticks drawn, {1e3 * self.cost_s / self.ticks:.3f} ms per tick')
        super().destroy_node()
