"""Node parameters on an rclpy node: the ROS descriptor of a :class:`ParamSpec` and the
declaration that validates overrides against it.

The declarations themselves are plain Python (:mod:`closed_chain_sim.spec.param`, each robot's
``specs`` module); only this module turns them into ``rcl_interfaces`` descriptors.
"""

from __future__ import annotations

import math
from collections.abc import Iterable

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor, ParameterType
from rclpy.node import Node

from closed_chain_sim.spec.param import ParamSpec, ParamValue, ParamValues, validate_values

from ..graph.graph import ros_value

__all__ = ['declare_parameters', 'descriptor']

_INT64_MAX = 2**63 - 1
_TYPES = {'float': ParameterType.PARAMETER_DOUBLE, 'int': ParameterType.PARAMETER_INTEGER,
          'str': ParameterType.PARAMETER_STRING, 'bool': ParameterType.PARAMETER_BOOL,
          'float_list': ParameterType.PARAMETER_DOUBLE_ARRAY, 'str_list': ParameterType.PARAMETER_STRING_ARRAY}


def descriptor(spec: ParamSpec[ParamValue]) -> ParameterDescriptor:
    """The ``rcl_interfaces/ParameterDescriptor`` of ``spec`` (read-only: a node reads its
    parameters once): description with the unit, type, ``floating_point_range`` /
    ``integer_range`` (inclusive: an exclusive bound is enforced by the validation),
    ``additional_constraints``."""
    unit = f' [{spec.unit}]' if spec.unit else ''
    desc = ParameterDescriptor(name=spec.name, type=_TYPES[spec.kind], description=f'{spec.description}{unit}',
                               additional_constraints=spec.bound_text(), read_only=True)
    low = spec.ge if spec.ge is not None else spec.gt
    high = spec.le if spec.le is not None else spec.lt
    if (low is not None or high is not None) and spec.kind == 'float':
        desc.floating_point_range = [FloatingPointRange(
            from_value=float(-math.inf if low is None else low),
            to_value=float(math.inf if high is None else high), step=0.0)]
    elif (low is not None or high is not None) and spec.kind == 'int':
        lo = spec.ge if spec.ge is not None else (-_INT64_MAX if spec.gt is None else math.floor(spec.gt) + 1)
        hi = spec.le if spec.le is not None else (_INT64_MAX if spec.lt is None else math.ceil(spec.lt) - 1)
        desc.integer_range = [IntegerRange(from_value=int(lo), to_value=int(hi), step=1)]
    return desc


def declare_parameters(node: Node, specs: Iterable[ParamSpec[ParamValue]]) -> ParamValues:
    """Declare ``specs`` on ``node`` and return their validated values.

    Each parameter is first declared with dynamic typing, so an override of another type (an
    INTEGER ``10`` for a DOUBLE parameter, a string for a number) reaches
    :meth:`ParamSpec.validate` instead of raising rclpy's ``InvalidParameterTypeException``; then
    it is declared again, typed and read-only with its full descriptor, holding the converted value.

    Raises:
        ParameterError: a bad value, naming the parameter and the bound.
    """
    specs = tuple(specs)
    raw = {s.name: node.declare_parameter(s.name, ros_value(s.default),
                                          ParameterDescriptor(dynamic_typing=True)).value for s in specs}
    values = validate_values(specs, raw)  # ros2 run names the node in its error line
    for spec in specs:
        node.undeclare_parameter(spec.name)
        node.declare_parameter(spec.name, ros_value(values[spec]), descriptor(spec), ignore_override=True)
    return values
