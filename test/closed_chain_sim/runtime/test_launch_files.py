"""Launch files: they parse, their arguments are the runner's options, and the nodes and
parameters they launch are the runner's graph for the same arguments (with the real ROS
``launch`` where it is importable, else with stand-ins of the few launch classes they use);
the ``config/<robot>_params.yaml`` files are current and load into every node."""

from __future__ import annotations

import ast
import importlib.util
import runpy
import sys
import types
from pathlib import Path
from typing import Any

import pytest
import yaml

from closed_chain_sim.runtime.graph.config_files import parameters_file_text
from closed_chain_sim.runtime.graph.graph import GraphSpec
from closed_chain_sim.runtime.graph.launch_support import COMMON_ARGUMENTS, launch_arguments
from closed_chain_sim.runtime.graph.registry import robot
from closed_chain_sim.spec.run import fields_of

REPO = Path(__file__).resolve().parents[3]
# (launch arguments, the same run as run_graph options)
CASES = {
    'diamond': ({'trajectory_set': 'T1', 'direction': 'left_to_right', 'controller': 'pd', 'duration': '2'},
                ['--set', 'T1', '--direction', 'left_to_right', '--controller', 'pd', '--duration', '2']),
    'octopod': ({'duration': '10', 'surface': 'z - 0.05*sin(2*x)', 'curve': '[gamma, 0.1*gamma, 0]',
                 'mode': 'static', 'graph': 'dynamics'},
                ['--duration', '10', '--surface', 'z - 0.05*sin(2*x)', '--curve', 'gamma', '0.1*gamma', '0',
                 '--mode', 'static']),
}


def _ros_launch_importable() -> bool:
    """The ROS ``launch`` package (PyPI's unrelated ``launch`` has no LaunchDescription)."""
    if importlib.util.find_spec('launch') is None or importlib.util.find_spec('launch_ros') is None:
        return False
    import launch

    return hasattr(launch, 'LaunchDescription')


class _Entity:
    """Stand-in of a launch action: keeps its constructor arguments."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        self.args, self.kwargs = args, kwargs


class _LaunchConfiguration:
    def __init__(self, name: str) -> None:
        self.name = name

    def perform(self, context: Any) -> str:
        return context.launch_configurations[self.name]


class _ParameterValue:
    def __init__(self, value: Any, *, value_type: Any) -> None:
        self.value, self.value_type = value, value_type


def _stand_in_modules(monkeypatch: pytest.MonkeyPatch) -> None:
    """``launch``, ``launch.actions``, ``launch.substitutions``, ``launch_ros.actions``,
    ``launch_ros.parameter_descriptions`` with the signatures the launch files use (checked
    against launch 3.4 / launch_ros 0.26, Jazzy): LaunchDescription(entities),
    DeclareLaunchArgument(name, *, default_value, description), OpaqueFunction(*, function),
    LaunchConfiguration(name).perform(context), Node(*, package, executable, name, output,
    parameters), ParameterValue(value, *, value_type)."""
    modules = {name: types.ModuleType(name) for name in (
        'launch', 'launch.actions', 'launch.substitutions', 'launch_ros', 'launch_ros.actions',
        'launch_ros.parameter_descriptions')}
    modules['launch'].LaunchDescription = _Entity  # type: ignore[attr-defined]
    modules['launch.actions'].DeclareLaunchArgument = _Entity  # type: ignore[attr-defined]
    modules['launch.actions'].OpaqueFunction = _Entity  # type: ignore[attr-defined]
    modules['launch.substitutions'].LaunchConfiguration = _LaunchConfiguration  # type: ignore[attr-defined]
    modules['launch_ros.actions'].Node = _Entity  # type: ignore[attr-defined]
    modules['launch_ros.parameter_descriptions'].ParameterValue = _ParameterValue  # type: ignore[attr-defined]
    for name, module in modules.items():
        monkeypatch.setitem(sys.modules, name, module)


def _launched(name: str, values: dict[str, str], monkeypatch: pytest.MonkeyPatch) -> list[tuple[str, list[Any]]]:
    """(executable, parameters as the node receives them) of every node the launch file starts."""
    path = REPO / 'launch' / f'{name}.launch.py'
    if _ros_launch_importable():
        from launch.actions import DeclareLaunchArgument, OpaqueFunction
        from launch_ros.utilities import evaluate_parameters, normalize_parameters

        from closed_chain_sim.runtime.graph.launch_support import entries_from_launch, ros_parameters
        from launch import LaunchContext

        description = runpy.run_path(str(path))['generate_launch_description']()
        context = LaunchContext()
        context.launch_configurations.update(values)
        for entity in description.entities:
            if isinstance(entity, DeclareLaunchArgument):
                entity.visit(context)  # fills the defaults of the arguments not given
        opaque = next(e for e in description.entities if isinstance(e, OpaqueFunction))
        executables = [n.node_executable for n in opaque.visit(context)]
        entries = entries_from_launch(name, dict(context.launch_configurations), REPO)  # what the nodes got
        assert [e.executable for e in entries] == executables
        return [(e.executable, list(evaluate_parameters(context, normalize_parameters(ros_parameters(e)))))
                for e in entries]
    _stand_in_modules(monkeypatch)
    description = runpy.run_path(str(path))['generate_launch_description']()
    entities = description.args[0]
    declared = {e.args[0]: e.kwargs['default_value'] for e in entities if 'default_value' in e.kwargs}
    context = types.SimpleNamespace(launch_configurations={**declared, **values})
    opaque = next(e for e in entities if 'function' in e.kwargs)
    nodes = opaque.kwargs['function'](context)
    assert all(n.kwargs['package'] == 'closed_chain_sim' and n.kwargs['name'] == n.kwargs['executable']
               for n in nodes)
    return [(n.kwargs['executable'], n.kwargs['parameters']) for n in nodes]


@pytest.mark.parametrize('name', ['diamond', 'octopod'])
def test_launch_file_parses_and_defines_the_description(name: str) -> None:
    tree = ast.parse((REPO / 'launch' / f'{name}.launch.py').read_text())
    assert 'generate_launch_description' in {n.name for n in tree.body if isinstance(n, ast.FunctionDef)}


@pytest.mark.parametrize('name', ['diamond', 'octopod'])
def test_launch_arguments_are_the_runner_options(name: str) -> None:
    entry = robot(name)
    args = launch_arguments(entry)
    spec_fields = [f.name for f in fields_of(entry.spec) if f.section != 'execution']  # the launch system executes
    assert [a[0] for a in args] == spec_fields + [a[0] for a in COMMON_ARGUMENTS]
    wanted = {'diamond': {'trajectory_set', 'direction', 'controller', 'duration'},
              'octopod': {'duration', 'surface', 'curve', 'mode'}}[name] | {'use_sim_time', 'params_file'}
    assert wanted <= {a[0] for a in args}
    assert all(text for _, _, text in args)  # every argument has a description


def _dicts(parameters: list[Any]) -> tuple[list[str], dict[str, Any]]:
    """(parameter files, the dicts merged in order), typed values unwrapped, tuples as lists."""
    files = [str(p) for p in parameters if not isinstance(p, dict)]
    merged: dict[str, Any] = {}
    for p in parameters:
        if isinstance(p, dict):
            merged.update({k: getattr(v, 'value', v) for k, v in p.items()})
    return files, {k: list(v) if isinstance(v, tuple) else v for k, v in merged.items()}


@pytest.mark.parametrize('name', ['diamond', 'octopod'])
def test_launched_nodes_and_parameters_are_the_runner_graph(name: str, monkeypatch: pytest.MonkeyPatch) -> None:
    values, argv = CASES[name]
    graph: GraphSpec = robot(name).graph(argv)
    launched = _launched(name, values, monkeypatch)
    assert [exe for exe, _ in launched] == [s.name for s in graph.nodes] + [
        'bag_recorder', 'sim_clock']
    params_file = REPO / 'config' / f'{name}_params.yaml'
    for (_, parameters), spec in zip(launched, graph.nodes, strict=False):
        files, merged = _dicts(parameters)
        assert files == [str(params_file)]
        assert merged == {**spec.parameters, 'use_sim_time': True}
    _, recorder = _dicts(launched[-2][1])
    assert recorder['output'] == f'output/{name}/{graph.run_name}'
    assert recorder['topics'] == [*graph.record_topics, '/diagnostics']
    assert robot(name).spec_of(argv).run_name() == graph.run_name
    spec = yaml.safe_load(recorder['run_spec'])  # the recorder writes it beside the bag
    assert spec['robot'] == name and spec['run_name'] == graph.run_name
    _, clock = _dicts(launched[-1][1])
    assert clock == {'rate_hz': graph.rate_hz, 'duration': graph.duration, 'lockstep': True,
                     'lockstep_topics': list(graph.lockstep_topics), 'wait_for_subscribers': len(graph.nodes) + 1}


def test_string_parameters_stay_strings_in_launch(monkeypatch: pytest.MonkeyPatch) -> None:
    """launch_ros reads a plain string as YAML: a surface '1 - z + 0*x' stays text, an empty
    robot_description stays '' (typed ParameterValue)."""
    launched = _launched('octopod', {'surface': '1 - z + 0*x', 'robot_description': ''}, monkeypatch)
    assert _dicts(launched[0][1])[1]['surface'] == '1 - z + 0*x'


def test_use_sim_time_and_record_arguments(monkeypatch: pytest.MonkeyPatch) -> None:
    launched = _launched('diamond', {'use_sim_time': 'false', 'record': 'false'}, monkeypatch)
    assert [exe for exe, _ in launched][-1] == 'sim_clock' and 'bag_recorder' not in [e for e, _ in launched]
    assert all(_dicts(p)[1]['use_sim_time'] is False for _, p in launched[:-1])
    assert _dicts(launched[-1][1])[1]['wait_for_subscribers'] == 5  # the 5 diamond nodes


# ---------------------------------------------------------------------- config files
@pytest.mark.parametrize('name', ['diamond', 'octopod'])
def test_config_file_is_current(name: str) -> None:
    path = REPO / 'config' / robot(name).params_file
    assert path.read_text() == parameters_file_text(robot(name)), (
        f'{path} is stale: python -m closed_chain_sim.runtime.graph.config_files config')


@pytest.mark.parametrize('name', ['diamond', 'octopod'])
def test_config_file_loads_into_every_node(name: str, ros_context: Any) -> None:
    """Each node of the robot reads the file through rcl (``--params-file``) and holds its defaults."""
    path = REPO / 'config' / robot(name).params_file
    for spec in robot(name).graph().nodes:
        cls = spec.node_class()
        node = cls(context=ros_context, start_parameter_services=False,
                   cli_args=['--ros-args', '--params-file', str(path)])
        try:
            want = {k: list(v) if isinstance(v, tuple) else v for k, v in cls.defaults().items()}
            assert {s.name: node.get_parameter(s.name).value for s in cls.all_params()} == want
        finally:
            node.destroy_node()


def test_an_edited_config_file_reaches_the_node_with_integers_as_floats(tmp_path: Path, ros_context: Any) -> None:
    text = (REPO / 'config' / 'octopod_params.yaml').read_text()
    edited = tmp_path / 'walk.yaml'
    edited.write_text(text.replace('    duration: 40.0\n', '    duration: 10\n').replace(
        '    gamma_f: 3.0\n', '    gamma_f: 1\n'))
    from octopod_ros.nodes.trajectory_node import OctopodTrajectoryNode

    node = OctopodTrajectoryNode(context=ros_context, start_parameter_services=False,
                                 cli_args=['--ros-args', '--params-file', str(edited)])
    try:
        assert (node.get_parameter('duration').value, node.get_parameter('gamma_f').value) == (10.0, 1.0)
        assert node.core.n == 1001
    finally:
        node.destroy_node()
