"""Launch files built from the robot registry: ``ros2 launch closed_chain_sim <robot>.launch.py``.

The launch arguments of a robot are the fields of its run spec (same names as the ``run_graph
<robot>`` options' ``dest``, same defaults and help texts; the execution section excepted: the
launch system runs the nodes), plus :data:`COMMON_ARGUMENTS`; the launched nodes are the nodes of
the robot's graph of that spec (the same graph function the runner uses, so launch files and
runner cannot drift), each with the robot's ``config/<robot>_params.yaml`` first and the graph's
values on top, plus the sim clock (lockstep on the graph's end topics) and the bag recorder, which
writes the run spec beside the bag.

Only :func:`generate_launch_description` imports ROS ``launch``; the rest is plain Python, so the
node and parameter lists are testable where ``launch`` is not installed.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from closed_chain_sim.core.errors import ParameterError
from closed_chain_sim.spec.fields import SpecField
from closed_chain_sim.spec.files import spec_text
from closed_chain_sim.spec.param import ParamValue
from closed_chain_sim.spec.run import RunSpec, fields_of, with_values

from .config_files import yaml_value
from .graph import GraphSpec
from .registry import Robot, robot

__all__ = ['COMMON_ARGUMENTS', 'LaunchEntry', 'entries_from_launch', 'generate_launch_description',
           'launch_arguments', 'launch_entries', 'ros_parameters', 'spec_from_launch']

PACKAGE = 'closed_chain_sim'
#: (name, default, description) of the arguments every robot's launch file takes besides its spec's
COMMON_ARGUMENTS = (
    ('use_sim_time', 'true', 'Nodes follow /clock (the sim clock of this launch)'),
    ('params_file', '', "ros__parameters file of the robot's nodes (default: config/<robot>_params.yaml)"),
    ('record', 'true', 'Record every graph topic to a bag (bag_recorder)'),
)


@dataclass(frozen=True)
class LaunchEntry:
    """One node of a launch: executable of package ``closed_chain_sim`` and its parameters
    (YAML file paths and dicts, applied in order)."""

    executable: str
    parameters: tuple[str | dict[str, Any], ...]


def _launch_fields(cls: type[RunSpec]) -> list[SpecField]:
    return [f for f in fields_of(cls) if f.section != 'execution']


def _text(value: ParamValue | None) -> str:
    """A field's value as a launch argument's text: '' for "derived", a string as it is, anything
    else as YAML that reads back with its type (``1.0e-10``, ``[0.0, 0.0]``, ``true``)."""
    if value is None:
        return ''
    return value if isinstance(value, str) else yaml_value(value)


def launch_arguments(entry: Robot[Any]) -> list[tuple[str, str, str]]:
    """(name, default, description) of the robot's launch arguments: its spec's fields, then
    :data:`COMMON_ARGUMENTS`. A list value is written as YAML (``'[line]'``); '' means "default"."""
    out = [(f.name, _text(f.default), f.info.spec.help_text() + (f'; default: {f.info.note}' if f.info.note else ''))
           for f in _launch_fields(entry.spec)]
    return [*out, *COMMON_ARGUMENTS]


def spec_from_launch(entry: Robot[Any], values: Mapping[str, str]) -> RunSpec:
    """The run spec of launch-argument values (strings; '' or absent = the field's default): text
    fields as they are, numbers, flags and lists read as YAML (``curve:="[gamma, 0.1*gamma, 0]"``).

    Raises:
        ParameterError: a value the field refuses (the option named).
    """
    given: dict[str, object] = {}
    for f in _launch_fields(entry.spec):
        text = values.get(f.name, '')
        if text == '':
            continue
        if f.info.spec.kind == 'str':
            given[f.name] = text
            continue
        try:
            value = yaml.safe_load(text)
        except yaml.YAMLError as err:
            msg = f'launch argument {f.name}:={text!r}: not YAML: {err}'
            raise ParameterError(msg) from err
        kind = f.info.spec.kind
        if kind in ('float', 'int') and isinstance(value, str):  # YAML 1.1 reads 1e-10 as text
            value = _number(value)
        if kind in ('float_list', 'str_list') and not isinstance(value, list):
            value = [value]
        if kind == 'str_list':
            value = [str(v) for v in value]
        given[f.name] = value
    spec: RunSpec = with_values(entry.spec(), given)
    return spec


def _number(text: str) -> object:
    try:
        return float(text)
    except ValueError:
        return text  # the field's validation names it


def _flag(text: str) -> bool:
    return text.strip().lower() in ('1', 'true', 'yes', 'on')


def launch_entries(graph: GraphSpec, *, params_file: str | Path | None, use_sim_time: bool = True,
                   record: bool = True, output_dir: str | Path = 'output', storage: str = 'mcap',
                   spec: str = '') -> list[LaunchEntry]:
    """The nodes that run ``graph`` under ``ros2 launch``: the graph's nodes (executable = node
    name, as ``setup.py`` names them), then the bag recorder (if ``record``, writing the run spec
    text ``spec`` beside the bag) and the sim clock."""
    sim = {'use_sim_time': use_sim_time}
    files = (str(params_file),) if params_file else ()
    entries = [LaunchEntry(node.name, (*files, dict(node.parameters), sim)) for node in graph.nodes]
    if record:
        entries.append(LaunchEntry('bag_recorder', ({
            'output': str(Path(output_dir) / graph.run_name), 'storage': storage,
            'topics': [*graph.record_topics, '/diagnostics'], 'run_spec': spec}, sim)))
    entries.append(LaunchEntry('sim_clock', ({
        'rate_hz': float(graph.rate_hz), 'duration': float(graph.duration), 'lockstep': True,
        'lockstep_topics': list(graph.lockstep_topics),
        'wait_for_subscribers': len(graph.nodes) + (1 if record else 0)},)))
    return entries


def entries_from_launch(robot_name: str, values: Mapping[str, str], share: Path) -> list[LaunchEntry]:
    """:func:`launch_entries` of launch-argument values; ``share`` is the package's share folder
    (or the source tree), where ``config/`` holds the robot's parameter file."""
    entry = robot(robot_name)
    params_file = values.get('params_file') or (share / 'config' / entry.params_file if entry.params_file else None)
    spec = spec_from_launch(entry, values)
    return launch_entries(entry.graph_of(spec), params_file=params_file,
                          use_sim_time=_flag(values.get('use_sim_time', 'true')),
                          record=_flag(values.get('record', 'true')), output_dir=spec.bag_path().parent,
                          storage=spec.output.storage, spec=spec_text(spec))


def ros_parameters(entry: LaunchEntry) -> list[Any]:
    """``entry.parameters`` for a ``launch_ros`` Node: string values (and string lists) wrapped in
    a typed ``ParameterValue``, because launch_ros reads a plain string value as YAML (a surface
    ``'1'`` would become an integer, ``'yes'`` a bool, ``''`` nothing)."""
    from launch_ros.parameter_descriptions import ParameterValue

    def typed(value: Any) -> Any:
        if isinstance(value, str):
            return ParameterValue(value, value_type=str)
        if isinstance(value, list) and value and all(isinstance(v, str) for v in value):
            return ParameterValue(value, value_type=list[str])
        return value

    return [{k: typed(v) for k, v in p.items()} if isinstance(p, dict) else p for p in entry.parameters]


def generate_launch_description(robot_name: str, share: Path) -> Any:
    """The ``LaunchDescription`` of a robot's launch file (``launch/<robot>.launch.py``)."""
    from launch.actions import DeclareLaunchArgument, OpaqueFunction
    from launch.substitutions import LaunchConfiguration
    from launch_ros.actions import Node

    from launch import LaunchDescription  # type: ignore[attr-defined]

    arguments = launch_arguments(robot(robot_name))

    def nodes(context: Any) -> list[Any]:
        values = {name: LaunchConfiguration(name).perform(context) for name, _, _ in arguments}
        return [Node(package=PACKAGE, executable=e.executable, name=e.executable, output='screen',
                     parameters=ros_parameters(e)) for e in entries_from_launch(robot_name, values, share)]

    return LaunchDescription([
        *(DeclareLaunchArgument(name, default_value=default, description=text) for name, default, text in arguments),
        OpaqueFunction(function=nodes),
    ])
