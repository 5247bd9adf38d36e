"""Cost per tick of the visuals nodes (drawing + publishing one MarkerArray) and of recording it.

Feeds the octopod and diamond visuals nodes the messages of planned ticks (built as the graph's
nodes build them), outside any executor, and times per tick (best of ``--repeat`` passes, each
from a fresh node state) (1) the node's work: ``draw`` (the geometry into the type store's Marker
messages, points and colours as numpy rows) and the MarkerArray's CDR bytes written from them
(``markers.marker_array_cdr``: the writer the type store's plan generates) and published, beside
the baseline of the same MarkerArray as rclpy objects (a ``Point`` per point) published (the
message route), (2) the recorder's part: it records the CDR bytes as delivered, so the bag
writer's ``write_serialized`` of those bytes; with the projection onto the 40 s octopod walk
(4001 ticks; the speed goal of that whole graph is ≤ 8 s).  Before / after a change:
``python bench/side_by_side.py -- bench/bench_visuals.py``.

With ``--graph SECONDS`` it also runs the octopod walk graph of that duration with and without the
visuals node (same clock, recorder, executor) and prints both wall times; with ``--animate BAG...``
it times ``write_animation`` of each bag (the robot from the bag's markers topic).

Usage: ``python bench/bench_visuals.py [--ticks 400] [--profile] [--graph 40 [--graph-only] [--processes]]
[--animate BAG ...]``.
"""

from __future__ import annotations

import argparse
import cProfile
import os
import pstats
import sys
import time
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from bench.timing import pin_one_core
from closed_chain_sim.runtime.nodes.env import force_local_dds


def octopod_inputs(n: int) -> list[tuple[int, dict[str, object]]]:
    """(t_ns, topic -> message) of the first ``n`` ticks of the thesis walk."""
    from closed_chain_sim.runtime.wire.messages import header, joint_state, pose_stamped
    from closed_chain_sim_msgs.msg import DynamicsResult, GaitPhase
    from octopod_ros.core import JOINT_NAMES, ModuleState, WalkConfig, default_params, leg_ik, plan_walk, walk_dynamics
    from octopod_ros.nodes.common import quat_xyzw
    from octopod_ros.topics import LEG_NAMES, TOPICS

    plan = plan_walk(WalkConfig(duration=n / 100.0, gamma_f=3.0 * n / 4000.0))
    p = default_params()
    ik = leg_ik(p, ModuleState(plan.x, plan.R), plan.feet_p, trajectory=True)
    dyn = walk_dynamics(p, plan, static=False)
    out = []
    for k in range(plan.n):
        t = int(plan.t_ns[k])
        msgs: dict[str, object] = {TOPICS[f'module{j + 1}_pose']: pose_stamped(t, plan.x[k, j],
                                                                               quat_xyzw(plan.R[k, j]).tolist())
                                   for j in range(2)}
        msgs[TOPICS['joint_states']] = joint_state(t, JOINT_NAMES, ik.theta[k].ravel())
        msgs[TOPICS['gait_phase']] = GaitPhase(header=header(t), leg_name=list(LEG_NAMES),
                                               stance=[bool(s) for s in plan.stance[k]])
        msgs[TOPICS['dynamics']] = DynamicsResult(header=header(t), reaction_name=[f'{leg}_F07' for leg in LEG_NAMES],
                                                  reaction_force=dyn.F07[k].ravel().tolist())
        out.append((t, msgs))
    return out


def diamond_inputs(n: int) -> list[tuple[int, dict[str, object]]]:
    """(t_ns, topic -> message) of ``n`` ticks of the T2 semi-ellipse (plant = reference here)."""
    from closed_chain_sim.runtime.wire.messages import joint_state
    from diamond_ros.core import (
        ACTUATED_JOINT_NAMES,
        APPENDIX_B,
        JOINT_NAMES,
        inverse_dynamics,
        inverse_kinematics,
        semi_ellipse,
        trajectory_set,
    )
    from diamond_ros.topics import TOPICS

    t = np.arange(n) * 0.01
    ref = semi_ellipse(trajectory_set('T2'), 'right_to_left').sample(np.minimum(t, 3.0))
    theta = inverse_kinematics(APPENDIX_B, ref.q, ref.qd, ref.qdd).theta
    tau = inverse_dynamics(APPENDIX_B, ref.q, ref.qd, ref.qdd)
    return [(k * 10_000_000, {TOPICS['measured_joint_states']: joint_state(k * 10_000_000, JOINT_NAMES, theta[k]),
                              TOPICS['torque_command']: joint_state(k * 10_000_000, ACTUATED_JOINT_NAMES,
                                                                    effort=tau[k])})
            for k in range(n)]


class Cost(NamedTuple):
    """Per tick [ms] and points per MarkerArray of one visuals node."""

    draw: float       # the markers' geometry (numpy) into the Marker messages
    cdr: float        # marker_array_cdr + publish of the bytes (what the node does)
    message: float    # baseline: the same MarkerArray as rclpy objects + publish (the message route)
    recorder: float   # the recorder's part: write the delivered CDR bytes to the bag
    points: int


def measure(node: Any, inputs: list[tuple[int, dict[str, object]]], profile: bool) -> Cost:
    """Time the node's tick parts over ``inputs`` (the subscription callback's work, no executor)."""
    import tempfile

    from closed_chain_sim.runtime.bags.bag_writer import BagWriter
    from closed_chain_sim.runtime.wire.markers import marker_array_cdr

    pub = node.pub_markers
    node.next_static_ns = 0  # a pass starts as a run does: static markers at tick 0, an empty trace
    if hasattr(node, 'traced'):
        node.traced = 0
    written: list[bytes] = []
    spent = np.zeros(3)
    points = []
    prof = cProfile.Profile() if profile else None
    for t_ns, msgs in inputs:
        t0 = time.perf_counter()
        if prof:
            prof.enable()
        fields = node.draw(t_ns, msgs)
        t1 = time.perf_counter()
        data = marker_array_cdr(fields)
        pub.publish(data)
        t2 = time.perf_counter()
        if prof:
            prof.disable()
        pub.publish(marker_array_message(fields))
        t3 = time.perf_counter()
        spent += (t1 - t0, t2 - t1, t3 - t2)
        written.append(data)
        points.append(sum(len(m.points) for m in fields))
    if prof:
        pstats.Stats(prof).sort_stats('tottime').print_stats(14)
    with tempfile.TemporaryDirectory() as tmp:
        writer = BagWriter(Path(tmp) / 'bag')
        writer.add_topic(node.MARKERS_TOPIC, 'visualization_msgs/msg/MarkerArray')
        t0 = time.perf_counter()
        for (t_ns, _), data in zip(inputs, written, strict=True):
            writer.write_serialized(node.MARKERS_TOPIC, data, t_ns)
        writer.close()
        rec_s = time.perf_counter() - t0
    draw, cdr, message = 1e3 * spent / len(inputs)
    return Cost(draw, cdr, message, 1e3 * rec_s / len(inputs), int(np.mean(points)))


def marker_array_message(markers: list[Any]) -> Any:
    """The baseline: the same MarkerArray as rclpy objects (a ``Point`` / ``ColorRGBA`` per row)."""
    from geometry_msgs.msg import Point
    from std_msgs.msg import ColorRGBA
    from visualization_msgs.msg import Marker, MarkerArray

    from closed_chain_sim.runtime.clock.ticks import stamp

    out = []
    for f in markers:
        m = Marker(ns=f.ns, id=f.id, type=f.type, action=f.action, text=f.text)
        m.header.frame_id = f.header.frame_id
        m.header.stamp = stamp(f.header.stamp.sec * 1_000_000_000 + f.header.stamp.nanosec)
        p, o, s, c = f.pose.position, f.pose.orientation, f.scale, f.color
        m.pose.position.x, m.pose.position.y, m.pose.position.z = p.x, p.y, p.z
        m.pose.orientation.x, m.pose.orientation.y, m.pose.orientation.z, m.pose.orientation.w = o.x, o.y, o.z, o.w
        m.scale.x, m.scale.y, m.scale.z = s.x, s.y, s.z
        m.color = ColorRGBA(r=c.r, g=c.g, b=c.b, a=c.a)
        m.points = [Point(x=x, y=y, z=z) for x, y, z in np.asarray(f.points, dtype=np.float64).tolist()]
        m.colors = [ColorRGBA(r=r, g=g, b=b, a=a) for r, g, b, a in np.asarray(f.colors, np.float32).tolist()]
        out.append(m)
    return MarkerArray(markers=out)


def graph_pair(duration: float, processes: bool = False) -> None:
    """Wall time of the octopod walk graph without the visuals node, with it, and with it on the
    rclpy message route (the baseline: MarkerArray objects published; in-process runs only, the
    route is patched in this process), side by side in one run; ``processes``: a process per node."""
    import dataclasses
    import tempfile
    from unittest import mock

    from closed_chain_sim.runtime.nodes import visuals_node
    from closed_chain_sim.runtime.runner import run_graph
    from closed_chain_sim.spec.execution import Execution
    from octopod_ros.graph import octopod_graph
    from octopod_ros.runspec import OctopodRun
    from octopod_ros.topics import MARKERS, ROBOT_DESCRIPTION

    with_visuals = octopod_graph(OctopodRun.of(duration=duration, gamma_f=3.0 * duration / 40.0))
    without = dataclasses.replace(
        with_visuals, nodes=tuple(n for n in with_visuals.nodes if 'visuals' not in n.factory),
        record_topics=tuple(t for t in with_visuals.record_topics if t not in (MARKERS, ROBOT_DESCRIPTION)),
        latched_topics=())
    walls = {}
    cases: list[tuple[str, Any, Any]] = [('without visuals', without, None), ('with visuals', with_visuals, None)]
    if not processes:
        cases.append(('with visuals, message route', with_visuals, marker_array_message))
    for label, graph, route in cases:
        with tempfile.TemporaryDirectory() as out, mock.patch.object(
                visuals_node, 'marker_array_cdr', route or visuals_node.marker_array_cdr):
            execution = Execution(domain_id=int(os.environ.get('ROS_DOMAIN_ID', '77')), processes=processes)
            walls[label] = run_graph(graph, out, execution=execution).wall_time
    n = round(duration * 100) + 1
    load = '{:.2f} {:.2f} {:.2f}'.format(*os.getloadavg())
    base = walls['without visuals']
    mode = 'a process per node' if processes else 'in one process'
    print(f'octopod walk {duration:g} s ({n} ticks, {mode}), wall: without visuals {base:.2f} s; '
          + '; '.join(f'{k} {w:.2f} s (+{1e3 * (w - base) / n:.2f} ms/tick)' for k, w in walls.items() if w != base)
          + f' [load average {load}]', flush=True)


def animate(bags: list[str]) -> None:
    """Time write_animation of each bag (diamond or octopod by its markers topic)."""
    from closed_chain_sim.runtime.bags.bag_reader import bag_topics
    from diamond_ros.visuals.animation import write_animation as diamond
    from octopod_ros.visuals.animation import write_animation as octopod

    for bag in bags:
        write = octopod if '/octopod/markers' in bag_topics(bag) else diamond
        with tempfile_gif() as out:
            t0 = time.perf_counter()
            write(bag, out)
            wall = time.perf_counter() - t0
            size = out.stat().st_size
        load = '{:.2f} {:.2f} {:.2f}'.format(*os.getloadavg())
        print(f'animation of {bag}: {wall:.2f} s, {size / 1e6:.2f} MB [load average {load}]', flush=True)


def tempfile_gif() -> Any:
    """A temporary GIF path (removed afterwards)."""
    import contextlib
    import tempfile

    @contextlib.contextmanager
    def gif() -> Any:
        with tempfile.TemporaryDirectory() as tmp:
            yield Path(tmp) / 'a.gif'

    return gif()


def main() -> None:
    """Print one line per robot: node and recorder cost per tick, and the 40 s walk projection."""
    force_local_dds()  # before any node: discovery on loopback only
    parser = argparse.ArgumentParser()
    parser.add_argument('--ticks', type=int, default=400)
    parser.add_argument('--repeat', type=int, default=3, help='passes over the ticks; the best is printed')
    parser.add_argument('--profile', action='store_true')
    parser.add_argument('--graph', type=float, default=None, help='also run the walk graph of this duration [s]')
    parser.add_argument('--animate', nargs='*', default=[], help='bags to animate')
    parser.add_argument('--graph-only', action='store_true', help='skip the per-tick node measurement')
    parser.add_argument('--processes', action='store_true', help='the graph runs with a process per node')
    args = parser.parse_args()
    if args.graph_only and args.graph:
        graph_pair(args.graph, args.processes)
        return
    if args.animate:
        animate(args.animate)
    import rclpy
    from rclpy.context import Context

    from diamond_ros.visuals.node import DiamondVisualsNode
    from octopod_ros.visuals.node import OctopodVisualsNode

    note = pin_one_core()
    ctx = Context()
    rclpy.init(context=ctx, domain_id=int(os.environ.get('ROS_DOMAIN_ID', '77')))
    try:
        Case = tuple[Any, list[tuple[int, dict[str, object]]], list[Any]]
        cases: tuple[Case, ...] = ((OctopodVisualsNode, octopod_inputs(args.ticks), []),
                                   (DiamondVisualsNode, diamond_inputs(args.ticks), []))  # plant + torques
        for cls, inputs, overrides in cases:
            node = cls(context=ctx, parameter_overrides=overrides, start_parameter_services=False)
            node.get_logger().set_level(40)
            runs = [measure(node, inputs, args.profile and k == 0) for k in range(args.repeat)]
            c = Cost(*(min(getattr(r, f) for r in runs) for f in Cost._fields))  # best of the repeats
            node_ms = c.draw + c.cdr
            print(f'{cls.NODE_NAME}: {len(inputs)} ticks, {c.points} points per MarkerArray: node {node_ms:.3f} '
                  f'ms/tick (draw {c.draw:.3f} + CDR bytes and publish {c.cdr:.3f}; baseline: rclpy message route '
                  f'{c.draw + c.message:.3f}); recorder (write the bytes) {c.recorder:.3f} ms/tick; 40 s walk '
                  f'(4001 ticks): {4001 * (node_ms + c.recorder) * 1e-3:.2f} s (baseline '
                  f'{4001 * (c.draw + c.message + c.recorder) * 1e-3:.2f} s)  [{note}]', flush=True)
            node.destroy_node()
    finally:
        rclpy.try_shutdown(context=ctx)
    if args.graph:
        graph_pair(args.graph, args.processes)


if __name__ == '__main__':
    main()
