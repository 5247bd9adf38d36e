"""Bag recorder node: every topic of the graph (or a list) into a rosbag2 bag, as rosbag2 records.

Messages are taken as the serialized CDR the middleware delivered (rclpy raw subscriptions: one
callback per message, public rclpy only) and written as they are: no decoding, no re-encoding.
The log time is the message's own stamp, read from the bytes (a leading ``header``, or the tick of
``/clock``), else the node's sim clock at receipt, so the bag of a lockstep run does not depend on
timing.  The first message of each topic is checked with rosbags; a publisher whose bytes are not
exact CDR (e.g. it republishes ``serialize_message`` output, which can carry trailing junk) has its
topic re-encoded from field values from then on (``reencode`` does that for every topic).  Each
topic is subscribed with a QoS its publishers can all serve, and their offered QoS goes into the
bag, as rosbag2 does.  The MCAP bag goes to disk chunk by chunk (``chunk_span``, ``chunk_size``):
after a crash ``bag_recover`` rebuilds it.  The bag is closed on a normal end, Ctrl-C and SIGTERM,
and the per-topic counts are logged.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any, ClassVar

from rclpy.clock import Clock as RclClock
from rclpy.clock import ClockType
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message
from rosbags.serde import SerdeError

from closed_chain_sim.core.errors import ParameterError
from closed_chain_sim.spec.execution import STORAGES
from closed_chain_sim.spec.nodes import NodeDecl
from closed_chain_sim.spec.param import ParamSpec

from ..nodes.node_main import run_node
from ..nodes.qos import GRAPH_QOS
from ..nodes.ros_node import RosNode
from ..nodes.ros_params import declare_parameters
from ..wire.convert import cdr_stamp_reader, rclpy_type, serialize
from .bag_paths import BagPathError, write_spec_file
from .bag_writer import CHUNK_SIZE, COMPRESSION, COMPRESSIONS, BagWriter
from .bag_writer import CHUNK_SPAN as DEFAULT_CHUNK_SPAN

IGNORED_TOPICS = frozenset({'/rosout', '/parameter_events'})
OUTPUT = ParamSpec('output', 'output/bag', 'Bag directory to create (must not exist; its parent must)')
STORAGE = ParamSpec('storage', 'mcap', 'Storage plugin: mcap (rosbag2 default, crash-safe) or sqlite3',
                    choices=STORAGES)
TOPICS = ParamSpec('topics', ('',), 'Topics to record; empty: every topic of the graph')
CHUNK_SPAN_PARAM = ParamSpec('chunk_span', DEFAULT_CHUNK_SPAN, 'MCAP: log time per chunk written to disk at most '
                                                               '(what a crash can lose)', unit='s', gt=0.0)
CHUNK_SIZE_PARAM = ParamSpec('chunk_size', CHUNK_SIZE, 'MCAP: bytes per chunk at most', ge=1)
COMPRESSION_PARAM = ParamSpec('compression', COMPRESSION, 'MCAP chunk compression', choices=tuple(COMPRESSIONS))
REENCODE = ParamSpec('reencode', False, 'Re-encode every message from its field values (slower; exact CDR whatever '
                                        'the publishers send)')
RUN_SPEC = ParamSpec('run_spec', '', 'The run spec (YAML) written into the bag directory as run_spec.yaml (empty: '
                                     'none)')
RECORDER_PARAMS = (OUTPUT, STORAGE, TOPICS, CHUNK_SPAN_PARAM, CHUNK_SIZE_PARAM, COMPRESSION_PARAM, REENCODE, RUN_SPEC)
RECORDER = NodeDecl('bag_recorder', 'closed_chain_sim.runtime.bags.recorder_node:BagRecorderNode', RECORDER_PARAMS,
                    'Records every topic of the graph (or a list) into a rosbag2 bag', common=())


def subscription_qos(offered: Sequence[QoSProfile]) -> QoSProfile:
    """The recorder's QoS for a topic, matched to its publishers as rosbag2 does: reliable if every
    publisher is, transient-local if every publisher is, else best effort / volatile (which match
    any publisher); the graph's QoS while no publisher is known yet."""
    if not offered:
        return GRAPH_QOS
    reliable = all(p.reliability == ReliabilityPolicy.RELIABLE for p in offered)
    latched = all(p.durability == DurabilityPolicy.TRANSIENT_LOCAL for p in offered)
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=GRAPH_QOS.depth,
                      reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE)


class BagRecorderNode(RosNode):
    """Subscribes to ``topics`` (all but /rosout and /parameter_events if empty) and records."""

    DECL: ClassVar[NodeDecl] = RECORDER
    NODE_NAME: ClassVar[str] = RECORDER.name

    def __init__(self, **kwargs: Any) -> None:
        overrides = list(kwargs.pop('parameter_overrides', []))
        if not any(p.name == 'use_sim_time' for p in overrides):
            overrides.append(Parameter('use_sim_time', value=True))
        super().__init__(self.NODE_NAME, parameter_overrides=overrides, **kwargs)
        values = declare_parameters(self, RECORDER_PARAMS)
        output = values[OUTPUT]
        self.reencode_all = values[REENCODE]
        self.wanted = [t for t in values[TOPICS] if t]
        try:
            self.writer = BagWriter(output, values[STORAGE], chunk_span=values[CHUNK_SPAN_PARAM],
                                    chunk_size=values[CHUNK_SIZE_PARAM], compression=values[COMPRESSION_PARAM])
            if values[RUN_SPEC]:
                write_spec_file(self.writer.path, values[RUN_SPEC])
        except BagPathError as err:
            msg = f'parameter output: {err}'
            raise ParameterError(msg) from None
        except OSError as err:
            msg = f'parameter output: {output}: cannot create the bag: {err.strerror or err}'
            raise ParameterError(msg) from None
        self._subs: dict[str, Any] = {}
        self.latest: dict[str, int] = {}
        steady = RclClock(clock_type=ClockType.STEADY_TIME)
        self._discover_timer = self.create_timer(0.05, self.discover, clock=steady)

    @property
    def counts(self) -> dict[str, int]:
        """Messages written per topic so far."""
        return dict(self.writer.counts)

    def discover(self) -> None:
        """Subscribe to every wanted topic whose type the graph now advertises."""
        for topic, types in self.get_topic_names_and_types():
            if topic in self._subs or topic in IGNORED_TOPICS:
                continue
            if self.wanted and topic not in self.wanted:
                continue
            typename = types[0]
            offered = [info.qos_profile for info in self.get_publishers_info_by_topic(topic)]
            try:
                cls = rclpy_type(typename)
                self.writer.add_topic(topic, typename, offered or [GRAPH_QOS])
            except (ModuleNotFoundError, AttributeError, KeyError) as err:
                self.get_logger().error(f'cannot record {topic} ({typename}): {err}',
                                        throttle_duration_sec=5.0)
                continue
            self._subs[topic] = self.create_subscription(cls, topic, self._recorder(topic, typename, cls),
                                                         subscription_qos(offered), raw=True)
        if self.wanted and set(self.wanted) <= set(self._subs):
            self._discover_timer.cancel()  # every listed topic is recorded: stop polling the graph

    def subscribed(self) -> set[str]:
        """Topics recorded so far."""
        return set(self._subs)

    def _recorder(self, topic: str, typename: str, cls: type) -> Callable[[bytes], None]:
        """The subscription callback that writes one message of ``topic`` (CDR bytes) to the bag."""
        writer, store, latest = self.writer, self.writer.store, self.latest
        stamp_of = cdr_stamp_reader(store, typename)
        clock = self.get_clock()
        reencode = self.reencode_all
        checked = False

        def record(data: bytes) -> None:
            nonlocal reencode, checked
            if writer.closed:
                return
            if not checked:  # once per topic: are the publisher's bytes exact CDR?
                checked = True
                reencode = reencode or not self._exact_cdr(topic, typename, data)
            t_ns = stamp_of(data) if stamp_of is not None else None
            if t_ns is None:  # no stamp of its own (or an empty MarkerArray): the sim time now
                t_ns = clock.now().nanoseconds
            if t_ns > latest.get(topic, -1):
                latest[topic] = t_ns
            if reencode:
                data = serialize(store, deserialize_message(data, cls), typename)
            writer.write_serialized(topic, data, t_ns)

        return record

    def _exact_cdr(self, topic: str, typename: str, data: bytes) -> bool:
        try:
            self.writer.store.deserialize_cdr(data, typename)
        except SerdeError as err:
            self.get_logger().warn(f'{topic}: the publisher sends bytes rosbags cannot read ({err}): '
                                   'recording this topic re-encoded from field values')
            return False
        return True

    def close(self) -> dict[str, int]:
        """Close the bag and log the per-topic counts."""
        already = self.writer.closed
        counts = self.writer.close()
        if not already:
            total = sum(counts.values())
            detail = ', '.join(f'{t}: {n}' for t, n in sorted(counts.items()))
            self.get_logger().info(f'bag {self.writer.path}: {total} messages ({detail})')
        return counts

    def destroy_node(self) -> None:
        """Close the bag, then destroy the node."""
        self.close()
        super().destroy_node()


def main(args: list[str] | None = None) -> int:
    """``ros2 run closed_chain_sim bag_recorder --ros-args -p output:=...``: record until stopped."""
    return run_node(BagRecorderNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
