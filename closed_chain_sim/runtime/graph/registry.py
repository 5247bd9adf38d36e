"""The robots the suite can run: an entry-point group that robot packages fill.

``closed_chain_sim`` names no robot. A robot package registers a :class:`Robot` (its run spec,
its graph, its demo) under the entry-point group :data:`GROUP` in its packaging metadata, as this
repository's ``setup.py`` does for ``diamond`` and ``octopod``::

    entry_points={'closed_chain_sim.robots': ['diamond = diamond_ros.robot:ROBOT']}

The runner (``run_graph <robot>``), the demo and the launch files find robots here only.
Metadata exists once the package is installed (``colcon build``, ``pip install``); in a source
checkout ``scripts/setup.sh`` writes it beside the sources (``scripts/metadata.sh``:
``python setup.py egg_info`` creates ``closed_chain_sim.egg-info/``, found through ``PYTHONPATH``).
:func:`register` adds a robot at run time (tests, scripts).
"""

from __future__ import annotations

import argparse
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from importlib.metadata import entry_points
from pathlib import Path
from typing import TYPE_CHECKING, Any, Generic, TypeVar

from closed_chain_sim.core.errors import ClosedChainError, ParameterError
from closed_chain_sim.spec.cli import add_spec_arguments, spec_from_args
from closed_chain_sim.spec.nodes import NodeDecl
from closed_chain_sim.spec.run import RunSpec

from .graph import GraphSpec

if TYPE_CHECKING:
    from closed_chain_sim.sweep.figures import SweepSupport

    from ..runner.graph_run import RunResult

__all__ = ['GROUP', 'RegistryError', 'Robot', 'register', 'robot', 'robots', 'unregister']

GROUP = 'closed_chain_sim.robots'
S = TypeVar('S', bound=RunSpec)


class RegistryError(ClosedChainError):
    """No robot is registered, or a registered robot cannot be loaded."""


def _no_arguments(parser: argparse.ArgumentParser) -> None:
    """A robot without demo options."""


@dataclass(frozen=True)
class Robot(Generic[S]):
    """What a robot package registers.

    Attributes:
        name: the robot's command name (``run_graph <name>``), equal to its entry-point name and
            to ``spec.ROBOT``.
        summary: one line for ``run_graph --help``.
        spec: the robot's run spec class: its options, run names and bag specs.
        graph_of: the graph of one run spec.
        nodes: the robot's node declarations (``config/<robot>_params.yaml``, ``--help``).
        run_demo: ``run_demo(output_dir, args)`` runs the robot's demo graphs into ``output_dir``
            and returns their :class:`~closed_chain_sim.runtime.runner.RunResult` list.
        add_demo_arguments: adds the robot's demo options (prefixed ``--<name>-``) to the demo's parser.
        params_file: the ``ros__parameters`` file of the robot's nodes in ``config/``.
        urdf: the URDF text of the robot's default description (``urdf/<name>.urdf``,
            :mod:`closed_chain_sim.visuals.generate`); None if the robot has none.
        sweep: the robot's figures of merit, its library path and the figures of a bag
            (:mod:`closed_chain_sim.sweep`); None if the robot cannot be swept.
    """

    name: str
    summary: str
    spec: type[S]
    graph_of: Callable[[S], GraphSpec]
    nodes: tuple[NodeDecl, ...]
    run_demo: Callable[[Path, argparse.Namespace], list[RunResult]]
    add_demo_arguments: Callable[[argparse.ArgumentParser], None] = _no_arguments
    params_file: str = ''
    urdf: Callable[[], str] | None = None
    sweep: SweepSupport[S] | None = None

    def parser(self, prog: str | None = None, base: S | None = None) -> argparse.ArgumentParser:
        """A parser of the robot's run options alone (defaults shown: ``base``'s)."""
        parser = argparse.ArgumentParser(prog=prog or f'run_graph {self.name}', description=self.summary)
        add_spec_arguments(parser, self.spec, base)
        return parser

    def spec_of(self, argv: Sequence[str] = (), base: S | None = None) -> S:
        """The run spec of the options ``argv`` on top of ``base`` (default: every field's default).

        Raises:
            ParameterError: a bad value or combination (the option named).
            SystemExit: an option argparse refuses (it prints why).
        """
        return spec_from_args(self.spec, self.parser(base=base).parse_args(list(argv)), base)

    def graph(self, argv: Sequence[str] = ()) -> GraphSpec:
        """The graph of the run options ``argv`` (``[]``: the defaults)."""
        return self.graph_of(self.spec_of(argv))


_registered: dict[str, Robot[Any]] = {}


def register(robot: Robot[Any]) -> None:
    """Add ``robot`` for this process (it wins over an entry point of the same name)."""
    _registered[robot.name] = robot


def unregister(name: str) -> None:
    """Remove a robot added by :func:`register` (no error if absent)."""
    _registered.pop(name, None)


def robots() -> dict[str, Robot[Any]]:
    """Every registered robot by name, sorted by name.

    Raises:
        RegistryError: none is registered (the package metadata is missing), or an entry point
            does not load to a :class:`Robot` of its own name.
    """
    found: dict[str, Robot[Any]] = {}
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


def robot(name: str) -> Robot[Any]:
    """The robot registered as ``name``.

    Raises:
        ParameterError: no such robot (the registered names listed).
    """
    known = robots()
    if name not in known:
        msg = f'unknown robot {name!r}; registered: {list(known)}'
        raise ParameterError(msg)
    return known[name]
