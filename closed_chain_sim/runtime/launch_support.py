"""Launch files built from the robot registry: ``ros2 launch closed_chain_sim <robot>.launch.py``.

The launch arguments of a robot are its ``run_graph <robot>`` options (same names as their
``dest``, same defaults and help texts), plus :data:`COMMON_ARGUMENTS`; the launched nodes are
the nodes of the robot's graph for those arguments (the same graph function the runner uses, so
launch files and runner cannot drift), each with the robot's ``config/<robot>_params.yaml``
first and the graph's values on top, plus the sim clock (lockstep on the graph's end topics) and
the bag recorder.

Only :func:`generate_launch_description` imports ROS ``launch``; the rest is plain Python, so the
node and parameter lists are testable where ``launch`` is not installed.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from .graph import GraphSpec
from .registry import Robot, robot

PACKAGE = 'closed_chain_sim'
#: (name, default, description) of the arguments every robot's launch file takes
COMMON_ARGUMENTS = (
    ('use_sim_time', 'true', 'Nodes follow /clock (the sim clock of this launch)'),
    ('params_file', '', "ros__parameters file of the robot's nodes (default: config/<robot>_params.yaml)"),
    ('record', 'true', 'Record every graph topic to a bag (bag_recorder)'),
    ('output_dir', '', 'Directory of the bag <output_dir>/<run-name> (default: output/<robot>)'),
    ('storage', 'mcap', 'Bag storage: mcap or sqlite3'),
)


@dataclass(frozen=True)
class LaunchEntry:
    """One node of a launch: executable of package ``closed_chain_sim`` and its parameters
    (YAML file paths and dicts, applied in order)."""

    executable: str
    parameters: tuple[Any, ...]


def launch_arguments(entry: Robot) -> list[tuple[str, str, str]]:
    """(name, default, description) of the robot's launch arguments: its run options, then
    :data:`COMMON_ARGUMENTS`. A list value is written as YAML (``'[line]'``); '' means "default"."""
    out = []
    for action in entry.options():
        default = action.default
        text = '' if default is None else (yaml.safe_dump(list(default), default_flow_style=True).strip()
                                           if isinstance(default, list) else str(default))
        out.append((action.dest, text, action.help or ''))
    return [*out, *COMMON_ARGUMENTS]


def graph_from_launch(entry: Robot, values: Mapping[str, str]) -> GraphSpec:
    """The graph of launch-argument values (strings; '' or absent = the option's default).

    Raises:
        SystemExit: a value the robot's option parser refuses (argparse prints why).
    """
    argv: list[str] = []
    for action in entry.options():
        text = values.get(action.dest, '')
        if text == '':
            continue
        if action.nargs in ('+', '*') or isinstance(action.nargs, int):
            items = yaml.safe_load(text)
            argv += [action.option_strings[0], *(str(v) for v in (items if isinstance(items, list) else [items]))]
        else:
            argv += [action.option_strings[0], text]
    return entry.graph(argv)


def _flag(text: str) -> bool:
    return text.strip().lower() in ('1', 'true', 'yes', 'on')


def launch_entries(graph: GraphSpec, *, params_file: str | Path | None, use_sim_time: bool = True,
                   record: bool = True, output_dir: str | Path = 'output', storage: str = 'mcap') -> list[LaunchEntry]:
    """The nodes that run ``graph`` under ``ros2 launch``: the graph's nodes (executable = node
    name, as ``setup.py`` names them), then the bag recorder (if ``record``) and the sim clock."""
    sim = {'use_sim_time': use_sim_time}
    files = (str(params_file),) if params_file else ()
    classes: list[Any] = [spec.node_class() for spec in graph.nodes]  # SimNode subclasses
    entries = [LaunchEntry(cls.NODE_NAME, (*files, dict(spec.parameters), sim))
               for cls, spec in zip(classes, graph.nodes, strict=True)]
    if record:
        entries.append(LaunchEntry('bag_recorder', ({
            'output': str(Path(output_dir) / graph.run_name), 'storage': storage,
            'topics': [*graph.record_topics, '/diagnostics']}, sim)))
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
    return launch_entries(graph_from_launch(entry, values), params_file=params_file,
                          use_sim_time=_flag(values.get('use_sim_time', 'true')),
                          record=_flag(values.get('record', 'true')),
                          output_dir=values.get('output_dir') or f'output/{robot_name}',
                          storage=values.get('storage') or 'mcap')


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

    from launch import LaunchDescription  # type: ignore[attr-defined]  # mypy sees the repo's launch/ folder

    arguments = launch_arguments(robot(robot_name))

    def nodes(context: Any) -> list[Any]:
        values = {name: LaunchConfiguration(name).perform(context) for name, _, _ in arguments}
        return [Node(package=PACKAGE, executable=e.executable, name=e.executable, output='screen',
                     parameters=ros_parameters(e)) for e in entries_from_launch(robot_name, values, share)]

    return LaunchDescription([
        *(DeclareLaunchArgument(name, default_value=default, description=text) for name, default, text in arguments),
        OpaqueFunction(function=nodes),
    ])
