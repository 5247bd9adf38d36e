"""A node's outputs do not depend on the order in which its inputs
arrive (a torque command before the reference that starts the plant is kept, not dropped), and the
stamp pairing is bounded in memory.  The nodes' callbacks are driven directly with crafted orders."""

from __future__ import annotations

import resource
import tracemalloc
from collections import defaultdict
from typing import Any

import numpy as np
import pytest
from rclpy.parameter import Parameter
from rclpy.serialization import serialize_message

from diamond_ros.nodes.dynamics_node import DiamondDynamicsNode
from diamond_ros.nodes.plant_node import DiamondPlantNode
from diamond_ros.nodes.trajectory_node import DiamondTrajectoryNode
from octopod_ros.nodes.dynamics_node import OctopodDynamicsNode
from octopod_ros.nodes.gait_node import OctopodGaitNode
from octopod_ros.nodes.ik_node import OctopodIKNode
from octopod_ros.nodes.trajectory_node import OctopodTrajectoryNode

pytestmark = [pytest.mark.ros]

DT = 10_000_000
N = 12
REF, CMD, MEAS = '/diamond/reference_point', '/diamond/torque_command', '/diamond/measured_point'


def _capture(node: Any) -> dict[str, list[Any]]:
    out: dict[str, list[Any]] = defaultdict(list)
    node.publish = lambda pub, msg: out[pub.topic_name].append(msg)
    return out


def _feed(node: Any, topic: str, msg: Any) -> None:
    """Deliver ``msg`` to ``node``'s subscription of ``topic`` (its callback, as the executor would: serialized
    for a raw subscription)."""
    (sub,) = [s for s in node.subscriptions if s.topic_name == topic]
    sub.callback(serialize_message(msg) if sub.raw else msg)


def _node(cls: type, ctx: Any, **params: Any) -> Any:
    return cls(context=ctx, parameter_overrides=[Parameter(k, value=v) for k, v in params.items()])


def _orders(streams: dict[str, list[Any]], seed: int = 7) -> dict[str, list[tuple[str, Any]]]:
    """Arrival orders that keep each topic in stamp order (what one reliable publisher guarantees):
    tick by tick in the given topic order, in the reverse topic order, each topic whole in turn
    (both ways), and seeded random interleavings."""
    names = list(streams)
    n = len(next(iter(streams.values())))
    orders = {'by_tick': [(t, streams[t][k]) for k in range(n) for t in names],
              'by_tick_reversed': [(t, streams[t][k]) for k in range(n) for t in reversed(names)],
              'topic_after_topic': [(t, m) for t in names for m in streams[t]],
              'topic_after_topic_reversed': [(t, m) for t in reversed(names) for m in streams[t]]}
    rng = np.random.default_rng(seed)
    for i in range(3):
        pos = dict.fromkeys(names, 0)
        merged = []
        while len(merged) < sum(len(s) for s in streams.values()):
            t = rng.choice([t for t in names if pos[t] < len(streams[t])])
            merged.append((t, streams[t][pos[t]]))
            pos[t] += 1
        orders[f'random_{i}'] = merged
    return orders


def _by_order(make: Any, streams: dict[str, list[Any]], most: int | None = None) -> dict[str, dict[str, list[Any]]]:
    """A fresh node (``make()``) per arrival order of ``streams``: its outputs per topic, by order name."""
    results = {}
    for name, order in list(_orders(streams).items())[:most]:
        node = make()
        out = _capture(node)
        for topic, msg in order:
            _feed(node, topic, msg)
        results[name] = dict(out)
        node.destroy_node()
    return results


@pytest.fixture
def diamond_inputs(ros_context: Any) -> dict[str, list[Any]]:
    """References of ticks 0..N-1 and the open-loop torque commands of the graph's own nodes."""
    traj, dyn = _node(DiamondTrajectoryNode, ros_context), _node(DiamondDynamicsNode, ros_context)
    refs, cmds = _capture(traj), _capture(dyn)
    for k in range(N):
        traj.on_tick(k * DT)
    for msg in refs[REF]:
        _feed(dyn, REF, msg)
    traj.destroy_node()
    dyn.destroy_node()
    return {REF: refs[REF], CMD: cmds[CMD]}


@pytest.mark.parametrize('hold', ['zoh', 'linear'])
def test_plant_output_is_independent_of_arrival_order(ros_context: Any, diamond_inputs: dict[str, list[Any]],
                                                      hold: str) -> None:
    results = _by_order(lambda: _node(DiamondPlantNode, ros_context, torque_hold=hold), diamond_inputs)
    reference = results['by_tick']
    steps = N - 1 if hold == 'linear' else N   # the linear hold needs the next command
    assert len(reference[MEAS]) == steps + 1   # the initial state, then one state per step
    assert len(reference['/diamond/tracking_error']) == N  # the states with a reference (ticks 0..N-1)
    for name, out in results.items():
        assert out == reference, name          # 'topic_after_topic_reversed': every command first


def test_closed_loop_dynamics_is_independent_of_arrival_order(ros_context: Any,
                                                             diamond_inputs: dict[str, list[Any]]) -> None:
    plant = _node(DiamondPlantNode, ros_context)
    states = _capture(plant)
    for ref, cmd in zip(diamond_inputs[REF], diamond_inputs[CMD], strict=True):
        _feed(plant, REF, ref)
        _feed(plant, CMD, cmd)
    plant.destroy_node()
    streams = {REF: diamond_inputs[REF], MEAS: states[MEAS][:N]}
    results = _by_order(lambda: _node(DiamondDynamicsNode, ros_context, controller='pd', kp=5.0, kd=0.2), streams)
    assert len(results['by_tick'][CMD]) == N
    for name, out in results.items():
        assert out == results['by_tick'], name


def test_octopod_ik_and_dynamics_are_independent_of_arrival_order(ros_context: Any) -> None:
    plan = {'duration': 1.0, 'gamma_f': 0.075}  # (a shorter walk plans slower: its gait search)
    traj, gait = _node(OctopodTrajectoryNode, ros_context, **plan), _node(OctopodGaitNode, ros_context, **plan)
    planned = _capture(traj)
    planned_gait = _capture(gait)
    n = 6
    for k in range(n):
        traj.on_tick(k * DT)
        gait.on_tick(k * DT)
    ik_in = {t: planned[t] for t in planned if t.endswith('module_references')}
    ik_in.update({t: planned_gait[t] for t in planned_gait if t.endswith('foot_targets')})
    ik_results = _by_order(lambda: _node(OctopodIKNode, ros_context), ik_in)
    assert len(ik_results['by_tick']['/octopod/joint_kinematics']) == n
    for name, out in ik_results.items():
        assert out == ik_results['by_tick'], name
    dyn_in = {t: planned[t] for t in planned if t.endswith('module_references')}
    dyn_in['/octopod/joint_kinematics'] = ik_results['by_tick']['/octopod/joint_kinematics']
    dyn_in['/octopod/gait_phase'] = planned_gait['/octopod/gait_phase']
    dyn_results = _by_order(lambda: _node(OctopodDynamicsNode, ros_context), dyn_in, most=4)
    assert len(dyn_results['by_tick']['/octopod/torque_command']) == n
    for name, out in dyn_results.items():
        assert out == dyn_results['by_tick'], name
    traj.destroy_node()
    gait.destroy_node()


def test_collector_pairs_once_refuses_stale_and_abandons_the_unpairable() -> None:
    from closed_chain_sim.runtime.nodes.stamps import StampCollector

    dropped: list[tuple[int, str, tuple[Any, ...]]] = []
    c = StampCollector(('a', 'b'), max_pending=4, on_drop=lambda *d: dropped.append(d))
    assert c.add('b', 'b2', 2) is None
    assert c.add('a', 'a1', 1) is None          # tick 1 will never get its 'b' (its node failed)
    assert c.add('a', 'a2', 2) == (2, {'b': 'b2', 'a': 'a2'})
    assert dropped == [(1, 'abandoned', ('a',))] and c.pending == {}
    assert c.add('b', 'b2 again', 2) is None    # a repeat of a paired tick is refused, not paired twice
    assert dropped[-1] == (2, 'stale', ('b',))
    for k in range(3, 10):                      # 'b' stops arriving: at most max_pending ticks are kept
        c.add('a', f'a{k}', k)
    assert sorted(c.pending) == [6, 7, 8, 9] and c.overflow == 3


def _growth(feed: Any, n: int) -> float:
    """Bytes still allocated after feeding ``n`` more inputs than a first ``n``."""
    feed(range(n))
    tracemalloc.start()
    before = tracemalloc.get_traced_memory()[0]
    feed(range(n, 3 * n))
    after = tracemalloc.get_traced_memory()[0]
    tracemalloc.stop()
    return after - before


def test_unpaired_inputs_do_not_grow_memory(ros_context: Any, diamond_inputs: dict[str, list[Any]]) -> None:
    """Closed-loop dynamics whose measured state stops (the plant failed) and a plant that gets no
    more commands: 4,000 more references each, the kept inputs stay bounded."""
    ref0 = diamond_inputs[REF][0]
    rss0 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss

    def refs(ticks: range) -> list[Any]:
        out = []
        for k in ticks:
            msg = type(ref0)()
            msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(k * DT, 1_000_000_000)
            msg.pose, msg.velocity, msg.acceleration = ref0.pose, ref0.velocity, ref0.acceleration
            out.append(msg)
        return out

    dyn = _node(DiamondDynamicsNode, ros_context, controller='pd', kp=5.0, kd=0.2)
    plant = _node(DiamondPlantNode, ros_context)
    _capture(dyn)
    _capture(plant)
    n = 2000
    dyn_growth = _growth(lambda ticks: [_feed(dyn, REF, m) for m in refs(ticks)], n)
    plant_growth = _growth(lambda ticks: [_feed(plant, REF, m) for m in refs(ticks)], n)
    rss1 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    print(f'kept-input growth over {2 * n} more ticks: dynamics {dyn_growth / 1e3:.1f} kB, '
          f'plant {plant_growth / 1e3:.1f} kB; max RSS {rss0 / 1e3:.0f} -> {rss1 / 1e3:.0f} MB')
    assert dyn_growth < 500e3 and plant_growth < 500e3  # bounded: ~0.1 MB whatever n; unbounded: > 2 MB
    dyn.destroy_node()
    plant.destroy_node()
