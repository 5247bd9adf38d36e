"""Octopod robot description: geometry, mass properties, the numbers the thesis omits, branch flags.

Thesis: Silva Rico (UNAM 2009), Table 2.1 "Geometría del Robot" (§2.2) and the mass properties of
section 3.3.2 (after eq. 3.68). What the thesis does not give (the spherical-joint distance L_s,
the body height, g, root choices, the inertia reference point) is a field with a default, each
recorded in docs/decisions/octopod-kinematics-*.md. Tags: [T] thesis, [D] derived, [A] assumption.

The description is a frozen, validated :class:`OctopodParams`; per-leg numbers are also exposed as
``(8,)`` arrays in :attr:`OctopodParams.geom` (read-only) for the vectorised kinematics.

Joint naming (interface, defined once here)::

    JOINT_NAMES          72 names 'leg<i>_theta<k>', leg-major (leg 1 first), and inside a leg
                         the thesis IK order IK_ORDER = θ2, θ19, θ21, θ16, θ15, θ17, θ6, θ12, θ9
                         (thesis §2.2, "in this order"); the same order as the last axis of LegIK.theta.
    ACTUATED_JOINT_NAMES 24 names, leg-major, inside a leg θ2, θ6, θ19 (torques τ1i, τ2i, τ3i).

Symbol table (one leg; in :attr:`OctopodParams.geom` each is an (8,) array over legs 1..8):

# code      thesis    meaning                                               unit  shape
# d_x,d_y,d_z d_xi..  hip axis position in c_j (module CG frame)            m     (8,)
# d3        d3i       hip → joint-6 axis, along z_2i                         m     (8,)
# d4        d4i       hip → joint-6 axis, along x_2i                         m     (8,)
# d5        d5i       hip → joint-6 axis, along y_2i (lateral)               m     (8,)
# d7        d7i       upper arm length (joint 6 → joint 9)                   m     (8,)
# d8        d8i       upper arm lateral offset                               m     (8,)
# d10       d10i      coupler length (joint 9 → joint 12)                    m     (8,)
# d11       d11i      coupler lateral offset (along −y)                      m     (8,)
# d13       d13i      foot link, joint 12 → joint 21 (13i/22i point)         m     (8,)
# d14       d14i      foot link, joint 21 → foot tip                         m     (8,)
# d18       d18i      joint 6 → joint 19, along −z_5i                        m     (8,)
# d20       d20i      lower arm length (joint 19 → joint 21)                 m     (8,)
# d22       d22i      joint 21 → 22i point, along −y                         m     (8,)
# m, c, I   m_k, CG_k, I_CGk  body mass, CG in body frame, inertia tensor   kg, m, kg m²
# L_s       —         module CG → inter-module spherical joint [A]           m     ()
# h         —         nominal body height above the surface [A]              m     ()
# g         —         gravity [A]                                             m/s²  ()
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal, NamedTuple

import numpy as np

from closed_chain_sim.core.errors import ParameterError
from closed_chain_sim.core.types import F64

N_LEGS = 8
N_MODULES = 2
L_S = 0.22
"""Default CG ↔ inter-module spherical-joint distance [m]: the thesis gives none
(docs/decisions/octopod-kinematics-placeholders.md)."""
BODY_HEIGHT = 0.20
"""Default CG height above the walking surface [m]: the thesis gives none
(docs/decisions/octopod-kinematics-placeholders.md)."""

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

GEOMETRY_FIELDS: tuple[str, ...] = (
    'd_x', 'd_y', 'd_z', 'd3', 'd4', 'd5', 'd7', 'd8', 'd10', 'd11', 'd13', 'd14', 'd18', 'd20', 'd22',
)
_POSITIVE_LENGTHS = ('d4', 'd7', 'd10', 'd13', 'd14', 'd18', 'd20')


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


# ---------------------------------------------------------------------------- data classes
def _mat3(value: Any, name: str) -> tuple[tuple[float, float, float], ...]:
    arr = np.asarray(value, dtype=np.float64)
    if arr.shape != (3, 3):
        msg = f'{name}: expected a 3 x 3 matrix, got shape {arr.shape}'
        raise ParameterError(msg)
    return tuple((float(row[0]), float(row[1]), float(row[2])) for row in arr)


def _vec3(value: Any, name: str) -> tuple[float, float, float]:
    arr = np.asarray(value, dtype=np.float64)
    if arr.shape != (3,):
        msg = f'{name}: expected 3 components, got shape {arr.shape}'
        raise ParameterError(msg)
    return (float(arr[0]), float(arr[1]), float(arr[2]))


@dataclass(frozen=True, slots=True, kw_only=True)
class BodyMass:
    """Mass properties of one rigid body as printed in the thesis (section 3.3.2).

    ``c`` is the CG in the body frame; ``I`` is the printed tensor (signs included, [A]),
    taken about the CG or about the frame origin according to ``OctopodParams.inertia_reference``.
    """

    m: float  # mass [kg]
    c: tuple[float, float, float]  # CG in the body frame [m]
    I: tuple[tuple[float, float, float], ...]  # printed 3×3 inertia [kg m²]

    def validate(self, name: str) -> None:
        """Raise ParameterError naming ``name`` if the entry is unusable."""
        if not (math.isfinite(self.m) and self.m > 0.0):
            msg = f'{name}.m: expected a finite mass > 0, got {self.m!r}'
            raise ParameterError(msg)
        c = np.asarray(self.c, dtype=np.float64)
        inertia = np.asarray(self.I, dtype=np.float64)
        if c.shape != (3,) or not np.all(np.isfinite(c)):
            msg = f'{name}.c: expected 3 finite components, got {self.c!r}'
            raise ParameterError(msg)
        if inertia.shape != (3, 3) or not np.all(np.isfinite(inertia)):
            msg = f'{name}.I: expected a finite 3 x 3 matrix, got {self.I!r}'
            raise ParameterError(msg)
        if not np.allclose(inertia, inertia.T, rtol=0.0, atol=1e-15):
            msg = f'{name}.I: inertia tensor must be symmetric, got {self.I!r}'
            raise ParameterError(msg)
        if np.min(np.linalg.eigvalsh(inertia)) <= 0.0:
            msg = f'{name}.I: inertia tensor must be positive definite, got {self.I!r}'
            raise ParameterError(msg)


@dataclass(frozen=True, slots=True, kw_only=True)
class LegParams:
    """One column of Table 2.1 plus the masses of bodies 3i–7i (section 3.3.2)."""

    d_x: float  # hip position in c_j, x [m]
    d_y: float  # hip position in c_j, y [m]
    d_z: float  # hip position in c_j, z [m]
    d3: float  # hip → joint-6 axis along z_2i [m]
    d4: float  # hip → joint-6 axis along x_2i [m]
    d5: float  # hip → joint-6 axis along y_2i [m]
    d7: float  # upper arm [m]
    d8: float  # upper arm lateral offset [m]
    d10: float  # coupler [m]
    d11: float  # coupler lateral offset (along −y) [m]
    d13: float  # foot link, joint 12 → joint 21 [m]
    d14: float  # foot link, joint 21 → foot tip [m]
    d18: float  # joint 6 → joint 19, along −z [m]
    d20: float  # lower arm [m]
    d22: float  # joint 21 → 22i, along −y [m]
    bodies: tuple[BodyMass, BodyMass, BodyMass, BodyMass, BodyMass]  # bodies 3i, 4i, 5i, 6i, 7i

    def validate(self, name: str) -> None:
        """Check Table 2.1 consistency; raise ParameterError naming ``name.<field>``."""
        for key in GEOMETRY_FIELDS:
            value = getattr(self, key)
            if not isinstance(value, (int, float)) or not math.isfinite(value):
                msg = f'{name}.{key}: expected a finite number, got {value!r}'
                raise ParameterError(msg)
        for key in _POSITIVE_LENGTHS:
            if getattr(self, key) <= 0.0:
                msg = f'{name}.{key}: expected a length > 0, got {getattr(self, key)!r}'
                raise ParameterError(msg)
        residual = self.d8 - self.d11 + self.d22
        if abs(residual) > 1e-12:
            msg = (
                f'{name}.d22: five-bar closure needs d8 - d11 = -d22 (loop 2, eqs. 2.39-2.41), got '
                f'd8={self.d8!r}, d11={self.d11!r}, d22={self.d22!r} (residual {residual:.3g})'
            )
            raise ParameterError(msg)
        if len(self.bodies) != len(BODY_NAMES):
            msg = f'{name}.bodies: expected {len(BODY_NAMES)} bodies {BODY_NAMES}, got {len(self.bodies)}'
            raise ParameterError(msg)
        for bname, body in zip(BODY_NAMES, self.bodies, strict=True):
            body.validate(f'{name}.bodies.{bname}')


class LegArrays(NamedTuple):
    """Per-leg numbers as read-only arrays over legs 1..8 (index 0..7), for vectorised code."""

    d_x: F64  # (8,)
    d_y: F64
    d_z: F64
    d3: F64
    d4: F64
    d5: F64
    d7: F64
    d8: F64
    d10: F64
    d11: F64
    d13: F64
    d14: F64
    d18: F64
    d20: F64
    d22: F64
    r_h: F64  # (8, 3) hip point (origin 2i) in c_j: (d_x, d_y, d_z)
    r_5: F64  # (8, 3) joint-6 point 5i in frame 2i: (d4, d5, d3)
    r_19: F64  # (8, 3) joint-19 point in frame 2i: (d4, d5, d3 − d18)
    m: F64  # (8, 5) masses of bodies 3i..7i [kg]
    c: F64  # (8, 5, 3) CGs in the body frames [m]
    I_cg: F64  # (8, 5, 3, 3) inertia about the CG (after the inertia-reference conversion) [kg m²]
    I_origin: F64  # (8, 5, 3, 3) inertia about the body-frame origin [kg m²]


@dataclass(frozen=True, slots=True, kw_only=True)
class OctopodParams:
    """Octopod description: 8 legs, 2 modules, placeholders and branch/inertia flags.

    Attributes (each default recorded in docs/decisions/octopod-kinematics-*.md):
        legs: legs 1..8 (Table 2.1 column + bodies 3i–7i).
        modules: mass properties of modules 1 and 2 (CG at the c_j origin).
        L_s: spherical joint at (−L_s, 0, 0) in c1 and (+L_s, 0, 0) in c2 [A]
        (docs/decisions/octopod-kinematics-placeholders.md).
        body_height: nominal CG height above the surface, used by the planner [A]
        (docs/decisions/octopod-kinematics-placeholders.md).
        g: gravity [A] (docs/decisions/octopod-kinematics-placeholders.md).
        theta2_root, theta19_root: ± root of eqs. 2.21 / 2.26 ([D] "+": positive reach, knee up).
        theta6_mode: five-bar assembly mode, ± root of eq. 2.43 ([A] default "+", near-parallelogram).
        theta16_policy: 'thesis' (cθ16 ≥ 0, the thesis' positive root; angles may jump by π near
            gimbal lock) or 'continuous' (sign of cθ16 follows the previous sample along a
            trajectory, starting from cθ16 ≥ 0) [A] (docs/decisions/octopod-kinematics-spherical-angles.md).
        inertia_reference: 'cg' (tables are CG tensors, thesis equations) or 'frame_origin'
            (tables are about the body-frame origin; converted with the parallel-axis theorem) [A]
            (docs/decisions/octopod-kinematics-inertia-reference.md).
            Modules are always about their CG (the c_j origin).
    """

    legs: tuple[LegParams, ...]
    modules: tuple[BodyMass, BodyMass]
    L_s: float = L_S
    body_height: float = BODY_HEIGHT
    g: float = 9.81
    theta2_root: int = +1
    theta19_root: int = +1
    theta6_mode: int = +1
    theta16_policy: Literal['thesis', 'continuous'] = 'thesis'
    inertia_reference: Literal['cg', 'frame_origin'] = 'cg'
    geom: LegArrays = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if len(self.legs) != N_LEGS:
            msg = f'legs: expected {N_LEGS} legs, got {len(self.legs)}'
            raise ParameterError(msg)
        for k, leg in enumerate(self.legs):
            if not isinstance(leg, LegParams):
                msg = f'legs[{k}]: expected LegParams, got {type(leg).__name__}'
                raise ParameterError(msg)
            leg.validate(f'legs[{k}]')
        if len(self.modules) != N_MODULES:
            msg = f'modules: expected {N_MODULES} modules, got {len(self.modules)}'
            raise ParameterError(msg)
        for k, mod in enumerate(self.modules):
            mod.validate(f'modules[{k}]')
        for key in ('L_s', 'body_height', 'g'):
            value = getattr(self, key)
            if not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0.0:
                msg = f'{key}: expected a finite number > 0, got {value!r}'
                raise ParameterError(msg)
        for key in ('theta2_root', 'theta19_root', 'theta6_mode'):
            value = getattr(self, key)
            if isinstance(value, bool) or value not in (-1, 1):
                msg = f'{key}: expected +1 or -1 ("+" or "-"), got {value!r}'
                raise ParameterError(msg)
        if self.theta16_policy not in ('thesis', 'continuous'):
            msg = f"theta16_policy: expected 'thesis' or 'continuous', got {self.theta16_policy!r}"
            raise ParameterError(msg)
        if self.inertia_reference not in ('cg', 'frame_origin'):
            msg = f"inertia_reference: expected 'cg' or 'frame_origin', got {self.inertia_reference!r}"
            raise ParameterError(msg)
        object.__setattr__(self, 'geom', _leg_arrays(self))

    @property
    def r_s(self) -> F64:
        """(2, 3) spherical-joint point in c1 and in c2: (−L_s, 0, 0), (+L_s, 0, 0) [A]."""
        return np.array([[-self.L_s, 0.0, 0.0], [self.L_s, 0.0, 0.0]])

    @property
    def total_mass(self) -> float:
        """Total robot mass [kg] (44.322180367942 kg for the thesis data of section 3.3.2)."""
        return float(sum(m.m for m in self.modules) + self.geom.m.sum())

    def leg(self, leg: int) -> LegParams:
        """Parameters of leg ``leg`` (1-based, thesis numbering).

        Raises:
            ParameterError: leg outside 1..8.
        """
        return self.legs[check_leg(leg)]

    def module_inertia(self) -> F64:
        """(2, 3, 3) module inertia tensors about their CGs [kg m²]."""
        return np.array([m.I for m in self.modules], dtype=np.float64)

    def module_mass(self) -> F64:
        """(2,) module masses [kg]."""
        return np.array([m.m for m in self.modules], dtype=np.float64)


def _readonly(arr: F64) -> F64:
    arr.setflags(write=False)
    return arr


def _leg_arrays(p: OctopodParams) -> LegArrays:
    vals = {k: _readonly(np.array([getattr(leg, k) for leg in p.legs], dtype=np.float64))
            for k in GEOMETRY_FIELDS}
    m = np.array([[b.m for b in leg.bodies] for leg in p.legs], dtype=np.float64)
    c = np.array([[b.c for b in leg.bodies] for leg in p.legs], dtype=np.float64)
    inertia = np.array([[b.I for b in leg.bodies] for leg in p.legs], dtype=np.float64)
    # Parallel-axis term m (|c|² E3 − c cᵀ) (docs/decisions/octopod-kinematics-inertia-reference.md).
    shift = m[..., None, None] * (
        np.einsum('...k,...k->...', c, c)[..., None, None] * np.eye(3) - c[..., :, None] * c[..., None, :]
    )
    if p.inertia_reference == 'cg':
        I_cg, I_origin = inertia, inertia + shift
    else:
        I_cg, I_origin = inertia - shift, inertia
    r_h = np.stack([vals['d_x'], vals['d_y'], vals['d_z']], axis=-1)
    r_5 = np.stack([vals['d4'], vals['d5'], vals['d3']], axis=-1)
    r_19 = np.stack([vals['d4'], vals['d5'], vals['d3'] - vals['d18']], axis=-1)
    return LegArrays(
        **vals, r_h=_readonly(r_h), r_5=_readonly(r_5), r_19=_readonly(r_19), m=_readonly(m),
        c=_readonly(c), I_cg=_readonly(I_cg), I_origin=_readonly(I_origin),
    )


# ---------------------------------------------------------------------------- thesis data
# Table 2.1 of the thesis, verbatim, columns = legs 1..8.
# fmt: off
_TABLE_2_1: dict[str, tuple[float, ...]] = {
    'd_x': (.025, .025, -.155, -.155, .155, .155, -.025, -.025),
    'd_y': (.135, -.135, .115, -.115, .115, -.115, .135, -.135),
    'd_z': (-.013,) * 8,
    'd3':  (.02,) * 8,
    'd4':  (.08,) * 8,
    'd5':  (-.028, .028) * 4,
    'd7':  (.1, .1, .06, .06, .06, .06, .1, .1),
    'd8':  (-.01, .01) * 4,
    'd10': (.15, .15, .075, .075, .075, .075, .15, .15),
    'd11': (-.02, .02) * 4,
    'd13': (.15, .15, .09, .09, .09, .09, .15, .15),
    'd14': (.2, .2, .143, .143, .143, .143, .2, .2),
    'd18': (.04,) * 8,
    'd20': (.15, .15, .075, .075, .075, .075, .15, .15),
    'd22': (-.01, .01) * 4,
}

# Section 3.3.2 of the thesis (after eq. 3.68), verbatim.
_M_MODULE = 13.441031938177
_I_MODULE_1 = ((0.124665708746, 0.0, -0.002103764270),
               (0.0, 0.271545504640, 0.0),
               (-0.002103764270, 0.0, 0.275362886725))
_I_MODULE_2 = ((0.124665708746, 0.0, 0.002103764270),
               (0.0, 0.271545504640, 0.0),
               (0.002103764270, 0.0, 0.275362886725))
_BODY3 = BodyMass(
    m=0.490708384705, c=(0.072100118881, 0.000000002661, 0.008188947328),
    I=((0.0003716876055, -0.0000000000894, -0.000384966884),
       (-0.0000000000894, 0.00361641087543, 0.00000000030528),
       (-0.000384966884, 0.00000000030528, 0.00325296997918)))
_LONG = (
    BodyMass(m=0.216930111435, c=(0.049036068400, 0.0, -0.003383555386),
             I=((0.000015646823, 0.0, 0.000036699752), (0.0, 0.000781885531, 0.0),
                (0.000036699752, 0.0, 0.000769854210))),
    BodyMass(m=0.269373817811, c=(0.080607797746, 0.0, -0.001782311452),
             I=((0.000014001024, 0.0, 0.000029936993), (0.0, 0.002491717886, 0.0),
                (0.000029936993, 0.0, 0.002482206425))),
    BodyMass(m=0.284763385173, c=(0.093497856154, 0.001727798051, -0.000565383259),
             I=((0.000018471535, -0.000073802043, 0.000013763187),
                (-0.000073802043, 0.003351578722, 0.0),
                (0.000013763187, 0.0, 0.003347693516))),
    BodyMass(m=1.390304111065, c=(0.147373970727, 0.0, 0.014823823566),
             I=((0.000790125961, 0.0, -0.003665510610), (0.0, 0.041771801288, 0.0),
                (-0.003665510610, 0.0, 0.041004847062))),
)
_SHORT = (
    BodyMass(m=0.121481629969, c=(0.024139352224, 0.0, -0.000743132082),
             I=((0.000006821726, 0.0, 0.000002256922), (0.0, 0.000123415071, 0.0),
                (0.000002256922, 0.0, 0.000118618039))),
    BodyMass(m=0.157795954752, c=(0.040826977656, 0.0, 0.001622890285),
             I=((0.000008855288, 0.0, -0.000009477654), (0.0, 0.000408132983, 0.0),
                (-0.000009477654, 0.0, 0.000401907627))),
    BodyMass(m=0.198140921778, c=(0.050628105002, 0.002483149960, -0.000552164761),
             I=((0.000016225982, -0.000036901021645, 0.000004763094),
                (-0.000036901021645, 0.000686965487, 0.0),
                (0.000004763094, 0.0, 0.000683882127))),
    BodyMass(m=0.739822421504, c=(0.096437658710, 0.0, 0.010257842960),
             I=((0.000230051856, 0.0, -0.000892269351), (0.0, 0.009901448442, 0.0),
                (-0.000892269351, 0.0, 0.009683726960))),
)
# fmt: on


def mirror_body6(body: BodyMass) -> BodyMass:
    """Even-leg mirror of body 6i: y of the CG and I_xy change sign (section 3.3.2) [T]."""
    c = (body.c[0], -body.c[1], body.c[2])
    inertia = np.array(body.I)
    inertia[0, 1] = -inertia[0, 1]
    inertia[1, 0] = -inertia[1, 0]
    return BodyMass(m=body.m, c=c, I=_mat3(inertia, 'I'))


def thesis_legs() -> tuple[LegParams, ...]:
    """The 8 legs of Table 2.1 with the §3.3.2 masses and the body-6i mirror for legs 2, 4, 6, 8."""
    legs = []
    for k in range(N_LEGS):
        b4, b5, b6, b7 = _LONG if (k + 1) in LONG_LEGS else _SHORT
        if (k + 1) % 2 == 0:
            b6 = mirror_body6(b6)
        geometry = {name: float(col[k]) for name, col in _TABLE_2_1.items()}
        legs.append(LegParams(**geometry, bodies=(_BODY3, b4, b5, b6, b7)))
    return tuple(legs)


def default_params(**overrides: Any) -> OctopodParams:
    """The thesis robot with the defaults of docs/decisions/octopod-kinematics-*.md for what it omits
    (config/octopod.yaml).

    Args:
        **overrides: any :class:`OctopodParams` field, e.g. ``theta6_mode=-1``.

    Raises:
        ParameterError: an override is invalid.
    """
    modules = (BodyMass(m=_M_MODULE, c=(0.0, 0.0, 0.0), I=_I_MODULE_1),
               BodyMass(m=_M_MODULE, c=(0.0, 0.0, 0.0), I=_I_MODULE_2))
    return OctopodParams(legs=thesis_legs(), modules=modules, **overrides)


# ---------------------------------------------------------------------------- YAML
_SCALARS = ('L_s', 'body_height', 'g', 'theta2_root', 'theta19_root', 'theta6_mode',
            'theta16_policy', 'inertia_reference')
_SIGN_KEYS = ('theta2_root', 'theta19_root', 'theta6_mode')


def _body_to_dict(b: BodyMass) -> dict[str, Any]:
    return {'m': b.m, 'c': list(b.c), 'I': [list(r) for r in b.I]}


def params_to_dict(p: OctopodParams) -> dict[str, Any]:
    """Plain-data form of ``p`` (the YAML schema; signs written as '+'/'-')."""
    out: dict[str, Any] = {}
    for key in _SCALARS:
        value = getattr(p, key)
        out[key] = ('+' if value > 0 else '-') if key in _SIGN_KEYS else value
    out['modules'] = [_body_to_dict(m) for m in p.modules]
    out['legs'] = [
        {**{k: getattr(leg, k) for k in GEOMETRY_FIELDS},
         'bodies': {n: _body_to_dict(b) for n, b in zip(BODY_NAMES, leg.bodies, strict=True)}}
        for leg in p.legs
    ]
    return out


def params_to_yaml(p: OctopodParams, path: str | Path | None = None) -> str:
    """Serialise ``p`` to YAML (and write it to ``path`` if given); ``load_params`` reads it back."""
    import yaml

    header = (
        '# Octopod robot description (Silva Rico 2009, Table 2.1, section 3.3.2); legs 1..8 in thesis numbering.\n'
        '# Generated by octopod_ros.core.params.params_to_yaml; see docs/decisions/octopod-kinematics-*.md.\n'
    )
    text: str = header + yaml.safe_dump(params_to_dict(p), sort_keys=False, default_flow_style=None, width=120)
    if path is not None:
        Path(path).write_text(text, encoding='utf-8')
    return text


def _req(d: Any, key: str, where: str) -> Any:
    if not isinstance(d, dict):
        msg = f'{where}: expected a mapping, got {type(d).__name__}'
        raise ParameterError(msg)
    if key not in d:
        msg = f'{where}.{key}: missing' if where else f'{key}: missing'
        raise ParameterError(msg)
    return d[key]


def _num(value: Any, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        msg = f'{where}: expected a number, got {value!r}'
        raise ParameterError(msg)
    return float(value)


def _body_from_dict(d: Any, where: str) -> BodyMass:
    return BodyMass(m=_num(_req(d, 'm', where), f'{where}.m'),
                    c=_vec3(_req(d, 'c', where), f'{where}.c'),
                    I=_mat3(_req(d, 'I', where), f'{where}.I'))


def _sign(value: Any, where: str) -> int:
    table = {'+': 1, '-': -1, 1: 1, -1: -1, '+1': 1, '-1': -1}
    if isinstance(value, bool) or value not in table:
        msg = f"{where}: expected '+' or '-', got {value!r}"
        raise ParameterError(msg)
    return table[value]


def params_from_dict(data: Any) -> OctopodParams:
    """Build and validate :class:`OctopodParams` from the YAML schema of :func:`params_to_dict`.

    Raises:
        ParameterError: missing or inconsistent entry, named as ``'legs[3].d18: ...'`` (0-based
            list index as in the YAML file; ``legs[3]`` is thesis leg 4).
    """
    if not isinstance(data, dict):
        msg = f'top level: expected a mapping, got {type(data).__name__}'
        raise ParameterError(msg)
    known = {*_SCALARS, 'modules', 'legs'}
    unknown = sorted(set(data) - known)
    if unknown:
        msg = f'{unknown[0]}: unknown key, expected one of {sorted(known)}'
        raise ParameterError(msg)
    kwargs: dict[str, Any] = {}
    for key in _SCALARS:
        if key in data:
            value = data[key]
            if key in _SIGN_KEYS:
                value = _sign(value, key)
            elif key in ('L_s', 'body_height', 'g'):
                value = _num(value, key)
            kwargs[key] = value
    mods = _req(data, 'modules', '')
    if not isinstance(mods, list) or len(mods) != N_MODULES:
        msg = f'modules: expected a list of {N_MODULES} bodies'
        raise ParameterError(msg)
    modules = tuple(_body_from_dict(m, f'modules[{k}]') for k, m in enumerate(mods))
    legs_in = _req(data, 'legs', '')
    if not isinstance(legs_in, list) or len(legs_in) != N_LEGS:
        got = len(legs_in) if isinstance(legs_in, list) else type(legs_in).__name__
        msg = f'legs: expected a list of {N_LEGS} legs, got {got}'
        raise ParameterError(msg)
    legs = []
    for k, leg in enumerate(legs_in):
        where = f'legs[{k}]'
        geometry = {f: _num(_req(leg, f, where), f'{where}.{f}') for f in GEOMETRY_FIELDS}
        extra = sorted(set(leg) - {*GEOMETRY_FIELDS, 'bodies'})
        if extra:
            msg = f'{where}.{extra[0]}: unknown key'
            raise ParameterError(msg)
        bodies_in = _req(leg, 'bodies', where)
        bodies = tuple(_body_from_dict(_req(bodies_in, n, f'{where}.bodies'), f'{where}.bodies.{n}')
                       for n in BODY_NAMES)
        b3, b4, b5, b6, b7 = bodies
        legs.append(LegParams(**geometry, bodies=(b3, b4, b5, b6, b7)))
    return OctopodParams(legs=tuple(legs), modules=(modules[0], modules[1]), **kwargs)


def load_params(path: str | Path) -> OctopodParams:
    """Load and validate a robot description YAML (e.g. config/octopod.yaml).

    Raises:
        FileNotFoundError: ``path`` does not exist (passed on unchanged).
        ParameterError: missing or inconsistent entry, e.g. ``'legs[3].d18: missing'``.
    """
    import yaml

    text = Path(path).read_text(encoding='utf-8')
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as err:
        msg = f'{path}: not valid YAML: {err}'
        raise ParameterError(msg) from err
    return params_from_dict(data)


def replace(p: OctopodParams, **changes: Any) -> OctopodParams:
    """A new validated description with some fields changed (a description is never mutated)."""
    return dataclasses.replace(p, **changes)
