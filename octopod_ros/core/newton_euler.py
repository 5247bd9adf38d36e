"""Newton–Euler matrix formulation of the octopod: the 309 × 342 system A x = b (thesis ch. III).

Spec: /work/shared/spec/octopod.md §4.1–4.6, §8 Q7, Q10, Q11. Thesis: Silva Rico (UNAM 2009),
sections 3.2 (bodies 1, 2, 3i–7i, eqs. 3.2–3.60), 3.3.1 (system of equations), 3.3.2 (constraint
equations 3.61–3.67). Decisions: docs/decisions.md §6.

Every body equation is written in its own body frame, about the frame origin, as
``(joint wrenches) = −F^I_k − Q_0^k W_k`` (section 3.3.1), with the consistent sign set of spec
§4.3 [D]: each joint wrench is the wrench the *proximal* body exerts on the *distal* body,
expressed in the distal joint frame at the joint point; it enters the distal body with ``+`` and
the proximal body with ``−`` (through the wrench transform ``Q``). The thesis prints three sign
slips (F_12 in 3.3.1, the body-1 leg sum, ``T_46``), corrected here (spec §4.3, §4.8).

Layout (spec §8 Q11):

* unknowns ``x`` (342,): per chain i = 1..8 the seven 6-vectors
  ``[F_T13|23, F_T34, F_T35, F_46, F_57, F_67, F_07]`` (42 per chain, chain-major), then ``F_12``;
  each 6-vector is ``[Fx, Fy, Fz, Mx, My, Mz]``.
* rows: body 1 (6), body 2 (6), chains 1..8 × bodies 3i, 4i, 5i, 6i, 7i (30 per chain) = 252
  Newton–Euler rows; then the constraints: per chain i the six rows ``My(F_46) = My(F_57) =
  My(F_67) = 0`` (3.62–3.64) and ``T(F_07) = 0`` (3.66), i.e. 48 rows; then ``T(F_12) = 0``
  (3.65), 3 rows (303 in all); then, for every swing leg in increasing leg order,
  ``f(F_07) = 0`` (3.67), 3 rows — 309 rows with the thesis gait's two swing legs.

# code      thesis          meaning                                                unit   shape
# A         A               constraint + Newton–Euler matrix                        mixed  (..., 303+3s, 342)
# b         b               [−F^I_k − Q_0^k W_k stacked ; zeros]                    N, Nm  (..., 303+3s)
# Cb        —               chain blocks: bodies 3i..7i × chain-i wrenches (6 x 6)  mixed  (..., 8, 12, 6, 6)
# H         −Q_2i^cj        hip wrench F_T13,i as it enters its module's 6 rows      mixed  (..., 8, 6, 6)
# P         ∓Q_s1^c1/c2     F_12 as it enters the rows of body 1 / body 2            mixed  (..., 12, 6)
# mask      Z_i (3.61–3.67) 1 = free unknown, 0 = component forced to zero          —      (..., 342)
# F_T13     F_T13,i         hip joint wrench (τ1i = Mz), frame 2i at the hip point   N, Nm  (..., 8, 6)
# F_T34     F_T34,i         joint-6 wrench (τ2i = My), frame 6i                      N, Nm  (..., 8, 6)
# F_T35     F_T35,i         joint-19 wrench (τ3i = My), frame 19i                    N, Nm  (..., 8, 6)
# F_46      F_46,i          joint-9 wrench (My = 0), frame 9i                        N, Nm  (..., 8, 6)
# F_57      F_57,i          joint-21 wrench (My = 0), frame 21i ∥ 12i at joint 21    N, Nm  (..., 8, 6)
# F_67      F_67,i          joint-12 wrench (My = 0), frame 12i                      N, Nm  (..., 8, 6)
# F_07      F_07,i          ground → foot (T = 0), world axes at the foot tip        N      (..., 8, 6)
# F_12      F_12            module 1 → module 2 (T = 0), axes of c1 at the joint     N      (..., 6)
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from closed_chain_sim.core.errors import ParameterError, ShapeError
from closed_chain_sim.core.validate import as_array, check_finite, check_shape

from .frames import skew
from .params import LEG_MODULE, N_LEGS, OctopodParams

F64 = NDArray[np.float64]

# ---------------------------------------------------------------------------- layout (§8 Q11)
SLOTS: tuple[str, ...] = ('F_T13', 'F_T34', 'F_T35', 'F_46', 'F_57', 'F_67', 'F_07')
"""Joint wrenches of one chain, in unknown order (F_T13 stands for F_T23 on module 2)."""
T13, T34, T35, W46, W57, W67, W07 = range(7)
N_SLOT = len(SLOTS)
N_CHAIN_UNKNOWNS = 6 * N_SLOT  # 42
N_UNKNOWNS = N_LEGS * N_CHAIN_UNKNOWNS + 6  # 342
F12_COL = N_LEGS * N_CHAIN_UNKNOWNS  # 336
N_BODY_ROWS = 12 + N_LEGS * 30  # 252
N_FIXED_CONSTRAINTS = N_LEGS * 6 + 3  # 51
BODIES: tuple[str, ...] = ('3i', '4i', '5i', '6i', '7i')
"""Leg bodies in row order inside a chain (frames 2i, 6i, 19i, 9i, 12i)."""

MY = 4  # index of the moment about y inside a wrench

CHAIN_BLOCKS: tuple[tuple[int, int], ...] = (
    (0, T13), (0, T34), (0, T35),  # body 3i
    (1, T34), (1, W46),  # body 4i
    (2, T35), (2, W57),  # body 5i
    (3, W46), (3, W67),  # body 6i
    (4, W67), (4, W57), (4, W07),  # body 7i
)
"""Non-zero 6 x 6 blocks (body row-block 0..4 = 3i..7i, slot) of a chain's 30 x 42 matrix."""


def unknown_index(leg: int, slot: str, component: int) -> int:
    """Column of ``x`` for ``component`` (0..5) of joint wrench ``slot`` of ``leg`` (1-based).

    Raises:
        ParameterError: leg outside 1..8, unknown slot or component outside 0..5.
    """
    if isinstance(leg, bool) or not isinstance(leg, (int, np.integer)) or not 1 <= leg <= N_LEGS:
        msg = f'leg: expected 1..{N_LEGS}, got {leg!r}'
        raise ParameterError(msg)
    if slot not in SLOTS:
        msg = f'slot: unknown {slot!r}, expected one of {SLOTS}'
        raise ParameterError(msg)
    if not 0 <= component < 6:
        msg = f'component: expected 0..5, got {component!r}'
        raise ParameterError(msg)
    return (leg - 1) * N_CHAIN_UNKNOWNS + 6 * SLOTS.index(slot) + component


def free_mask(stance: F64) -> F64:
    """Free-unknown mask of the constraint rows (3.62–3.67): 1 = free, 0 = forced to zero.

    Args:
        stance: (..., 8) bool, True where the foot is on the ground.

    Returns:
        (..., 342) float mask.
    """
    stance = np.asarray(stance, dtype=bool)
    chain = np.where(stance[..., None, None], _MASK_STANCE, _MASK_SWING)  # (..., 8, 7, 6)
    f12 = np.broadcast_to(_MASK_F12, (*stance.shape[:-1], 6))
    return np.concatenate([chain.reshape(*stance.shape[:-1], -1), f12], axis=-1)


_MASK_STANCE = np.ones((N_SLOT, 6))
_MASK_STANCE[(W46, W57, W67), MY] = 0.0  # passive revolute joints: no moment about the axis (3.62-3.64)
_MASK_STANCE[W07, 3:] = 0.0  # spherical foot joint: no moments (3.66)
_MASK_SWING = _MASK_STANCE.copy()
_MASK_SWING[W07, :3] = 0.0  # swing foot: no force (3.67)
_MASK_F12 = np.array([1.0, 1.0, 1.0, 0.0, 0.0, 0.0])  # inter-module spherical joint (3.65)


# ---------------------------------------------------------------------------- inputs
class NEKinematics(NamedTuple):
    """Rigid-body state entering the assembly (spec §4.4), world axes unless noted.

    Attributes:
        R_mod: (..., 2, 3, 3) ``R_cj^0`` of modules 1, 2.
        omega_mod, alpha_mod: (..., 2, 3) module Ω_j, α_j [rad/s, rad/s²].
        a_mod: (..., 2, 3) module CG accelerations a_Gj [m/s²].
        R_leg: (..., 8, 5, 3, 3) world rotations of frames 2i, 6i, 19i, 9i, 12i (bodies 3i..7i).
        omega_leg, alpha_leg: (..., 8, 5, 3) Ω_k, α_k of bodies 3i..7i.
        a_leg: (..., 8, 5, 3) CG accelerations a_Gk of bodies 3i..7i.
    """

    R_mod: F64
    omega_mod: F64
    alpha_mod: F64
    a_mod: F64
    R_leg: F64
    omega_leg: F64
    alpha_leg: F64
    a_leg: F64


_BODY_KIN_NAMES: dict[str, tuple[str, ...]] = {
    # NEKinematics field: attribute names accepted (first: octopod_ros.core.body.BodyKinematics)
    'R_mod': ('R_m', 'R_mod'),
    'omega_mod': ('omega_m', 'omega_mod'),
    'alpha_mod': ('alpha_m', 'alpha_mod'),
    'a_mod': ('a_Gm', 'a_mod'),
    'R_leg': ('R', 'R_leg'),
    'omega_leg': ('omega', 'omega_leg'),
    'alpha_leg': ('alpha', 'alpha_leg'),
    'a_leg': ('a_G', 'a_leg'),
}


_TAILS: tuple[tuple[str, tuple[int, ...]], ...] = (
    ('R_mod', (2, 3, 3)), ('omega_mod', (2, 3)), ('alpha_mod', (2, 3)), ('a_mod', (2, 3)),
    ('R_leg', (8, 5, 3, 3)), ('omega_leg', (8, 5, 3)), ('alpha_leg', (8, 5, 3)), ('a_leg', (8, 5, 3)))
"""NEKinematics fields in order, with their trailing shapes."""
_NAME_CACHE: dict[type, tuple[str, ...]] = {}  # NamedTuple type -> resolved attribute names


def _field_names(body_kin: Any) -> tuple[str, ...]:
    """Attribute names to read from ``body_kin``, in NEKinematics order (cached per NamedTuple type)."""
    kind = type(body_kin)
    names = _NAME_CACHE.get(kind)
    if names is not None:
        return names
    found = []
    for key, accepted in _BODY_KIN_NAMES.items():
        for name in accepted:
            if hasattr(body_kin, name):
                found.append(name)
                break
        else:
            msg = f'body_kin: missing {key} (accepted attribute names: {accepted})'
            raise ParameterError(msg)
    names = tuple(found)
    if hasattr(kind, '_fields'):  # a NamedTuple's attributes are fixed by its type
        _NAME_CACHE[kind] = names
    return names


def as_ne_kinematics(body_kin: Any) -> NEKinematics:
    """Read the fields the assembly needs from a kinematics result (or pass NEKinematics through).

    Raises:
        ParameterError: a required field is missing (the accepted names are listed).
        ShapeError: wrong shapes or non-finite values.
    """
    vals = body_kin if isinstance(body_kin, NEKinematics) else [getattr(body_kin, n) for n in _field_names(body_kin)]
    out = []
    for (key, tail), val in zip(_TAILS, vals, strict=True):
        arr = val if type(val) is np.ndarray and val.dtype == np.float64 else as_array(val, f'body_kin.{key}')
        if arr.shape[-len(tail):] != tail:
            check_shape(arr, tail, f'body_kin.{key}')
        out.append(arr)
    if out[0].ndim == 3:  # one sample: one dot product over all entries, then locate
        flat = np.concatenate([v.ravel() for v in out])
        finite = math.isfinite(flat @ flat)
    else:
        finite = math.isfinite(sum(float(v.ravel() @ v.ravel()) for v in out))
    if not finite:
        for (key, _), arr in zip(_TAILS, out, strict=True):
            check_finite(arr, f'body_kin.{key}')
    lead0 = out[0].shape[:-3]
    if any(arr.shape[:arr.ndim - len(tail)] != lead0 for (_, tail), arr in zip(_TAILS, out, strict=True)):
        lead = {k: v.shape[: v.ndim - len(t)] for (k, t), v in zip(_TAILS, out, strict=True)}
        msg = f'body_kin: inconsistent leading (time) shapes {lead}'
        raise ShapeError(msg)
    return NEKinematics(*out)


# ---------------------------------------------------------------------------- blocks
class NEBlocks(NamedTuple):
    """Structured form of A x = b (the dense A is :func:`to_dense`); leading axes = samples.

    Attributes:
        Cb: (..., 8, 12, 6, 6) the non-zero 6 x 6 blocks of chain i's 30 x 42 matrix (rows of
            bodies 3i..7i against its 42 unknowns), in :data:`CHAIN_BLOCKS` order.
        H: (..., 8, 6, 6) F_T13,i as it enters the 6 rows of its module (−Q_2i^cj).
        P: (..., 12, 6) F_12 as it enters the rows of body 1 (−Q_s1^c1) and body 2 (+Q_s1^c2).
        b_mod: (..., 12) right-hand side of bodies 1, 2.
        b_leg: (..., 8, 30) right-hand side of bodies 3i..7i.
        mask: (..., 342) free-unknown mask (1 free, 0 constrained to zero).
        stance: (..., 8) bool stance mask used for the swing rows.
    """

    Cb: F64
    H: F64
    P: F64
    b_mod: F64
    b_leg: F64
    mask: F64
    stance: NDArray[np.bool_]


_LEG_MODULE = np.asarray(LEG_MODULE)
# The 8 wrench transforms Q(R_b^a, r) of a chain, R_b^a = R_aᵀ R_b with frames indexed in
# ext = [R_2i, R_6i, R_19i, R_9i, R_12i, I, R_cj] (see assemble_blocks):
#   0: body 3i ← F_T34  −Q(R_6^2,  (d4, d5, d3))          4: body 6i ← F_67  −Q(R_12^9, (d10, −d11, 0))
#   1: body 3i ← F_T35  −Q(R_19^2, (d4, d5, d3 − d18))    5: body 7i ← F_57  +Q(I, (d13, d22, 0))
#   2: body 4i ← F_46   −Q(R_9^6,  (d7, d8, 0))           6: body 7i ← F_07  +Q(R_12ᵀ, (d13 + d14, 0, 0))
#   3: body 5i ← F_57   −Q(R_12^19 = Ry(θ21), (d20, 0, 0)) 7: module ← F_T13 −Q(R_2^cj = Rz(θ2), r_h)
_RA = np.array([0, 0, 1, 2, 3, 5, 4, 6])
_RB = np.array([1, 2, 3, 4, 4, 5, 5, 0])
_IDENT = np.array([0, 3, 5, 7, 9])  # CHAIN_BLOCKS entries that are the identity
_NONID = np.array([1, 2, 4, 6, 8, 10, 11])  # CHAIN_BLOCKS entries of transforms 0..6
_QPOS = np.array([*_NONID, len(CHAIN_BLOCKS)])  # where transforms 0..7 go in [Cb | H] (..., 8, 13, 6, 6)
_CBH0 = np.zeros((N_LEGS, len(CHAIN_BLOCKS) + 1, 6, 6))  # [Cb | H] template: identity blocks, zeros
_CBH0[:, _IDENT] = np.eye(6)
_CBH0.setflags(write=False)
_EYE3 = np.eye(3)
_EYE3.setflags(write=False)


class _Constants(NamedTuple):
    S_r: F64  # (8, 8, 3, 3) S(r) of the 8 transforms per leg
    sign: F64  # (8,)
    P1: F64  # (6, 6) −Q(I, r_s1)
    S_s2: F64  # (3, 3) S(r_s2)
    m: F64  # (42,) masses: modules 1, 2, then legs × bodies 3i..7i
    c: F64  # (42, 3) CGs in the body frames
    I: F64  # (42, 3, 3) inertias about the CG (Q7 conversion applied by params)  # noqa: E741
    S_c: F64  # (42, 3, 3) S(c)
    P0: F64  # (12, 6) P template: −Q(I, r_s1) over zeros


_CACHE: dict[int, tuple[OctopodParams, _Constants]] = {}


def _constants(params: OctopodParams) -> _Constants:
    """Configuration-independent numbers of the assembly, cached per (frozen) description."""
    hit = _CACHE.get(id(params))
    if hit is not None and hit[0] is params:
        return hit[1]
    geo = params.geom
    z = np.zeros(N_LEGS)
    r = np.stack([geo.r_5, geo.r_19, np.stack([geo.d7, geo.d8, z], -1), np.stack([geo.d20, z, z], -1),
                  np.stack([geo.d10, -geo.d11, z], -1), np.stack([geo.d13, geo.d22, z], -1),
                  np.stack([geo.d13 + geo.d14, z, z], -1), geo.r_h], axis=1)  # (8, 8, 3)
    r_s = params.r_s
    P1 = -_Q(np.eye(3), r_s[0])
    const = _Constants(
        S_r=skew(r), sign=np.array([-1.0, -1.0, -1.0, -1.0, -1.0, 1.0, 1.0, -1.0]), P1=P1,
        S_s2=skew(r_s[1]),
        m=np.concatenate([params.module_mass(), geo.m.reshape(-1)]),
        c=np.concatenate([np.zeros((2, 3)), geo.c.reshape(-1, 3)]),
        I=np.concatenate([params.module_inertia(), geo.I_cg.reshape(-1, 3, 3)]),
        S_c=skew(np.concatenate([np.zeros((2, 3)), geo.c.reshape(-1, 3)])),
        P0=np.concatenate([P1, np.zeros((6, 6))]),
    )
    for arr in const:
        arr.setflags(write=False)
    if len(_CACHE) > 16:
        _CACHE.clear()
    _CACHE[id(params)] = (params, const)
    return const


def _Q(R: F64, r: F64) -> F64:
    """Wrench transform ``Q(R, r) = [[R, 0], [S(r) R, R]]`` (spec §4.1), batched."""
    R = np.asarray(R, dtype=np.float64)
    r = np.broadcast_to(np.asarray(r, dtype=np.float64), (*R.shape[:-2], 3))
    out = np.zeros((*R.shape[:-2], 6, 6))
    out[..., :3, :3] = R
    out[..., 3:, 3:] = R
    out[..., 3:, :3] = skew(r) @ R
    return out




_C1 = np.array([1, 2, 0])
_C2 = np.array([2, 0, 1])


def _cross(a: F64, b: F64) -> F64:
    """Batched ``a × b`` by components (the sums of the ε-tensor einsum, fewer calls than np.cross)."""
    return a[..., _C1] * b[..., _C2] - a[..., _C2] * b[..., _C1]


def _rhs(params: OctopodParams, kin: NEKinematics, *, static: bool) -> tuple[F64, F64]:
    """``−F^I_k − Q_0^k W_k`` of the 42 bodies (modules 1, 2, then legs × bodies 3i..7i).

    In the body frame about its origin (spec §4.1, eqs. 3.2.c–e, 3.18.c–e):
    ``[m (a − g_k) ; I_G α + ω × I_G ω + c × m (a − g_k)]`` with ``g_k = R_kᵀ (0, 0, −g)`` and
    a (CG), ω, α given in world axes and rotated here; ``static`` drops the inertial terms
    (F^I = 0, section 3.1.1). Modules have c = 0.
    """
    lead = kin.R_mod.shape[:-3]
    const = _constants(params)
    g = float(params.g)
    R = np.concatenate([kin.R_mod, kin.R_leg.reshape(*lead, 5 * N_LEGS, 3, 3)], axis=-3)
    up = g * R[..., 2, :]  # −g_k = −R_kᵀ (0, 0, −g)
    if static:
        f = const.m[:, None] * up
        ang = np.zeros_like(f)
    else:
        V = np.empty((*lead, 2 + 5 * N_LEGS, 3, 3))  # columns a, ω, α of modules 1, 2, then leg bodies
        Vm, Vl = V[..., :2, :, :], V[..., 2:, :, :].reshape(*lead, N_LEGS, 5, 3, 3)
        Vm[..., 0], Vm[..., 1], Vm[..., 2] = kin.a_mod, kin.omega_mod, kin.alpha_mod
        Vl[..., 0], Vl[..., 1], Vl[..., 2] = kin.a_leg, kin.omega_leg, kin.alpha_leg
        Vk = np.swapaxes(R, -1, -2) @ V  # columns a_k, ω_k, α_k in the body frames
        IV = const.I @ Vk[..., 1:]  # I ω, I α
        f = const.m[:, None] * (Vk[..., 0] + up)
        ang = IV[..., 1] + _cross(Vk[..., 1], IV[..., 0])
    out = np.concatenate([f, ang + (const.S_c @ f[..., None])[..., 0]], axis=-1)
    return out[..., :2, :].reshape(*lead, 12), out[..., 2:, :].reshape(*lead, N_LEGS, 30)


def assemble_rhs(params: OctopodParams, body_kin: Any, *, static: bool = False) -> tuple[F64, F64]:
    """Right-hand side ``−F^I_k − Q_0^k W_k`` of bodies 1, 2 and 3i..7i (spec §4.1, §4.3).

    Useful to solve the static and the dynamic problem with one factorisation of A.

    Returns:
        b_mod (..., 12) and b_leg (..., 8, 30), the order of :class:`NEBlocks`.
    """
    return _rhs(params, as_ne_kinematics(body_kin), static=static)


def assemble_blocks(params: OctopodParams, body_kin: Any, stance_mask: ArrayLike, *,
                    static: bool = False) -> NEBlocks:
    """Structured Newton–Euler system of spec §4.3 for one or N samples.

    Body equations (frame of each body, about its origin; spec §4.3, thesis 3.3.1 corrected):

    * body 1: ``−Σ_{i=1..4} Q(Rz(θ2i), r_h,i) F_T13,i − Q(I, r_s1) F_12 = −F^I_1 − Q_0^{c1} W_1``
    * body 2: ``−Σ_{i=5..8} Q(Rz(θ2i), r_h,i) F_T23,i + Q(R_s1^{c2}, r_s2) F_12 = …``
    * body 3i: ``F_T13 − Q(Ry(θ6), (d4, d5, d3)) F_T34 − Q(Ry(θ19), (d4, d5, d3 − d18)) F_T35``
    * body 4i: ``F_T34 − Q(Ry(θ9), (d7, d8, 0)) F_46``
    * body 5i: ``F_T35 − Q(Ry(θ21), (d20, 0, 0)) F_57``
    * body 6i: ``F_46 − Q(Ry(θ12), (d10, −d11, 0)) F_67``
    * body 7i: ``F_67 + Q(I, (d13, d22, 0)) F_57 + Q(R_12iᵀ, (d13 + d14, 0, 0)) F_07``

    Relative rotations are taken from the world rotations (``R_b^a = R_aᵀ R_b``), so
    ``R_17^12 = R_12ᵀ`` directly (spec Q14) and ``R_21^12 = I`` by the angle closure.

    Args:
        params: robot description (geometry, masses with the Q7 inertia reference, L_s, g).
        body_kin: kinematics (see :func:`as_ne_kinematics`), leading shape S (e.g. (N,) or ()).
        stance_mask: (*S, 8) or (8,) bool, True = foot on the ground.
        static: drop the inertial wrenches (static analysis, section 3.1.1).

    Returns:
        NEBlocks with leading shape S.

    Raises:
        ParameterError, ShapeError: invalid kinematics or stance mask.
    """
    kin = as_ne_kinematics(body_kin)
    lead = kin.R_mod.shape[:-3]
    stance = np.asarray(stance_mask)
    if stance.dtype != np.bool_:
        msg = f'stance_mask: expected a bool array, got dtype {stance.dtype}'
        raise ShapeError(msg)
    if stance.shape[-1:] != (N_LEGS,):
        check_shape(stance, (N_LEGS,), 'stance_mask')
    if stance.shape != (*lead, N_LEGS):
        stance = np.broadcast_to(stance, (*lead, N_LEGS))
    const = _constants(params)
    R_mod, R_leg = kin.R_mod, kin.R_leg
    # frames a, b of the 8 wrench transforms (see _constants): R_b^a = R_aᵀ R_b in one product
    ext = np.empty((*lead, N_LEGS, 7, 3, 3))
    ext[..., :5, :, :] = R_leg
    ext[..., 5, :, :] = _EYE3
    ext[..., 6, :, :] = R_mod[..., _LEG_MODULE, :, :]
    rel = np.swapaxes(ext[..., _RA, :, :], -1, -2) @ ext[..., _RB, :, :]  # (..., 8, 8, 3, 3)
    rel *= const.sign[:, None, None]  # ±1: exact, and S(r) (±R) = ±(S(r) R)
    # Cb and H side by side in one array (identity blocks from the template), Q written in place
    CbH = np.empty((*lead, N_LEGS, len(CHAIN_BLOCKS) + 1, 6, 6))
    CbH[...] = _CBH0
    CbH[..., _QPOS, :3, :3] = rel
    CbH[..., _QPOS, 3:, 3:] = rel
    CbH[..., _QPOS, 3:, :3] = const.S_r @ rel
    P = np.empty((*lead, 12, 6))
    P[...] = const.P0
    R_s = np.swapaxes(R_mod[..., 1, :, :], -1, -2) @ R_mod[..., 0, :, :]  # R_s1^c2 = R_c2ᵀ R_c1
    P[..., 6:9, :3] = R_s
    P[..., 9:, 3:] = R_s
    P[..., 9:, :3] = const.S_s2 @ R_s

    b_mod, b_leg = _rhs(params, kin, static=static)
    mask = _mask_one(stance) if not lead else free_mask(stance)
    return NEBlocks(Cb=CbH[..., :len(CHAIN_BLOCKS), :, :], H=CbH[..., len(CHAIN_BLOCKS), :, :], P=P,
                    b_mod=b_mod, b_leg=b_leg, mask=mask, stance=np.array(stance, dtype=bool))


_MASK_ONE: dict[bytes, F64] = {}


def _mask_one(stance: NDArray[np.bool_]) -> F64:
    """:func:`free_mask` of one sample (8,), cached per stance pattern (read-only, 256 at most)."""
    key = stance.tobytes()
    mask = _MASK_ONE.get(key)
    if mask is None:
        mask = free_mask(stance)
        mask.setflags(write=False)
        _MASK_ONE[key] = mask
    return mask


def to_dense(blocks: NEBlocks) -> tuple[F64, F64]:
    """Dense ``(A, b)`` of spec §4.6 in the row/unknown order of §8 Q11 (see module docstring).

    All samples must have the same number of swing legs (the row count is 303 + 3 · n_swing).

    Returns:
        A (..., 303 + 3 s, 342), b (..., 303 + 3 s).

    Raises:
        ShapeError: samples with different numbers of swing legs.
    """
    lead = blocks.Cb.shape[:-4]
    swing = ~blocks.stance
    n_swing = swing.sum(axis=-1)
    if n_swing.size and np.any(n_swing != n_swing.flat[0]):
        msg = 'stance_mask: all samples of a dense assembly need the same number of swing legs'
        raise ShapeError(msg)
    s = int(n_swing.flat[0]) if n_swing.size else 0
    n_rows = N_BODY_ROWS + N_FIXED_CONSTRAINTS + 3 * s
    A = np.zeros((*lead, n_rows, N_UNKNOWNS))
    b = np.zeros((*lead, n_rows))
    for i in range(N_LEGS):
        r0, c0 = 12 + 30 * i, N_CHAIN_UNKNOWNS * i
        for k, (body, slot) in enumerate(CHAIN_BLOCKS):
            A[..., r0 + 6 * body:r0 + 6 * body + 6, c0 + 6 * slot:c0 + 6 * slot + 6] = blocks.Cb[..., i, k, :, :]
        j = LEG_MODULE[i]
        A[..., 6 * j:6 * j + 6, c0:c0 + 6] = blocks.H[..., i, :, :]
        b[..., r0:r0 + 30] = blocks.b_leg[..., i, :]
    A[..., :12, F12_COL:] = blocks.P
    b[..., :12] = blocks.b_mod
    row = N_BODY_ROWS
    for i in range(N_LEGS):  # 3.62-3.64, 3.66
        c0 = N_CHAIN_UNKNOWNS * i
        for col in (6 * W46 + MY, 6 * W57 + MY, 6 * W67 + MY, 6 * W07 + 3, 6 * W07 + 4, 6 * W07 + 5):
            A[..., row, c0 + col] = 1.0
            row += 1
    for k in range(3):  # 3.65
        A[..., row, F12_COL + 3 + k] = 1.0
        row += 1
    if s:  # 3.67, swing legs in increasing order, per sample
        legs = np.argsort(~swing, axis=-1, kind='stable')[..., :s].reshape(-1, s)
        A_flat = A.reshape(-1, n_rows, N_UNKNOWNS)
        samples = np.arange(A_flat.shape[0])
        for k in range(s):
            for comp in range(3):
                A_flat[samples, row, N_CHAIN_UNKNOWNS * legs[:, k] + 6 * W07 + comp] = 1.0
                row += 1
    return A, b


def assemble(params: OctopodParams, body_kin: Any, stance_mask: ArrayLike, *,
             static: bool = False) -> tuple[F64, F64]:
    """Dense ``A x = b`` of the thesis (spec §4.6): 309 × 342 with two swing legs, 303 × 342 all down.

    Args:
        params: robot description.
        body_kin: kinematics of one or N samples (see :func:`as_ne_kinematics`).
        stance_mask: (..., 8) bool, True = foot on the ground.
        static: static analysis (no inertial wrenches).

    Returns:
        A (..., 303 + 3 s, 342), b (..., 303 + 3 s); s = number of swing legs.

    Raises:
        ParameterError, ShapeError: invalid inputs, or a batch with varying swing counts.
    """
    return to_dense(assemble_blocks(params, body_kin, stance_mask, static=static))
