"""Base class of the suite's robot nodes: declared parameters in, one core object out.

A node class lists its parameters once (:class:`~closed_chain_sim.runtime.params.ParamSpec`:
type, default, bounds, choices, unit) and builds its core object from their validated values in
``build_core``; the same specs give the ROS parameter descriptors, and the same validation
refuses a runner's bad parameters before any process is started (:meth:`SimNode.check_parameters`)
with a message naming the parameter and the bound. Every node also reports an OK status on
``/diagnostics`` once per ``diagnostics_period`` of sim time while it produces output.
"""

from __future__ import annotations

from typing import Any, ClassVar

from .diagnostics import DiagnosticsReporter
from .params import ParamSpec, declare_parameters, validate_values
from .ticked_node import TickedNode

__all__ = ['COMMON_PARAMS', 'ParamSpec', 'SimNode']

#: parameters every robot node declares besides its own
COMMON_PARAMS = (
    ParamSpec('diagnostics_period', 1.0, 'Sim-time period of the OK status on /diagnostics (0: errors only)',
              unit='s', ge=0.0),
)


class SimNode(TickedNode):
    """A ticked node with declared parameters and a diagnostics reporter."""

    NODE_NAME: ClassVar[str] = ''
    PARAMS: ClassVar[tuple[ParamSpec, ...]] = ()

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(self.NODE_NAME, **kwargs)
        values = declare_parameters(self, self.all_params())
        self.diagnostics = DiagnosticsReporter(self, ok_period=values['diagnostics_period'])
        self.core = self.build_core(values)

    @classmethod
    def all_params(cls) -> tuple[ParamSpec, ...]:
        """The node's own parameters, then :data:`COMMON_PARAMS`."""
        return (*cls.PARAMS, *COMMON_PARAMS)

    @classmethod
    def defaults(cls) -> dict[str, Any]:
        """Parameter defaults by name."""
        return {spec.name: spec.default for spec in cls.all_params()}

    @classmethod
    def build_core(cls, values: dict[str, Any]) -> Any:
        """Build the node's core object from validated parameter values (override); checks that
        involve several parameters or the robot's own tables belong here."""
        return values

    @classmethod
    def check_parameters(cls, overrides: dict[str, Any]) -> Any:
        """Validate ``overrides`` on top of the defaults and build the core, without a node.

        Raises:
            ParameterError: unknown parameter name (valid names listed) or a bad value.
        """
        return cls.build_core(validate_values(cls.all_params(), overrides, who=cls.NODE_NAME))

    def publish(self, publisher: Any, msg: Any) -> None:
        """Publish and count; a stamped output also drives the periodic OK status."""
        super().publish(publisher, msg)
        header = getattr(msg, 'header', None)
        if header is not None:
            self.diagnostics.output(header.stamp)
