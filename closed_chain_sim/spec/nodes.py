"""A node declared outside rclpy: its ROS name, its class (``'package.module:Class'``) and its
parameters, in the spirit of ROS 2's generate_parameter_library.

Each robot package lists its nodes in ``<robot>/specs.py``; the node modules take their name and
parameters from there, and the robot's graph, run spec, launch files, ``config/*.yaml`` and the
nodes' ``--help`` read the same declarations without importing a node module (or rclpy).
"""

from __future__ import annotations

from dataclasses import dataclass

from .param import ParamSpec, ParamValue

__all__ = ['COMMON_PARAMS', 'MAX_BATCH', 'NodeDecl', 'help_lines']

#: parameters every robot node declares besides its own
COMMON_PARAMS: tuple[ParamSpec[float], ...] = (
    ParamSpec('diagnostics_period', 1.0, 'Sim-time period of the OK status on /diagnostics (0: errors only)',
              unit='s', ge=0.0),
)
#: the parameter of every batching node: 1 solves each tick alone (same results, more CPU)
MAX_BATCH = ParamSpec('max_batch', 64, 'Most complete ticks solved in one batch call (1: one call a '
                                       'tick; the results are the same bits either way)', ge=1)


@dataclass(frozen=True)
class NodeDecl:
    """One node of a robot, as the graph and the tools see it.

    Attributes:
        name: the ROS node name (also the executable's name in ``setup.py``).
        factory: ``'package.module:Class'`` of the node class; the module has ``main()``.
        params: the node's own parameters (:data:`COMMON_PARAMS` are added by :meth:`all_params`).
        summary: one line saying what the node does (``--help``).
        common: the parameters declared besides its own (the robot nodes':
            :data:`COMMON_PARAMS`; none for the runner's clock, recorder and player).
    """

    name: str
    factory: str
    params: tuple[ParamSpec[ParamValue], ...]
    summary: str = ''
    common: tuple[ParamSpec[ParamValue], ...] = COMMON_PARAMS

    @property
    def module(self) -> str:
        """The node's module, e.g. ``'diamond_ros.nodes.ik_node'``."""
        return self.factory.split(':')[0]

    def all_params(self) -> tuple[ParamSpec[ParamValue], ...]:
        """The node's own parameters, then the common ones."""
        return (*self.params, *self.common)

    def param_names(self) -> frozenset[str]:
        """The names of every parameter the node declares."""
        return frozenset(s.name for s in self.all_params())

    def defaults(self) -> dict[str, ParamValue]:
        """Parameter defaults by name."""
        return {s.name: s.default for s in self.all_params()}


def help_lines(decl: NodeDecl) -> list[str]:
    """A node's ``--help``: usage, summary, then each parameter with its help text and default."""
    lines = [f'usage: ros2 run closed_chain_sim {decl.name} [--ros-args -p NAME:=VALUE ... '
             f'--params-file FILE]', '']
    if decl.summary:
        lines += [decl.summary, '']
    lines.append('parameters (name: help [unit]; bounds (default: value)):')
    for spec in decl.all_params():
        lines.append(f'  {spec.name}: {spec.help_text()} (default: {spec.default_text() or "empty"})')
    return lines
