"""Declare a node parameter and check its value, with one clear message naming it when it is bad.

ROS types a parameter by its value, so ``rate:=2`` arrives as an integer where ``2.0`` is meant
(rclpy refuses it with a traceback if the parameter was declared as a float).  Numbers are declared
with dynamic typing here and accepted as int or float.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

from rcl_interfaces.msg import ParameterDescriptor

from closed_chain_sim.core.errors import ParameterError


def declare_number(node: Any, name: str, default: float, description: str, *, low: float | None = None,
                   low_open: bool = False, integer: bool = False) -> Any:
    """Declare ``name`` (int or float accepted) and return it as a float (or an int if ``integer``).

    Raises:
        ParameterError: not a finite number, not whole for ``integer``, or below ``low``
            (``low_open``: at ``low`` too).
    """
    value = node.declare_parameter(name, default, ParameterDescriptor(
        description=description, dynamic_typing=True)).value
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        msg = f'parameter {name} = {value!r}: expected a finite number'
        raise ParameterError(msg)
    if integer and value != int(value):
        msg = f'parameter {name} = {value!r}: expected a whole number'
        raise ParameterError(msg)
    if low is not None and (value < low or (low_open and value == low)):
        msg = f'parameter {name} = {value!r}: must be {">" if low_open else ">="} {low:g}'
        raise ParameterError(msg)
    return int(value) if integer else float(value)


def declare_choice(node: Any, name: str, default: str, choices: Sequence[str], description: str) -> str:
    """Declare the string ``name`` and return it.

    Raises:
        ParameterError: not one of ``choices`` (they are listed).
    """
    value = node.declare_parameter(name, default, ParameterDescriptor(
        description=f'{description}: one of {", ".join(choices)}', dynamic_typing=True)).value
    if value not in choices:
        msg = f'parameter {name} = {value!r}: expected one of {list(choices)}'
        raise ParameterError(msg)
    return str(value)
