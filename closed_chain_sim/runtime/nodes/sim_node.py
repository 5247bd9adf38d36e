"""Base class of the suite's robot nodes: declared parameters in, one typed core object out.

A node class names its declaration (:class:`~closed_chain_sim.spec.nodes.NodeDecl`, in the
robot's ``specs`` module: name and parameters, outside rclpy) and builds its core object from
the validated values in ``build_core``; the same declarations give the ROS parameter
descriptors, and the same validation refuses a runner's bad parameters before any process is
started (:meth:`SimNode.check_parameters`) with a message naming the parameter and the bound.
``SimNode[Core]`` types the core (``self.core``), so a node reads it without ``Any``. Every node
also reports an OK status on ``/diagnostics`` once per ``diagnostics_period`` of sim time while
it produces output.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, ClassVar, Generic, TypeVar

from closed_chain_sim.spec.nodes import COMMON_PARAMS, NodeDecl
from closed_chain_sim.spec.param import ParamSpec, ParamValue, ParamValues, validate_values

from .diagnostics import DiagnosticsReporter
from .ros_params import declare_parameters
from .ticked_node import TickedNode

__all__ = ['COMMON_PARAMS', 'SimNode']

CoreT = TypeVar('CoreT')


class SimNode(TickedNode, Generic[CoreT]):
    """A ticked node with declared parameters, a typed core and a diagnostics reporter."""

    DECL: ClassVar[NodeDecl]
    NODE_NAME: ClassVar[str] = ''

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        if 'DECL' in vars(cls):
            cls.NODE_NAME = cls.DECL.name

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(self.NODE_NAME, **kwargs)
        values = declare_parameters(self, self.all_params())
        self.values: ParamValues = values  # the validated parameters, read by declaration
        self.diagnostics = DiagnosticsReporter(self, ok_period=values[COMMON_PARAMS[0]])
        self.core: CoreT = self.build_core(values)

    @classmethod
    def all_params(cls) -> tuple[ParamSpec[ParamValue], ...]:
        """The node's own parameters, then :data:`COMMON_PARAMS`."""
        return cls.DECL.all_params()

    @classmethod
    def defaults(cls) -> dict[str, ParamValue]:
        """Parameter defaults by name."""
        return cls.DECL.defaults()

    @classmethod
    def build_core(cls, values: ParamValues) -> CoreT:
        """Build the node's core object from validated parameter values (override); checks that
        involve several parameters or the robot's own tables belong here."""
        raise NotImplementedError

    @classmethod
    def check_parameters(cls, overrides: Mapping[str, object]) -> CoreT:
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
