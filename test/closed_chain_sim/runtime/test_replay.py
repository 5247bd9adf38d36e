"""A diamond bag replayed with the project's player and recorded again equals its source, byte for
byte on every topic: the suite's messages are exact CDR, the bytes rclpy's serialiser makes.

Across a process boundary Fast DDS pads each sample with zero bytes to a multiple of 4 (in one
process the reader gets the writer's bytes; DEVELOPERS.md "Pitfalls"): with the player in a process
of its own, the topics whose CDR length is no multiple of 4 (strings last: the ReferencePoints'
``trajectory``, ``/diagnostics``; a bool last: ``/diamond/markers``) come back with 1-3 zero bytes
more, and only those bytes.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest
from helpers.rosutil import next_domain_id, spin_until, subprocess_env
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter
from rosbags.highlevel import AnyReader

from closed_chain_sim.runtime.bags.player_node import BagPlayerNode
from closed_chain_sim.runtime.bags.recorder_node import BagRecorderNode
from closed_chain_sim.runtime.runner import run_graph
from closed_chain_sim.spec.execution import Execution
from diamond_ros.graph import diamond_graph
from diamond_ros.runspec import DiamondRun

pytestmark = pytest.mark.ros
UNSTAMPED = {'/robot_description'}  # no stamp of its own: logged at the recorder's sim time at receipt

Payloads = dict[str, list[tuple[int, bytes]]]


def payloads(bag: Path) -> Payloads:
    """topic -> [(log time, CDR bytes)] in bag order."""
    out: Payloads = {}
    with AnyReader([bag]) as reader:
        for c, t, raw in reader.messages():
            out.setdefault(c.topic, []).append((t, bytes(raw)))
    return out


@pytest.fixture(scope='module')
def source(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The bag of a diamond closed-loop run (PD, 0.5 s): every node of the graph, markers included."""
    graph = diamond_graph(DiamondRun.of(trajectory_set='T2', direction='right_to_left', controller='pd', duration=0.5))
    return run_graph(graph, tmp_path_factory.mktemp('run'),
                     execution=Execution(domain_id=next_domain_id(), timeout=300.0)).bag


def rerecord(source: Path, out: Path, ctx: Any, domain: int, *, player_process: bool) -> Payloads:
    """Replay ``source`` as fast as the recorder acknowledges (rate 0) into a recorder of every
    topic it has; the player in this process or in one of its own."""
    want = payloads(source)
    total = sum(len(v) for v in want.values())
    rec = BagRecorderNode(context=ctx, parameter_overrides=[Parameter('output', value=str(out)),
                                                            Parameter('topics', value=sorted(want))])
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(rec)
    player: Any = None
    try:
        args = ['--ros-args', '-p', f'bag:={source}', '-p', 'rate:=0.0']
        if player_process:
            player = subprocess.Popen([sys.executable, '-m', 'closed_chain_sim.runtime.bags.player_node', *args],
                                      env=subprocess_env(domain), stderr=subprocess.PIPE, text=True)
            spin_until(ex, lambda: player.poll() is not None, timeout=180.0)
            assert player.returncode == 0, player.communicate()[1]
        else:
            player = BagPlayerNode(context=ctx, parameter_overrides=[Parameter('bag', value=str(source)),
                                                                     Parameter('rate', value=0.0)])
            ex.add_node(player)
            spin_until(ex, lambda: player.done, timeout=120.0)
        spin_until(ex, lambda: sum(rec.counts.values()) == total, timeout=60.0)
    finally:
        rec.close()
        ex.shutdown()
        rec.destroy_node()
        if isinstance(player, BagPlayerNode):
            player.destroy_node()
        elif player is not None and player.poll() is None:
            player.kill()
    return payloads(out)


def test_replayed_in_one_process_the_bag_is_recorded_byte_for_byte(source: Path, tmp_path: Path, ros_context: Any,
                                                                     domain_id: int) -> None:
    want = payloads(source)
    got = rerecord(source, tmp_path / 'again', ros_context, domain_id, player_process=False)
    assert sorted(got) == sorted(want)
    assert {'/diagnostics', '/diamond/markers', '/diamond/measured_point', '/diamond/reference_point'} <= set(want)
    for topic, messages in want.items():
        assert [data for _, data in got[topic]] == [data for _, data in messages], topic
        if topic not in UNSTAMPED:
            assert [t for t, _ in got[topic]] == [t for t, _ in messages], topic


@pytest.mark.slow
def test_across_processes_only_the_transport_padding_differs(source: Path, tmp_path: Path, ros_context: Any,
                                                             domain_id: int) -> None:
    want = payloads(source)
    got = rerecord(source, tmp_path / 'again', ros_context, domain_id, player_process=True)
    padded = set()
    for topic, messages in want.items():
        assert len(got[topic]) == len(messages), topic
        for (_, sent), (_, back) in zip(messages, got[topic], strict=True):
            assert back == sent + bytes(-len(sent) % 4), topic   # the padding, zero bytes, nothing else
            padded |= {topic} if len(back) != len(sent) else set()
    assert padded == {'/diagnostics', '/diamond/markers', '/diamond/measured_point', '/diamond/reference_point'}
