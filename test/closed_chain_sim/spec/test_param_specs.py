"""Node parameters declared once (ParamSpec): validation messages, ROS descriptors, int -> float on
every path (NodeSpec overrides, params YAML, ``-p name:=value`` of a ``ros2 run``-style process), and
every node's ``--help`` from its declaration."""

from __future__ import annotations

import math
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import pytest

from closed_chain_sim.core.errors import ParameterError
from closed_chain_sim.runtime.graph.config_files import yaml_value
from closed_chain_sim.spec.param import ParamSpec, validate_values

DURATION = ParamSpec('duration', 3.0, 'Traversal time', unit='s', gt=0.0)
BETA = ParamSpec('beta', 0.0, 'Tilt', unit='rad', gt=-math.pi / 2, lt=math.pi / 2, constraint='|beta| < pi/2')
MODE = ParamSpec('mode', 'dynamic', 'Mode', choices=('static', 'dynamic'))
OFFSET = ParamSpec('initial_offset', (0.0, 0.0), 'Offset', unit='m', length=2)
COUNT = ParamSpec('count', 3, 'A count', ge=1, lt=10)


@pytest.mark.parametrize(('spec', 'value', 'want'), [
    (DURATION, 10, 10.0),                  # an integer for a float parameter is that float
    (DURATION, 2.5, 2.5),
    (OFFSET, [0, 1], (0.0, 1.0)),          # an integer list for a float list (a tuple: immutable)
    (OFFSET, (0.1, -0.2), (0.1, -0.2)),
    (MODE, 'static', 'static'),
    (COUNT, 1, 1),
])
def test_values_are_converted(spec: ParamSpec, value: Any, want: Any) -> None:
    got = spec.validate(value)
    assert got == want and type(got) is type(want)
    if isinstance(got, tuple):
        assert all(type(v) is float for v in got)


@pytest.mark.parametrize(('spec', 'value', 'message'), [
    (DURATION, 0.0, 'parameter duration = 0.0 s: must be > 0'),
    (DURATION, -2, 'parameter duration = -2.0 s: must be > 0'),
    (DURATION, math.nan, 'parameter duration = nan s: must be finite'),
    (DURATION, 'ten', "parameter duration = 'ten': expected a number"),
    (DURATION, True, 'parameter duration = True: expected a number'),   # a bool is no number here
    (BETA, 2.0, 'parameter beta = 2.0 rad: must satisfy |beta| < pi/2'),
    (MODE, 'quasi', "parameter mode = 'quasi': expected one of ['static', 'dynamic']"),
    (OFFSET, [0.0], 'parameter initial_offset = [0.0]: expected 2 values, got 1'),
    (OFFSET, ['a', 'b'], "parameter initial_offset = ['a', 'b']: expected a non-empty list of numbers"),
    (COUNT, 10, 'parameter count = 10: must be >= 1 and < 10'),
    (COUNT, 2.0, 'parameter count = 2.0: expected an integer'),
])
def test_bad_values_name_the_parameter_and_the_bound(spec: ParamSpec, value: Any, message: str) -> None:
    with pytest.raises(ParameterError) as err:
        spec.validate(value)
    assert str(err.value) == message


def test_a_default_outside_its_own_bounds_is_refused() -> None:
    with pytest.raises(ParameterError, match=r'parameter rate = 0.0 Hz: must be > 0'):
        ParamSpec('rate', 0.0, 'Rate', unit='Hz', gt=0.0)


def test_validate_values_fills_defaults_and_refuses_unknown_names() -> None:
    values = validate_values((DURATION, MODE), {'duration': 4})
    assert values.by_name() == {'duration': 4.0, 'mode': 'dynamic'} and values[DURATION] == 4.0
    with pytest.raises(ParameterError, match=r"^node_x: unknown parameter\(s\) \['durration'\]; "
                                             r"valid: \['duration', 'mode'\]$"):
        validate_values((DURATION, MODE), {'durration': 4.0}, who='node_x')


def test_descriptor_carries_type_range_constraints_and_read_only() -> None:
    from rcl_interfaces.msg import ParameterType

    from closed_chain_sim.runtime.nodes.ros_params import descriptor

    d = descriptor(DURATION)
    assert (d.name, d.type, d.read_only) == ('duration', ParameterType.PARAMETER_DOUBLE, True)
    assert d.description == 'Traversal time [s]' and d.additional_constraints == '> 0'
    assert (d.floating_point_range[0].from_value, d.floating_point_range[0].to_value) == (0.0, math.inf)
    b = descriptor(BETA).floating_point_range[0]
    assert (b.from_value, b.to_value) == (-math.pi / 2, math.pi / 2)
    c = descriptor(COUNT)
    assert c.type == ParameterType.PARAMETER_INTEGER and not c.floating_point_range
    assert (c.integer_range[0].from_value, c.integer_range[0].to_value) == (1, 9)   # lt 10 -> to 9
    m = descriptor(MODE)
    assert m.type == ParameterType.PARAMETER_STRING and m.additional_constraints == "one of ['static', 'dynamic']"
    assert descriptor(OFFSET).type == ParameterType.PARAMETER_DOUBLE_ARRAY


def test_yaml_values_read_back_with_their_type() -> None:
    import yaml

    for value in (1e-10, 3.0, -2.5e-7, 10, 'z - 0.05*sin(2*x)', True, 'say "hi"'):
        assert yaml.safe_load(yaml_value(value)) == value and type(yaml.safe_load(yaml_value(value))) is type(value)
    for items in (('line',), (0.0, 1.0)):  # tuples as YAML lists
        assert yaml.safe_load(yaml_value(items)) == list(items)


# ---------------------------------------------------------------------- on real nodes
def test_node_declares_typed_read_only_descriptors_and_converts_overrides(ros_context: Any) -> None:
    from rcl_interfaces.msg import ParameterType
    from rclpy.parameter import Parameter

    from diamond_ros.nodes.trajectory_node import DiamondTrajectoryNode

    node = DiamondTrajectoryNode(context=ros_context, start_parameter_services=False,
                                 parameter_overrides=[Parameter('duration', value=2)])  # INTEGER override
    try:
        assert node.get_parameter('duration').value == 2.0
        assert node.get_parameter('duration').type_ == Parameter.Type.DOUBLE
        assert node.core.tset.T == 2.0
        d = node.describe_parameter('duration')
        assert d.type == ParameterType.PARAMETER_DOUBLE and d.read_only and d.floating_point_range[0].from_value == 0.0
        assert node.describe_parameter('direction').additional_constraints == (
            "one of ['right_to_left', 'left_to_right']")
        result = node.set_parameters([Parameter('duration', value=5.0)])[0]
        assert not result.successful and 'read-only' in result.reason
    finally:
        node.destroy_node()


def test_bad_override_is_a_parameter_error_naming_the_node(ros_context: Any) -> None:
    from rclpy.parameter import Parameter

    from octopod_ros.nodes.ik_node import OctopodIKNode

    with pytest.raises(ParameterError, match=r"^parameter L_s = 'wide': expected a number$"):
        OctopodIKNode(context=ros_context, start_parameter_services=False,
                      parameter_overrides=[Parameter('L_s', value='wide')])


def test_runner_node_specs_accept_integers_for_floats() -> None:
    from octopod_ros.nodes.trajectory_node import OctopodTrajectoryNode

    plan = OctopodTrajectoryNode.check_parameters({'duration': 1, 'gamma_f': 0.075, 'rate_hz': 100})
    assert plan.n == 101 and plan.config.duration == 1.0


def _env(domain: int) -> dict[str, str]:
    from helpers.rosutil import subprocess_env

    return subprocess_env(domain)


def _parameters_of(node_name: str, names: list[str], domain: int, timeout: float = 60.0) -> tuple[list, list]:
    """Values and descriptors of a running node's parameters, through its parameter services."""
    import rclpy
    from rclpy.context import Context
    from rclpy.parameter_client import AsyncParameterClient

    ctx = Context()
    rclpy.init(context=ctx, domain_id=domain)
    probe = rclpy.create_node('param_probe', context=ctx)
    try:
        client = AsyncParameterClient(probe, node_name)
        deadline = time.monotonic() + timeout
        while not client.wait_for_services(timeout_sec=0.5):
            assert time.monotonic() < deadline, f'{node_name} offered no parameter services'
        from rclpy.executors import SingleThreadedExecutor

        ex = SingleThreadedExecutor(context=ctx)
        ex.add_node(probe)
        values = client.get_parameters(names)
        ex.spin_until_future_complete(values, timeout_sec=timeout)
        descs = client.describe_parameters(names)
        ex.spin_until_future_complete(descs, timeout_sec=timeout)
        ex.shutdown()
        return list(values.result().values), list(descs.result().descriptors)
    finally:
        probe.destroy_node()
        rclpy.try_shutdown(context=ctx)


@pytest.mark.slow
@pytest.mark.ros
def test_ros2_run_style_process_takes_int_from_params_file_and_command_line(tmp_path: Path, domain_id: int) -> None:
    """``python -m octopod_ros.nodes.trajectory_node --ros-args --params-file f.yaml -p duration:=10``:
    ``gamma_f: 1`` (YAML) and ``duration:=10`` (command line) are INTEGER overrides of DOUBLE
    parameters; the node starts and holds them as doubles."""
    from rcl_interfaces.msg import ParameterType

    params = tmp_path / 'walk.yaml'
    params.write_text('/octopod_trajectory:\n  ros__parameters:\n    gamma_f: 1\n    duration: 40\n')
    proc = subprocess.Popen([sys.executable, '-m', 'octopod_ros.nodes.trajectory_node', '--ros-args',
                             '--params-file', str(params), '-p', 'duration:=10'],
                            env=_env(domain_id), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        values, descs = _parameters_of('/octopod_trajectory', ['duration', 'gamma_f'], domain_id)
    finally:
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=60)
    assert [(v.type, v.double_value) for v in values] == [(ParameterType.PARAMETER_DOUBLE, 10.0),
                                                            (ParameterType.PARAMETER_DOUBLE, 1.0)]
    assert all(d.read_only and d.type == ParameterType.PARAMETER_DOUBLE for d in descs)
    assert proc.returncode == 0, err
    assert 'Traceback' not in err and 'InvalidParameterTypeException' not in err


@pytest.mark.slow
@pytest.mark.ros
@pytest.mark.parametrize(('args', 'message'), [
    (['-p', 'duration:=abc'], "octopod_trajectory: error: parameter duration = 'abc': expected a number"),
    (['-p', 'duration:=-1'], 'octopod_trajectory: error: parameter duration = -1.0 s: must be > 0'),
])
def test_ros2_run_style_process_refuses_a_bad_value_without_traceback(args: list[str], message: str,
                                                                      domain_id: int) -> None:
    proc = subprocess.run([sys.executable, '-m', 'octopod_ros.nodes.trajectory_node', '--ros-args', *args],
                          env=_env(domain_id), capture_output=True, text=True, timeout=120, check=False)
    assert proc.returncode == 2
    assert proc.stderr.strip().splitlines()[-1] == message
    assert 'Traceback' not in proc.stderr


# ---------------------------------------------------------------------- --help from the declarations
def _node_modules() -> list[tuple[str, object]]:
    from closed_chain_sim.runtime.bags.player_node import PLAYER
    from closed_chain_sim.runtime.bags.recorder_node import RECORDER
    from closed_chain_sim.runtime.clock.clock_params import CLOCK
    from diamond_ros import specs as diamond_specs
    from octopod_ros import specs as octopod_specs

    return [(d.module, d) for d in (*diamond_specs.NODES, *octopod_specs.NODES, CLOCK, RECORDER, PLAYER)]


@pytest.mark.parametrize(('module', 'decl'), _node_modules(), ids=lambda v: v if isinstance(v, str) else '')
def test_node_help_lists_every_parameter_with_unit_and_default(module: str, decl: Any,
                                                               capsys: pytest.CaptureFixture[str]) -> None:
    """``<node module>.main(['--help'])`` (what ``python -m <module> --help`` and ``ros2 run
    closed_chain_sim <node> --help`` call): every parameter (the common ones too) with its help
    text, unit, bounds and default, and no node started (exit 0 at once)."""
    import importlib

    assert importlib.import_module(module).main(['--help']) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].startswith(f'usage: ros2 run closed_chain_sim {decl.name} ')
    for spec in decl.all_params():
        (line,) = [s for s in lines if s.startswith(f'  {spec.name}: ')]
        assert spec.help_text() in line, line
        assert line.endswith(f'(default: {spec.default_text() or "empty"})'), line
        if spec.unit:
            assert f'[{spec.unit}]' in line
    assert len([s for s in lines if s.startswith('  ')]) == len(decl.all_params())


def test_node_help_from_the_command_line() -> None:
    proc = subprocess.run([sys.executable, '-m', 'octopod_ros.nodes.plant_node', '--help'], capture_output=True,
                          text=True, timeout=120, check=False)
    assert proc.returncode == 0, proc.stderr
    assert '  kp: Drive position gains of theta2, theta6, theta19 [N m/rad]; >= 0 and 3 values (default: 200.0 ' \
           '200.0 200.0)' in proc.stdout
