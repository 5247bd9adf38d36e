"""The robots the suite can run: an entry-point group that robot packages fill.

``closed_chain_sim`` names no robot. A robot package registers a :class:`Robot` (its command-line
options, its graph, its demo) under the entry-point group :data:`GROUP` in its packaging
metadata, as this repository's ``setup.py`` does for ``diamond`` and ``octopod``::

    entry_points={'closed_chain_sim.robots': ['diamond = diamond_ros.robot:ROBOT']}

The runner (``run_graph <robot>``), the demo and the launch files find robots here only.
Metadata exists once the package is installed (``colcon build``, ``pip install``); in a source
checkout ``scripts/setup.sh`` writes it beside the sources (``scripts/metadata.sh``:
``python setup.py egg_info`` creates ``closed_chain_sim.egg-info/``, found through ``PYTHONPATH``).
:func:`register` adds a robot at run time (tests, scripts).
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
from dataclasses import dataclass
from importlib.metadata import entry_points
from pathlib import Path
from typing import Any

from closed_chain_sim.core.errors import ClosedChainError, ParameterError

from .graph import GraphSpec

GROUP = 'closed_chain_sim.robots'


class RegistryError(ClosedChainError):
    """No robot is registered, or a registered robot cannot be loaded."""


def _no_arguments(parser: argparse.ArgumentParser) -> None:
    """A robot without demo options."""


@dataclass(frozen=True)
class Robot:
    """What a robot package registers.

    Attributes:
        name: the robot's command name (``run_graph <name>``), equal to its entry-point name.
        summary: one line for ``run_graph --help``.
        add_arguments: adds the robot's run options (help texts, defaults) to a parser.
        graph_from_args: the graph of one run from the parsed options.
        run_demo: ``run_demo(output_dir, args)`` runs the robot's demo graphs into ``output_dir``
            and returns their :class:`~closed_chain_sim.runtime.runner.RunResult` list.
        add_demo_arguments: adds the robot's demo options (prefixed ``--<name>-``) to the demo's parser.
        params_file: the ``ros__parameters`` file of the robot's nodes in ``config/``.
        urdf: the URDF text of the robot's default description (``urdf/<name>.urdf``,
            :mod:`closed_chain_sim.visuals.generate`); None if the robot has none.
    """

    name: str
    summary: str
    add_arguments: Callable[[argparse.ArgumentParser], None]
    graph_from_args: Callable[[argparse.Namespace], GraphSpec]
    run_demo: Callable[[Path, argparse.Namespace], list[Any]]
    add_demo_arguments: Callable[[argparse.ArgumentParser], None] = _no_arguments
    params_file: str = ''
    urdf: Callable[[], str] | None = None

    def parser(self, prog: str | None = None) -> argparse.ArgumentParser:
        """A parser of the robot's run options alone."""
        parser = argparse.ArgumentParser(prog=prog or f'run_graph {self.name}', description=self.summary)
        self.add_arguments(parser)
        return parser

    def options(self) -> list[argparse.Action]:
        """The robot's run options as argparse actions (``dest``, flags, ``nargs``, default, help)."""
        parser = _OptionRecorder(add_help=False)
        self.add_arguments(parser)
        return parser.options

    def graph(self, argv: list[str] | None = None) -> GraphSpec:
        """The graph of the run options ``argv`` (``[]``: the defaults)."""
        return self.graph_from_args(self.parser().parse_args(argv or []))


class _OptionRecorder(argparse.ArgumentParser):
    """A parser that keeps the actions its ``add_argument`` returns."""

    def __init__(self, **kwargs: Any) -> None:
        self.options: list[argparse.Action] = []
        super().__init__(**kwargs)

    def add_argument(self, *args: Any, **kwargs: Any) -> argparse.Action:
        action = super().add_argument(*args, **kwargs)
        self.options.append(action)
        return action


_registered: dict[str, Robot] = {}


def register(robot: Robot) -> None:
    """Add ``robot`` for this process (it wins over an entry point of the same name)."""
    _registered[robot.name] = robot


def unregister(name: str) -> None:
    """Remove a robot added by :func:`register` (no error if absent)."""
    _registered.pop(name, None)


def robots() -> dict[str, Robot]:
    """Every registered robot by name, sorted by name.

    Raises:
        RegistryError: none is registered (the package metadata is missing), or an entry point
            does not load to a :class:`Robot` of its own name.
    """
    found: dict[str, Robot] = {}
    for ep in entry_points(group=GROUP):
        if ep.name in found or ep.name in _registered:
            continue  # the first distribution on sys.path wins (e.g. a source tree before an install)
        try:
            robot = ep.load()
        except Exception as err:
            msg = f'robot {ep.name!r} (entry point {ep.value!r} in group {GROUP}) failed to load: {err}'
            raise RegistryError(msg) from err
        if not isinstance(robot, Robot) or robot.name != ep.name:
            msg = f'entry point {ep.name} = {ep.value} in group {GROUP}: expected a Robot named {ep.name!r}'
            raise RegistryError(msg)
        found[ep.name] = robot
    found.update(_registered)
    if not found:
        msg = (f'no robot is registered (entry-point group {GROUP}): install the package (colcon build, '
               f'pip install -e .) or, in a source checkout, run scripts/setup.sh (its step scripts/metadata.sh '
               f'writes closed_chain_sim.egg-info beside the sources)')
        raise RegistryError(msg)
    return dict(sorted(found.items()))


def robot(name: str) -> Robot:
    """The robot registered as ``name``.

    Raises:
        ParameterError: no such robot (the registered names listed).
    """
    known = robots()
    if name not in known:
        msg = f'unknown robot {name!r}; registered: {list(known)}'
        raise ParameterError(msg)
    return known[name]


def robot_command_parser(common: argparse.ArgumentParser, *, prog: str, description: str) -> argparse.ArgumentParser:
    """``prog <robot> [options]``: one sub-command per registered robot, each with the robot's
    options and the ``common`` ones (``prog <robot> --help`` lists them with help and defaults);
    the parsed namespace carries the :class:`Robot` as ``args.robot``."""
    parser = argparse.ArgumentParser(prog=prog, description=description,
                                     epilog=f'`{prog} <robot> --help` lists the options of that robot.')
    sub = parser.add_subparsers(title='robots', metavar='<robot>', required=True)
    for name, entry in robots().items():
        p = sub.add_parser(name, help=entry.summary, description=entry.summary, parents=[common])
        entry.add_arguments(p)
        p.set_defaults(robot=entry)
    return parser
