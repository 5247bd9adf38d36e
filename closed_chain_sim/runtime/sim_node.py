"""Base class of the suite's robot nodes: declared parameters in, one core object out.

A node class lists its parameters once (:class:`ParamSpec`) and builds its core object from their
values in ``build_core``; the same function validates a runner's parameters before any process is
started (:meth:`SimNode.check_parameters`), so bad input is refused at start with a message naming
the parameter and the bound.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

from rcl_interfaces.msg import ParameterDescriptor

from .diagnostics import DiagnosticsReporter
from .ticked_node import TickedNode


@dataclass(frozen=True)
class ParamSpec:
    """One ROS parameter: name, typed default (floats as ``1.0``), description."""

    name: str
    default: Any
    description: str


class SimNode(TickedNode):
    """A ticked node with declared parameters and a diagnostics reporter."""

    NODE_NAME: ClassVar[str] = ''
    PARAMS: ClassVar[tuple[ParamSpec, ...]] = ()

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(self.NODE_NAME, **kwargs)
        values = {
            spec.name: self.declare_parameter(
                spec.name, spec.default, ParameterDescriptor(description=spec.description, read_only=True),
            ).value
            for spec in self.PARAMS
        }
        self.diagnostics = DiagnosticsReporter(self)
        self.core = self.build_core(values)

    @classmethod
    def defaults(cls) -> dict[str, Any]:
        """Parameter defaults by name."""
        return {spec.name: spec.default for spec in cls.PARAMS}

    @classmethod
    def build_core(cls, values: dict[str, Any]) -> Any:
        """Validate the parameter values and build the node's core object (override)."""
        return values

    @classmethod
    def check_parameters(cls, overrides: dict[str, Any]) -> Any:
        """Validate ``overrides`` on top of the defaults without creating a node.

        Raises:
            ParameterError: unknown parameter name (valid names listed) or a bad value.
        """
        from closed_chain_sim.core.errors import ParameterError

        unknown = set(overrides) - set(cls.defaults()) - {'use_sim_time'}
        if unknown:
            msg = f'{cls.NODE_NAME}: unknown parameter(s) {sorted(unknown)}; valid: {sorted(cls.defaults())}'
            raise ParameterError(msg)
        return cls.build_core({**cls.defaults(), **overrides})
