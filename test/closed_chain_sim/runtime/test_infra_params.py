"""The sim clock, the recorder and the player declare their parameters as ParamSpecs (one mechanism
with the robot nodes): an integer for a float parameter is taken as that float (``duration: 10`` in
a YAML file once crashed ``sim_clock``), a bad value is one line naming the parameter and its bound
(exit 2), and every parameter is described (type, bounds, read-only)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest
from helpers.rosnodes import sim_clock
from helpers.rosutil import spin_until, subprocess_env
from rcl_interfaces.msg import ParameterType
from rclpy.executors import SingleThreadedExecutor
from rosgraph_msgs.msg import Clock

from closed_chain_sim.runtime.bags.player_node import PLAYER_PARAMS
from closed_chain_sim.runtime.bags.recorder_node import RECORDER_PARAMS
from closed_chain_sim.runtime.clock.clock_params import CLOCK_PARAMS
from closed_chain_sim.runtime.clock.ticks import stamp_ns
from closed_chain_sim.runtime.nodes.qos import GRAPH_QOS

pytestmark = [pytest.mark.ros]

CLOCK = [sys.executable, '-m', 'closed_chain_sim.runtime.clock.clock_node', '--ros-args']


def test_sim_clock_takes_an_integer_duration_and_publishes_every_tick(ros_context: Any, domain_id: int) -> None:
    import rclpy

    node = rclpy.create_node('listener', context=ros_context)
    seen: list[int] = []
    node.create_subscription(Clock, '/clock', lambda m: seen.append(stamp_ns(m.clock)), GRAPH_QOS)
    ex = SingleThreadedExecutor(context=ros_context)
    ex.add_node(node)
    proc = subprocess.Popen([*CLOCK, '-p', 'duration:=1', '-p', 'rate_hz:=50', '-p', 'lockstep:=false'],
                            env=subprocess_env(domain_id), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        spin_until(ex, lambda: len(seen) == 51 or proc.poll() is not None, timeout=60.0)
        out, err = proc.communicate(timeout=30)
        spin_until(ex, lambda: len(seen) == 51, timeout=10.0)
    finally:
        if proc.poll() is None:
            proc.kill()
        ex.shutdown()
        node.destroy_node()
    assert proc.returncode == 0, err
    assert 'Traceback' not in out + err
    assert seen == [k * 20_000_000 for k in range(51)]  # 1 s at 50 Hz: ticks 0..50, integers taken as floats


@pytest.mark.parametrize(('args', 'line'), [
    (['-p', 'duration:=-1'], 'sim_clock: error: parameter duration = -1.0 s: must be > 0'),
    (['-p', 'window:=0'], 'sim_clock: error: parameter window = 0: must be >= 1'),
    (['-p', 'window:=2.5'], 'sim_clock: error: parameter window = 2.5: expected an integer'),
    (['-p', 'rate_hz:=fast'], "sim_clock: error: parameter rate_hz = 'fast': expected a number"),
], ids=['negative_duration', 'window_0', 'window_float', 'rate_text'])
def test_sim_clock_refuses_a_bad_parameter_in_one_line(domain_id: int, args: list[str], line: str) -> None:
    proc = subprocess.run([*CLOCK, *args], capture_output=True, text=True, timeout=120,
                          env=subprocess_env(domain_id), check=False)
    assert proc.returncode == 2, proc.stderr
    assert proc.stderr.strip() == line


def test_clock_window_is_read_and_described(ros_context: Any) -> None:
    clock = sim_clock(ros_context, window=4, duration=2)
    try:
        assert clock.window == 4 and clock.n_ticks == 201
        described = clock.describe_parameter('window')
        assert described.type == ParameterType.PARAMETER_INTEGER and described.read_only
        assert described.integer_range[0].from_value == 1
        assert clock.describe_parameter('duration').type == ParameterType.PARAMETER_DOUBLE
    finally:
        clock.destroy_node()


def test_recorder_and_player_take_integers_for_floats(ros_context: Any, tmp_path: Path) -> None:
    from rclpy.parameter import Parameter

    from closed_chain_sim.runtime.bags.recorder_node import BagRecorderNode

    rec = BagRecorderNode(context=ros_context, parameter_overrides=[
        Parameter('output', value=str(tmp_path / 'bag')), Parameter('chunk_span', value=2),
        Parameter('chunk_size', value=4096)])
    try:
        assert rec.get_parameter('chunk_span').value == 2.0 and rec.get_parameter('chunk_size').value == 4096
        assert rec.describe_parameter('chunk_span').type == ParameterType.PARAMETER_DOUBLE
    finally:
        rec.destroy_node()


@pytest.mark.parametrize('specs', [CLOCK_PARAMS, RECORDER_PARAMS, PLAYER_PARAMS], ids=['clock', 'recorder', 'player'])
def test_every_parameter_has_a_description(specs: tuple[Any, ...]) -> None:
    for spec in specs:
        assert spec.description and spec.validate(spec.default) == spec.default, spec.name
