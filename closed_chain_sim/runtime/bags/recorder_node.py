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

The first write that fails (a full disk: :mod:`.bag_stream`) ends the recording: that message is
the last one written, the bag is finished with the space of its reserve, and
:attr:`BagRecorderNode.write_failure` says where and when (the runner stops the graph on it).
``max_bag_size`` / ``max_bag_duration`` split the bag into several MCAP files (:mod:`.bag_writer`).
A ``/diagnostics`` status with an ``outcome`` value (a plant that fell, left its workspace or
diverged) is kept as :attr:`BagRecorderNode.outcome`; the run's ROS domain goes into
``metadata.yaml`` (``custom_data.ros_domain_id``).
"""

from __future__ import annotations

import contextlib
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, ClassVar

from diagnostic_msgs.msg import DiagnosticArray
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
from .bag_paths import BagPathError, recover_hint, write_spec_file
from .bag_stream import BagWriteError, error_text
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
INPUTS = ParamSpec('inputs', ('',), 'Topics from outside the graph (e.g. velocity commands): subscribed best effort + '
                                    'volatile, which every publisher matches, even one that appears later')
MAX_BAG_SIZE = ParamSpec('max_bag_size', 0, 'MCAP: bytes per bag file before the next one is started (0: one file)',
                         unit='B', ge=0)
MAX_BAG_DURATION = ParamSpec('max_bag_duration', 0.0, 'MCAP: log time per bag file before the next one is started '
                                                      '(0: one file)', unit='s', ge=0.0)
RECORDER_PARAMS = (OUTPUT, STORAGE, TOPICS, CHUNK_SPAN_PARAM, CHUNK_SIZE_PARAM, COMPRESSION_PARAM, REENCODE, RUN_SPEC,
                   INPUTS, MAX_BAG_SIZE, MAX_BAG_DURATION)
#: the QoS of an input topic (:data:`INPUTS`)
ANY_PUBLISHER_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=GRAPH_QOS.depth,
                               reliability=ReliabilityPolicy.BEST_EFFORT, durability=DurabilityPolicy.VOLATILE)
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


@dataclass(frozen=True)
class WriteFailure:
    """The write that ended a recording: the error, the bag, the sim time of the message [ns], the
    log-time span the bag holds, and whether the bag was finished (else ``bag_recover`` it)."""

    error: OSError
    bag: Path
    t_ns: int
    span_ns: tuple[int, int]
    finished: bool = True

    def line(self) -> str:
        """E.g. ``'no space left on out/T2 at t = 1.230 s; the bag holds 0.000 … 1.230 s'``."""
        t0, t1 = (t * 1e-9 for t in self.span_ns)
        line = (f'{error_text(self.error, self.bag)} at t = {self.t_ns * 1e-9:.3f} s; '
                f'the bag holds {t0:.3f} … {t1:.3f} s')
        return line if self.finished else f'{line} (unfinished: {recover_hint(self.bag)})'


@dataclass(frozen=True)
class Outcome:
    """A run's end reported by a node on ``/diagnostics`` (a status with an ``outcome`` value)."""

    kind: str                 # 'fell', 'left_workspace', 'diverged'
    t_ns: int
    node: str
    message: str
    values: dict[str, str]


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
        self.inputs = {t for t in values[INPUTS] if t}
        self.write_failure: WriteFailure | None = None
        self.outcome: Outcome | None = None
        try:
            self.writer = BagWriter(output, values[STORAGE], chunk_span=values[CHUNK_SPAN_PARAM],
                                    chunk_size=values[CHUNK_SIZE_PARAM], compression=values[COMPRESSION_PARAM],
                                    max_size=values[MAX_BAG_SIZE], max_duration=values[MAX_BAG_DURATION],
                                    custom_data={'ros_domain_id': str(self.context.get_domain_id())})
            if values[RUN_SPEC]:
                write_spec_file(self.writer.path, values[RUN_SPEC])
        except BagPathError as err:
            msg = f'parameter output: {err}'
            raise ParameterError(msg) from None
        except OSError as err:
            msg = f'parameter output: {output}: cannot create the bag: {err.strerror or err}'
            raise ParameterError(msg) from None
        self.get_logger().info(f'recording on ROS domain {self.context.get_domain_id()} into {self.writer.path}')
        self._subs: dict[str, Any] = {}
        self.latest: dict[str, int] = {}
        #: called with (topic, type name, CDR bytes, log time [ns]) of every message written, as
        #: written (a live view of the run: closed_chain_sim.live)
        self.taps: list[Callable[[str, str, bytes, int], None]] = []
        self.types: dict[str, str] = {}  # topic -> type name of every recorded topic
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
            self.types[topic] = typename
            qos = ANY_PUBLISHER_QOS if topic in self.inputs else subscription_qos(offered)
            self._subs[topic] = self.create_subscription(cls, topic, self._recorder(topic, typename, cls), qos,
                                                         raw=True)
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
            if writer.closed or self.write_failure is not None:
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
            if topic == '/diagnostics' and self.outcome is None:
                self._look_for_outcome(deserialize_message(data, cls), t_ns)
            with contextlib.suppress(BagWriteError):  # the writer is broken: reported below
                writer.write_serialized(topic, data, t_ns)
            if writer.error is not None:
                self._stop_recording(writer.error, t_ns)
            else:
                for tap in self.taps:
                    tap(topic, typename, data, t_ns)

        return record

    def _stop_recording(self, error: OSError, t_ns: int) -> None:
        """The first failed write: finish the bag now (the reserve's space) and say so once."""
        writer = self.writer
        self.close()
        finished = writer.broken is None and self._close_error is None
        span = (writer.span.start, writer.span.end) if sum(writer.counts.values()) else (0, 0)
        self.write_failure = WriteFailure(error, writer.path, t_ns, span, finished)
        self.get_logger().error(self.write_failure.line())

    def _look_for_outcome(self, msg: DiagnosticArray, t_ns: int) -> None:
        for status in msg.status:
            values = {kv.key: kv.value for kv in status.values}
            if 'outcome' in values:
                self.outcome = Outcome(values['outcome'], t_ns, status.name, status.message, values)
                return

    def _exact_cdr(self, topic: str, typename: str, data: bytes) -> bool:
        try:
            self.writer.store.deserialize_cdr(data, typename)
        except SerdeError as err:
            self.get_logger().warn(f'{topic}: the publisher sends bytes rosbags cannot read ({err}): '
                                   'recording this topic re-encoded from field values')
            return False
        return True

    _close_error: OSError | None = None

    def close(self) -> dict[str, int]:
        """Close the bag and log the per-topic counts (a file system that refuses the summary or
        ``metadata.yaml`` is logged, with how to recover the bag)."""
        already = self.writer.closed
        try:
            counts = self.writer.close()
        except OSError as err:
            self._close_error = err
            counts = dict(self.writer.counts)
            self.get_logger().error(f'{error_text(err, self.writer.path)}: the bag is unfinished; '
                                    f'{recover_hint(self.writer.path)}')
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
