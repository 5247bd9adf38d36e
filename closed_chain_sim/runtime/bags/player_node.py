"""Bag player node: replays a rosbag2 bag to its topics at a given rate, as stored (CDR bytes).

``rate`` scales the bag's own time line against the wall clock (1.0 = as recorded, 0 = as fast as
the subscribers acknowledge it); with ``publish_clock`` the bag's time line is also published on
``/clock``, once per distinct timestamp (one per tick of a recorded run), before the messages of
that time (a ``/clock`` topic stored in the bag is then not replayed twice).  The replay starts once
``wait_for_subscribers`` subscribers match ``/clock`` (published or replayed), else one of the
replayed topics, and ``start_delay`` later: a volatile subscriber (rclpy's sim-time clock, a
default-QoS one) gets nothing published before its own side of discovery has matched the player,
so it would miss the first ticks; with both it misses none.  ``wait_for_subscribers:=0`` and
``start_delay:=0`` start at once.
"""

from __future__ import annotations

import time
from collections.abc import Generator
from typing import Any, ClassVar

from rclpy.clock import Clock as RclClock
from rclpy.clock import ClockType
from rclpy.duration import Duration
from rosgraph_msgs.msg import Clock

from closed_chain_sim.core.errors import ParameterError
from closed_chain_sim.spec.nodes import NodeDecl
from closed_chain_sim.spec.param import ParamSpec

from ..clock.ticks import stamp
from ..nodes.node_main import run_node
from ..nodes.qos import GRAPH_QOS
from ..nodes.ros_node import RosNode
from ..nodes.ros_params import declare_parameters
from ..wire.convert import rclpy_type
from .bag_paths import BagPathError
from .bag_reader import READ_ERRORS, SerializedRecord, check_bag, read_serialized

START_DELAY = 0.5    # [s] wall: a subscriber's own side of discovery completes meanwhile
BURST = 100          # messages published per timer callback at most (other callbacks stay served)
TIMER_PERIOD = 0.005  # [s] wall
BAG = ParamSpec('bag', '', 'Bag directory (required)')
RATE = ParamSpec('rate', 1.0, 'Playback speed vs the wall clock; 0 = as fast as the subscribers acknowledge', ge=0.0)
PUBLISH_CLOCK = ParamSpec('publish_clock', False, 'Publish /clock from the bag timestamps, once per timestamp')
TOPICS = ParamSpec('topics', ('',), 'Topics to replay; empty: all')
WAIT_FOR_SUBSCRIBERS = ParamSpec('wait_for_subscribers', 1, 'Start once this many subscribers match /clock '
                                                            '(published or replayed), else one of the replayed '
                                                            'topics; 0 = at once', ge=0)
START_DELAY_PARAM = ParamSpec('start_delay', START_DELAY, 'Wall time between the subscribers matching and the first '
                                                          'message', unit='s', ge=0.0)
PLAYER_PARAMS = (BAG, RATE, PUBLISH_CLOCK, TOPICS, WAIT_FOR_SUBSCRIBERS, START_DELAY_PARAM)
PLAYER = NodeDecl('bag_player', 'closed_chain_sim.runtime.bags.player_node:BagPlayerNode', PLAYER_PARAMS,
                  'Replays a bag on its recorded topics (and /clock)', common=())


class BagPlayerNode(RosNode):
    """Publishes every message of ``bag`` on its recorded topic, paced by ``rate``."""

    DECL: ClassVar[NodeDecl] = PLAYER
    NODE_NAME: ClassVar[str] = PLAYER.name

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(self.NODE_NAME, **kwargs)
        values = declare_parameters(self, PLAYER_PARAMS)
        bag, topics = values[BAG], values[TOPICS]
        self.rate, self.publish_clock = values[RATE], values[PUBLISH_CLOCK]
        self.wait_for_subscribers, self.start_delay = values[WAIT_FOR_SUBSCRIBERS], values[START_DELAY_PARAM]
        if not bag:
            msg = f'parameter bag = {bag!r}: a bag directory is required'
            raise ParameterError(msg)
        try:
            available = check_bag(bag)
        except BagPathError as err:
            msg = f'parameter bag: {err}'
            raise ParameterError(msg) from None
        if self.publish_clock:
            available.pop('/clock', None)
        wanted = [t for t in topics if t]
        missing = sorted(set(wanted) - set(available))
        if missing:
            msg = f'parameter topics: {missing} not in the bag {bag} (it has {sorted(available)})'
            raise ParameterError(msg)
        replayed = {t: n for t, n in available.items() if not wanted or t in wanted}
        try:
            classes = {t: rclpy_type(n) for t, n in replayed.items()}
        except (ModuleNotFoundError, AttributeError) as err:
            msg = f'parameter bag: {bag}: a message type cannot be imported: {err}'
            raise ParameterError(msg) from None
        self.bag = bag
        self.pubs = {t: self.create_publisher(cls, t, GRAPH_QOS) for t, cls in classes.items()}
        self.clock_pub = self.create_publisher(Clock, '/clock', GRAPH_QOS) if self.publish_clock else None
        self._records: Generator[SerializedRecord] = read_serialized(bag, list(self.pubs))  # lazy
        self._next = next(self._records, None) if self.pubs else None
        self.sent = 0
        self.clocks = 0
        self.done = self._next is None
        self._t0_bag = self._next.t_ns if self._next is not None else 0
        self._clock_ns = -1
        self._matched: float | None = None   # wall time the subscribers matched
        self._wall0: float | None = None     # wall time of the first message
        self._waiting_logged = False
        steady = RclClock(clock_type=ClockType.STEADY_TIME)
        self._timer = self.create_timer(TIMER_PERIOD, self._on_timer, clock=steady)

    def _ready(self) -> bool:
        """Enough subscribers to start: on /clock when it is replayed or published (what sim-time
        nodes listen to), else on any replayed topic (the others get the transient-local history)."""
        if self.wait_for_subscribers == 0:
            return True
        clock = self.clock_pub or self.pubs.get('/clock')
        watched = [clock] if clock is not None else list(self.pubs.values())
        if any(p.get_subscription_count() >= self.wait_for_subscribers for p in watched):
            return True
        if not self._waiting_logged:
            self._waiting_logged = True
            what = '/clock' if clock is not None else 'a replayed topic'
            self.get_logger().info(f'waiting for {self.wait_for_subscribers} subscriber(s) on {what}')
        return False

    def _acked(self) -> bool:
        """Everything published so far has been acknowledged (rate 0 replays at the subscribers' pace)."""
        pubs = [*self.pubs.values(), *([self.clock_pub] if self.clock_pub is not None else [])]
        return all(p.wait_for_all_acked(Duration(seconds=0)) for p in pubs)

    def _on_timer(self) -> None:
        if self.done:
            return
        if self._wall0 is None:
            if self._matched is None and self._ready():
                self._matched = time.monotonic()
            if self._matched is None or time.monotonic() - self._matched < self.start_delay:
                return
            self._wall0 = time.monotonic()
        if self.rate == 0.0 and not self._acked():
            return
        due = None if self.rate == 0.0 else (time.monotonic() - self._wall0) * self.rate * 1e9
        try:
            self._publish_due(due)
        except READ_ERRORS as err:  # the bag broke off mid-way (its summary was intact)
            self.get_logger().error(f'bag {self.bag}: stopped after {self.sent} messages: {err}')
            self.done = True

    def _publish_due(self, due: float | None) -> None:
        for _ in range(BURST):
            rec = self._next
            if rec is None:
                self.done = True
                return
            if due is not None and rec.t_ns - self._t0_bag > due:
                return
            if self.clock_pub is not None and rec.t_ns > self._clock_ns:
                self._clock_ns = rec.t_ns
                self.clock_pub.publish(Clock(clock=stamp(rec.t_ns)))
                self.clocks += 1
            self.pubs[rec.topic].publish(rec.data)
            self.sent += 1
            self._next = next(self._records, None)
        self.done = self._next is None

    def destroy_node(self) -> None:
        """Close the bag, then destroy the node."""
        self._records.close()
        super().destroy_node()


def main(args: list[str] | None = None) -> int:
    """``ros2 run closed_chain_sim bag_player --ros-args -p bag:=...``: replay, then exit."""
    return run_node(BagPlayerNode, args, until_done=True, linger=1.0)


if __name__ == '__main__':
    raise SystemExit(main())
