"""Newton–Euler matrix formulation of the octopod: the 309 × 342 system A x = b (Silva Rico 2009, ch. III).

Thesis sections 3.2 (bodies 1, 2, 3i–7i, eqs. 3.2–3.60), 3.3.1 (system of equations) and 3.3.2
(constraint equations 3.61–3.67). Decisions:
docs/decisions/octopod-dynamics-body-equations.md, docs/decisions/octopod-dynamics-system-layout.md.

Every body equation is written in its own body frame, about the frame origin, as
``(joint wrenches) = −F^I_k − Q_0^k W_k`` (section 3.3.1), with one consistent sign convention
(docs/decisions/octopod-dynamics-body-equations.md): each joint wrench is the wrench the *proximal* body exerts on the
*distal* body, expressed in the distal joint frame at the joint point; it enters the distal body
with ``+`` and the proximal body with ``−`` (through the wrench transform ``Q``). The thesis prints
three sign slips (F_12 in 3.3.1 against 3.10.b, the body-1 leg sum, ``T_46`` for F_46), corrected
here. The wrench transform (section 3.1) is ``Q(R, r) = [[R, 0], [S(r) R, R]]``.

Layout (docs/decisions/octopod-dynamics-system-layout.md):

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

from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from closed_chain_sim.core.errors import ParameterError, ShapeError
from closed_chain_sim.core.spatial import cross
from closed_chain_sim.core.types import F64, Bool
from closed_chain_sim.core.validate import check_shape, checked_array

from ..kinematics.body import BodyKinematics
from ..model import OctopodModel, as_model
from ..params import LEG_MODULE, N_LEGS, OctopodParams

__all__ = [
    'BODIES', 'CHAIN_BLOCKS', 'SLOTS', 'DenseSystem', 'NEBlocks', 'NEKinematics', 'NERhs', 'assemble',
    'assemble_blocks', 'assemble_rhs', 'free_mask', 'to_dense', 'unknown_index',
]

# ---------------------------------------------------------------------------- layout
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

NEKinematics = BodyKinematics
"""The kinematic input of the assembly: a :class:`~octopod_ros.core.kinematics.body.BodyKinematics`
(the name is kept for existing code; the assembly reads ``R_m, omega_m, alpha_m, a_Gm`` of the
modules and ``R, omega, alpha, a_G`` of the leg bodies, nothing else)."""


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


def _chain_masks() -> tuple[F64, F64, F64]:
    """Free-unknown masks (7, 6) of a stance and of a swing chain, and (6,) of F_12 (3.62–3.67)."""
    stance = np.ones((N_SLOT, 6))
    stance[(W46, W57, W67), MY] = 0.0  # passive revolute joints: no moment about the axis (3.62-3.64)
    stance[W07, 3:] = 0.0  # spherical foot joint: no moments (3.66)
    swing = stance.copy()
    swing[W07, :3] = 0.0  # swing foot: no force (3.67)
    f12 = np.array([1.0, 1.0, 1.0, 0.0, 0.0, 0.0])  # inter-module spherical joint (3.65)
    for mask in (stance, swing, f12):
        mask.setflags(write=False)
    return stance, swing, f12


_MASK_STANCE, _MASK_SWING, _MASK_F12 = _chain_masks()


def free_mask(stance: ArrayLike) -> F64:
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


# ---------------------------------------------------------------------------- records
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
    stance: Bool


class NERhs(NamedTuple):
    """Right-hand side ``−F^I_k − Q_0^k W_k`` in the row order of :class:`NEBlocks`.

    Attributes:
        b_mod: (..., 12) bodies 1 and 2.
        b_leg: (..., 8, 30) bodies 3i..7i of every chain.
    """

    b_mod: F64
    b_leg: F64


class DenseSystem(NamedTuple):
    """The dense system of the thesis (eq. 3.68 is solved on it).

    Attributes:
        A: (..., 303 + 3 s, 342), s = number of swing legs.
        b: (..., 303 + 3 s).
    """

    A: F64
    b: F64


# ---------------------------------------------------------------------------- inputs
_KINEMATICS: tuple[tuple[str, tuple[int, ...]], ...] = (
    ('R_m', (2, 3, 3)), ('omega_m', (2, 3)), ('alpha_m', (2, 3)), ('a_Gm', (2, 3)),
    ('R', (8, 5, 3, 3)), ('omega', (8, 5, 3)), ('alpha', (8, 5, 3)), ('a_G', (8, 5, 3)))
"""The BodyKinematics fields the assembly reads, with their trailing shapes."""


def _checked_kinematics(body_kin: BodyKinematics) -> BodyKinematics:
    """``body_kin`` with the fields the assembly reads checked (shapes, one leading shape, finite).

    Raises:
        ParameterError: not a BodyKinematics.
        ShapeError: wrong shapes or non-finite values.
    """
    if not isinstance(body_kin, BodyKinematics):
        msg = (f'body_kin: expected a BodyKinematics (from body_kinematics or body_kinematics_from_joints), '
               f'got {type(body_kin).__name__}')
        raise ParameterError(msg)
    lead = np.shape(body_kin.R_m)[:-3]
    checked = {name: checked_array(getattr(body_kin, name), tail, f'body_kin.{name}', lead=lead,
                                   lead_of='body_kin.R_m')
               for name, tail in _KINEMATICS}
    return body_kin._replace(**checked)


def _stance(stance_mask: ArrayLike, lead: tuple[int, ...]) -> Bool:
    """The stance mask as a bool array of shape (*lead, 8) (a single (8,) mask is broadcast)."""
    stance = np.asarray(stance_mask)
    if stance.dtype != np.bool_:
        msg = f'stance_mask: expected a bool array, got dtype {stance.dtype}'
        raise ShapeError(msg)
    check_shape(stance, (N_LEGS,), 'stance_mask')
    return np.array(np.broadcast_to(stance, (*lead, N_LEGS)))


# ---------------------------------------------------------------------------- right-hand side
def _rhs(model: OctopodModel, kin: BodyKinematics, *, static: bool) -> NERhs:
    """``−F^I_k − Q_0^k W_k`` of the 42 bodies (modules 1, 2, then legs × bodies 3i..7i).

    In the body frame about its origin (thesis eqs. 3.2.c–e, 3.18.c–e; the (3.52.e) sign slip of
    the c × m a term is not copied): ``[m (a − g_k) ; I_G α + ω × I_G ω + c × m (a − g_k)]`` with
    ``g_k = R_kᵀ (0, 0, −g)`` and a (CG), ω, α given in world axes and rotated here; ``static``
    drops the inertial terms (F^I = 0, section 3.1.1). Modules have c = 0.
    """
    lead = kin.R_m.shape[:-3]
    n_bodies = 2 + 5 * N_LEGS
    R = np.concatenate([kin.R_m, kin.R.reshape(*lead, 5 * N_LEGS, 3, 3)], axis=-3)  # (..., 42, 3, 3)
    up = model.g * R[..., 2, :]  # −g_k = −R_kᵀ (0, 0, −g): g times the last row of R_k
    if static:
        f = model.m[:, None] * up
        moment = np.zeros_like(f)
    else:
        # a, ω, α of every body as the columns of one 3 x 3, rotated into the body frames at once
        world = np.empty((*lead, n_bodies, 3, 3))
        world[..., :2, :, 0], world[..., :2, :, 1], world[..., :2, :, 2] = kin.a_Gm, kin.omega_m, kin.alpha_m
        legs = world[..., 2:, :, :].reshape(*lead, N_LEGS, 5, 3, 3)
        legs[..., 0], legs[..., 1], legs[..., 2] = kin.a_G, kin.omega, kin.alpha
        body = np.swapaxes(R, -1, -2) @ world  # columns a_k, ω_k, α_k in the body frames
        a, w = body[..., 0], body[..., 1]
        Iw_Ia = model.I @ body[..., 1:]  # columns I ω, I α
        f = model.m[:, None] * (a + up)
        moment = Iw_Ia[..., 1] + cross(w, Iw_Ia[..., 0])
    out = np.concatenate([f, moment + (model.S_c @ f[..., None])[..., 0]], axis=-1)
    return NERhs(b_mod=out[..., :2, :].reshape(*lead, 12), b_leg=out[..., 2:, :].reshape(*lead, N_LEGS, 30))


def assemble_rhs(model: OctopodModel | OctopodParams, body_kin: BodyKinematics, *,
                 static: bool = False) -> NERhs:
    """Right-hand side ``−F^I_k − Q_0^k W_k`` of bodies 1, 2 and 3i..7i (thesis section 3.3.1).

    Useful to solve the static and the dynamic problem with one factorisation of A.

    Raises:
        ParameterError, ShapeError: invalid kinematics.
    """
    return _rhs(as_model(model), _checked_kinematics(body_kin), static=static)


# ---------------------------------------------------------------------------- blocks
# The 8 wrench transforms Q(R_b^a, r) of a chain, R_b^a = R_aᵀ R_b, in the order of
# octopod_ros.core.model.WRENCH_TRANSFORMS, with the frames a, b among
# _FRAMES = (2i, 6i, 19i, 9i, 12i, world, c_j):
#   0: body 3i ← F_T34  −Q(R_6^2,  (d4, d5, d3))          4: body 6i ← F_67  −Q(R_12^9, (d10, −d11, 0))
#   1: body 3i ← F_T35  −Q(R_19^2, (d4, d5, d3 − d18))    5: body 7i ← F_57  +Q(I, (d13, d22, 0))
#   2: body 4i ← F_46   −Q(R_9^6,  (d7, d8, 0))           6: body 7i ← F_07  +Q(R_12ᵀ, (d13 + d14, 0, 0))
#   3: body 5i ← F_57   −Q(R_12^19 = Ry(θ21), (d20, 0, 0)) 7: module ← F_T13 −Q(R_2^cj = Rz(θ2), r_h)
# (R_21^12 = I by the angle closure; frame 17i has world axes, so R_17^12 = R_12ᵀ directly.)
_FRAME_A = np.array([0, 0, 1, 2, 3, 5, 4, 6])
_FRAME_B = np.array([1, 2, 3, 4, 4, 5, 5, 0])
_IDENTITY_BLOCKS = np.array([0, 3, 5, 7, 9])  # CHAIN_BLOCKS entries that are the identity
_TRANSFORM_BLOCKS = np.array([1, 2, 4, 6, 8, 10, 11, len(CHAIN_BLOCKS)])  # where transforms 0..7 go in [Cb | H]


def _block_template() -> F64:
    """[Cb | H] (8, 13, 6, 6) with the identity blocks set and zeros elsewhere."""
    template = np.zeros((N_LEGS, len(CHAIN_BLOCKS) + 1, 6, 6))
    template[:, _IDENTITY_BLOCKS] = np.eye(6)
    template.setflags(write=False)
    return template


_CBH_TEMPLATE = _block_template()


def assemble_blocks(model: OctopodModel | OctopodParams, body_kin: BodyKinematics, stance_mask: ArrayLike, *,
                    static: bool = False, check: bool = True) -> NEBlocks:
    """Structured Newton–Euler system of thesis section 3.3.1 (signs corrected) for one or N samples.

    Body equations (frame of each body, about its origin):

    * body 1: ``−Σ_{i=1..4} Q(Rz(θ2i), r_h,i) F_T13,i − Q(I, r_s1) F_12 = −F^I_1 − Q_0^{c1} W_1``
    * body 2: ``−Σ_{i=5..8} Q(Rz(θ2i), r_h,i) F_T23,i + Q(R_s1^{c2}, r_s2) F_12 = …``
    * body 3i: ``F_T13 − Q(Ry(θ6), (d4, d5, d3)) F_T34 − Q(Ry(θ19), (d4, d5, d3 − d18)) F_T35``
    * body 4i: ``F_T34 − Q(Ry(θ9), (d7, d8, 0)) F_46``
    * body 5i: ``F_T35 − Q(Ry(θ21), (d20, 0, 0)) F_57``
    * body 6i: ``F_46 − Q(Ry(θ12), (d10, −d11, 0)) F_67``
    * body 7i: ``F_67 + Q(I, (d13, d22, 0)) F_57 + Q(R_12iᵀ, (d13 + d14, 0, 0)) F_07``

    Relative rotations are taken from the world rotations of the kinematics (``R_b^a = R_aᵀ R_b``),
    so the gimbal-locked spherical angles never enter (docs/decisions/octopod-dynamics-body-equations.md).

    Args:
        model: the robot model (geometry, masses with the inertia reference, L_s, g) or its description.
        body_kin: kinematics of one or N samples (:func:`~octopod_ros.core.kinematics.body.body_kinematics`),
            leading shape S (e.g. (N,) or ()).
        stance_mask: (*S, 8) or (8,) bool, True = foot on the ground.
        static: drop the inertial wrenches (static analysis, section 3.1.1).
        check: check the kinematics' shapes and values; False trusts a caller that built them itself
            (one sample: a bool (8,) stance and finite fields of the shapes read, as the balance
            controller's fast path does; docs/octopod-balance.md "Cost").

    Returns:
        NEBlocks with leading shape S.

    Raises:
        ParameterError, ShapeError: invalid kinematics or stance mask.
    """
    model = as_model(model)
    kin = _checked_kinematics(body_kin) if check else body_kin
    lead = kin.R_m.shape[:-3]
    stance = _stance(stance_mask, lead) if check else np.asarray(stance_mask)
    # the frames of the 8 transforms (table above), then R_b^a = R_aᵀ R_b of all of them in one product
    frames = np.empty((*lead, N_LEGS, 7, 3, 3))
    frames[..., :5, :, :] = kin.R
    frames[..., 5, :, :] = np.eye(3)
    frames[..., 6, :, :] = kin.R_m[..., model.leg_module, :, :]
    rel = np.swapaxes(frames[..., _FRAME_A, :, :], -1, -2) @ frames[..., _FRAME_B, :, :]  # (..., 8, 8, 3, 3)
    rel *= model.arm_sign[:, None, None]  # ±Q(R, r) = Q(±R, r): exact
    # Cb and H side by side, Q(R, r) = [[R, 0], [S(r) R, R]] written into the transform blocks
    CbH = np.empty((*lead, N_LEGS, len(CHAIN_BLOCKS) + 1, 6, 6))
    CbH[...] = _CBH_TEMPLATE
    CbH[..., _TRANSFORM_BLOCKS, :3, :3] = rel
    CbH[..., _TRANSFORM_BLOCKS, 3:, 3:] = rel
    CbH[..., _TRANSFORM_BLOCKS, 3:, :3] = model.S_arm @ rel
    # F_12: −Q(I, r_s1) on body 1 (constant), +Q(R_s1^c2, r_s2) on body 2 with R_s1^c2 = R_c2ᵀ R_c1
    P = np.empty((*lead, 12, 6))
    P[...] = model.P0
    R_s = np.swapaxes(kin.R_m[..., 1, :, :], -1, -2) @ kin.R_m[..., 0, :, :]
    P[..., 6:9, :3] = R_s
    P[..., 9:, 3:] = R_s
    P[..., 9:, :3] = model.S_s2 @ R_s
    rhs = _rhs(model, kin, static=static)
    return NEBlocks(Cb=CbH[..., :len(CHAIN_BLOCKS), :, :], H=CbH[..., len(CHAIN_BLOCKS), :, :], P=P,
                    b_mod=rhs.b_mod, b_leg=rhs.b_leg, mask=free_mask(stance), stance=stance)


# ---------------------------------------------------------------------------- dense form
def to_dense(blocks: NEBlocks) -> DenseSystem:
    """Dense ``(A, b)`` of the thesis (section 3.3.2) in the row/unknown order of the module docstring.

    All samples must have the same number of swing legs (the row count is 303 + 3 · n_swing).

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
    return DenseSystem(A=A, b=b)


def assemble(model: OctopodModel | OctopodParams, body_kin: BodyKinematics, stance_mask: ArrayLike, *,
             static: bool = False) -> DenseSystem:
    """Dense ``A x = b`` of the thesis: 309 × 342 with two swing legs, 303 × 342 all feet down.

    Args:
        model: the robot model or its description.
        body_kin: kinematics of one or N samples.
        stance_mask: (..., 8) bool, True = foot on the ground.
        static: static analysis (no inertial wrenches).

    Returns:
        DenseSystem ``(A, b)``: A (..., 303 + 3 s, 342), b (..., 303 + 3 s); s = number of swing legs.

    Raises:
        ParameterError, ShapeError: invalid inputs, or a batch with varying swing counts.
    """
    return to_dense(assemble_blocks(model, body_kin, stance_mask, static=static))

