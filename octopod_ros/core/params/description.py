"""The octopod description: the frozen, validated :class:`OctopodParams` and its parts.

Thesis: Silva Rico (UNAM 2009), Table 2.1 "Geometría del Robot" (§2.2) and the mass properties of
section 3.3.2 (after eq. 3.68). What the thesis does not give (the spherical-joint distance L_s,
the body height, g, root choices, the inertia reference point) is a field with a default, each
recorded in docs/decisions/octopod-kinematics-*.md. Tags: [T] thesis, [D] derived, [A] assumption.

Per-leg numbers are also exposed as ``(8,)`` arrays in :attr:`OctopodParams.geom` (read-only) for
the vectorised kinematics. The thesis' numbers are in :mod:`.thesis_data`, the YAML form in
:mod:`.yaml_io`.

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
from typing import Any, Literal, NamedTuple

import numpy as np

from closed_chain_sim.core.errors import ParameterError
from closed_chain_sim.core.types import F64

from .names import BODY_NAMES, N_LEGS, N_MODULES, check_leg

L_S = 0.22
"""Default CG ↔ inter-module spherical-joint distance [m]: the thesis gives none
(docs/decisions/octopod-kinematics-placeholders.md)."""
BODY_HEIGHT = 0.20
"""Default CG height above the walking surface [m]: the thesis gives none
(docs/decisions/octopod-kinematics-placeholders.md)."""

GEOMETRY_FIELDS: tuple[str, ...] = (
    'd_x', 'd_y', 'd_z', 'd3', 'd4', 'd5', 'd7', 'd8', 'd10', 'd11', 'd13', 'd14', 'd18', 'd20', 'd22',
)
_POSITIVE_LENGTHS = ('d4', 'd7', 'd10', 'd13', 'd14', 'd18', 'd20')


# ---------------------------------------------------------------------------- data classes
def as_mat3(value: Any, name: str) -> tuple[tuple[float, float, float], ...]:
    """``value`` as the 3 × 3 tuple of floats of :attr:`BodyMass.I`; the error names ``name``."""
    arr = np.asarray(value, dtype=np.float64)
    if arr.shape != (3, 3):
        msg = f'{name}: expected a 3 x 3 matrix, got shape {arr.shape}'
        raise ParameterError(msg)
    return tuple((float(row[0]), float(row[1]), float(row[2])) for row in arr)


def as_vec3(value: Any, name: str) -> tuple[float, float, float]:
    """``value`` as the 3-tuple of floats of :attr:`BodyMass.c`; the error names ``name``."""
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


def replace(p: OctopodParams, **changes: Any) -> OctopodParams:
    """A new validated description with some fields changed (a description is never mutated)."""
    return dataclasses.replace(p, **changes)
