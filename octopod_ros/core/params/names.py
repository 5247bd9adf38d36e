"""Joint names, angle indices and the leg topology of the octopod (the naming interface).

Silva Rico 2009, §2.2 (the IK order of the angles), §3.2 (bodies 3i–7i and their frames) and
Table 2.1 (legs 1–4 on module 1, 5–8 on module 2; legs 1, 2, 7, 8 long). Defined once here; nodes,
topics and figures never re-spell them (docs/decisions/octopod-kinematics-joint-names.md)::

    JOINT_NAMES          72 names 'leg<i>_theta<k>', leg-major (leg 1 first), and inside a leg
                         the thesis IK order IK_ORDER = θ2, θ19, θ21, θ16, θ15, θ17, θ6, θ12, θ9
                         (thesis §2.2, "in this order"); the same order as the last axis of LegIK.theta.
    ACTUATED_JOINT_NAMES 24 names, leg-major, inside a leg θ2, θ6, θ19 (torques τ1i, τ2i, τ3i).
"""

from __future__ import annotations

import numpy as np

from closed_chain_sim.core.errors import ParameterError

N_LEGS = 8
N_MODULES = 2

# ---------------------------------------------------------------------------- joint names
IK_ORDER: tuple[str, ...] = (
    'theta2', 'theta19', 'theta21', 'theta16', 'theta15', 'theta17', 'theta6', 'theta12', 'theta9',
)
"""Angle order of the last axis of ``LegIK.theta`` (the thesis' order of solution, §2.2)."""

THETA2, THETA19, THETA21, THETA16, THETA15, THETA17, THETA6, THETA12, THETA9 = range(9)
ACTUATED: tuple[str, ...] = ('theta2', 'theta6', 'theta19')
"""Actuated joints of a leg, in torque order τ1i, τ2i, τ3i (thesis §1.7, §3.3.2)."""
ACTUATED_INDEX: tuple[int, ...] = (THETA2, THETA6, THETA19)
"""Indices into IK_ORDER of the actuated joints: ``theta[..., ACTUATED_INDEX]`` → (…, 8, 3)."""

JOINT_NAMES: tuple[str, ...] = tuple(
    f'leg{i}_{k}' for i in range(1, N_LEGS + 1) for k in IK_ORDER
)
"""72 canonical joint names, leg-major, IK order inside a leg: ``theta.reshape(..., 72)``."""
ACTUATED_JOINT_NAMES: tuple[str, ...] = tuple(
    f'leg{i}_{k}' for i in range(1, N_LEGS + 1) for k in ACTUATED
)
"""24 actuated joint names, leg-major, (θ2, θ6, θ19) inside a leg."""

# ---------------------------------------------------------------------------- topology (Table 2.1)
LEG_MODULE: tuple[int, ...] = (0, 0, 0, 0, 1, 1, 1, 1)
"""0-based module index of each (0-based) leg: legs 1–4 on module 1, legs 5–8 on module 2 [T]."""
MODULE_LEGS: tuple[tuple[int, ...], tuple[int, ...]] = ((0, 1, 2, 3), (4, 5, 6, 7))
"""0-based legs of module 1 and module 2."""
LONG_LEGS: tuple[int, ...] = (1, 2, 7, 8)
"""1-based long legs (Table 2.1); legs 3, 4, 5, 6 are short."""
BODY_NAMES: tuple[str, ...] = ('b3', 'b4', 'b5', 'b6', 'b7')
"""Leg bodies 3i (hip), 4i (upper arm), 5i (lower arm), 6i (coupler), 7i (foot link), thesis §3.2."""
BODY_FRAMES: tuple[str, ...] = ('2i', '6i', '19i', '9i', '12i')
"""Body frame of each leg body (origin on its proximal joint axis), thesis §3.2.3–3.2.7."""


def joint_name(leg: int, angle: str) -> str:
    """Canonical name ``'leg<i>_theta<k>'`` of a joint (``leg`` 1-based, ``angle`` in IK_ORDER).

    Raises:
        ParameterError: leg outside 1..8 or unknown angle (the valid choices are listed).
    """
    check_leg(leg)
    if angle not in IK_ORDER:
        msg = f'angle: unknown {angle!r}, expected one of {IK_ORDER}'
        raise ParameterError(msg)
    return f'leg{leg}_{angle}'


def joint_index(name: str) -> tuple[int, int]:
    """(0-based leg, angle index) of a canonical joint name, e.g. 'leg3_theta6' → (2, 6).

    Raises:
        ParameterError: unknown name.
    """
    try:
        flat = JOINT_NAMES.index(name)
    except ValueError:
        msg = f'joint name: unknown {name!r}, expected leg<1..8>_<one of {IK_ORDER}>'
        raise ParameterError(msg) from None
    return divmod(flat, len(IK_ORDER))


def check_leg(leg: int) -> int:
    """Validate a 1-based leg number (thesis numbering) and return the 0-based index.

    Raises:
        ParameterError: ``'leg: expected 1..8, got 9'``.
    """
    if isinstance(leg, bool) or not isinstance(leg, (int, np.integer)) or not 1 <= leg <= N_LEGS:
        msg = f'leg: expected an integer 1..{N_LEGS} (thesis numbering), got {leg!r}'
        raise ParameterError(msg)
    return int(leg) - 1
