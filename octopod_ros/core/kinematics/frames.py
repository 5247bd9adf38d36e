"""Elementary rotations, module orientation and Euler-rate maps (Silva Rico 2009, §2.2, eq. 2.8; §3.2, eqs. 3.3–3.9).

All functions are vectorised over leading axes: scalar angles give (3, 3), angle arrays of shape
S give (*S, 3, 3). Rotations are active and right-handed; ``R_w_c`` maps module-frame coordinates
to world coordinates (``R_cj^0`` of the thesis).

# code      thesis        meaning                                            unit   shape
# psi       ψ_j           module roll, about x (first of x–y′–z″)            rad    (..., 2)
# theta     θ_j           module pitch, about y′ (NOT a joint angle)          rad    (..., 2)
# phi       φ_j           module yaw, about z″                                rad    (..., 2)
# euler     (ψ, θ, φ)     stacked module Euler angles                         rad    (..., 2, 3)
# R         R_cj^0        module → world rotation, Rx(ψ) Ry(θ) Rz(φ)          —      (..., 2, 3, 3)
# omega     Ω_j           module angular velocity, world axes                  rad/s  (..., 2, 3)
# alpha     α_j           module angular acceleration, world axes              rad/s² (..., 2, 3)
"""

from __future__ import annotations

from typing import NamedTuple, cast

import numpy as np
from numpy.typing import ArrayLike

from closed_chain_sim.core.errors import ShapeError
from closed_chain_sim.core.spatial import cross, skew
from closed_chain_sim.core.types import F64
from closed_chain_sim.core.validate import as_array, check_finite, check_shape

__all__ = [
    'ModuleAccel', 'ModuleState', 'ModuleTwist', 'Rx', 'Ry', 'Rz', 'check_module_state', 'compose_y',
    'compose_z', 'euler_rate_matrix', 'euler_to_alpha', 'euler_to_omega', 'module_R', 'module_accel',
    'module_euler', 'module_state', 'module_twist', 'omega_to_euler_rates', 'skew',
]


def _rot(a: ArrayLike, axis: int) -> F64:
    a = np.asarray(a, dtype=np.float64)
    c, s = np.cos(a), np.sin(a)
    out = np.zeros((*a.shape, 3, 3))
    i, j = [(1, 2), (2, 0), (0, 1)][axis]
    out[..., axis, axis] = 1.0
    out[..., i, i] = c
    out[..., j, j] = c
    out[..., i, j] = -s
    out[..., j, i] = s
    return out


def Rx(a: ArrayLike) -> F64:
    """Rotation about x, ``[[1,0,0],[0,ca,−sa],[0,sa,ca]]`` (Tz4 of eq. 2.5, its printed typo fixed)."""
    return _rot(a, 0)


def Ry(a: ArrayLike) -> F64:
    """Rotation about y, ``[[ca,0,sa],[0,1,0],[−sa,0,ca]]`` (Tz5 of eq. 2.5)."""
    return _rot(a, 1)


def Rz(a: ArrayLike) -> F64:
    """Rotation about z, ``[[ca,−sa,0],[sa,ca,0],[0,0,1]]`` (Tz6 of eq. 2.7, its printed typo fixed)."""
    return _rot(a, 2)


def _turn(R: F64, a: ArrayLike, i: int, j: int) -> F64:
    """R times a rotation by ``a`` that turns column i towards column j:
    col_i′ = col_i cos a + col_j sin a, col_j′ = col_j cos a − col_i sin a, the third unchanged."""
    a = np.asarray(a, dtype=np.float64)
    c, s = np.cos(a)[..., None], np.sin(a)[..., None]
    ci, cj = R[..., :, i], R[..., :, j]
    col_i = ci * c + cj * s
    out = np.empty((*col_i.shape, 3))  # the columns written in place: one sample's call is op-bound
    out[..., i] = col_i
    out[..., j] = cj * c - ci * s
    out[..., 3 - i - j] = R[..., :, 3 - i - j]
    return out


def compose_z(R: F64, a: ArrayLike) -> F64:
    """``R Rz(a)`` by columns: x′ = x cos a + y sin a, y′ = y cos a − x sin a, z′ = z.

    Args:
        R: (..., 3, 3) rotations (columns x, y, z).
        a: angles broadcastable to ``R.shape[:-2]`` [rad].
    """
    return _turn(R, a, 0, 1)


def compose_y(R: F64, a: ArrayLike) -> F64:
    """``R Ry(a)`` by columns: z′ = z cos a + x sin a, x′ = x cos a − z sin a, y′ = y.

    Args:
        R: (..., 3, 3) rotations (columns x, y, z).
        a: angles broadcastable to ``R.shape[:-2]`` [rad].
    """
    return _turn(R, a, 2, 0)


def module_R(psi: ArrayLike, theta: ArrayLike, phi: ArrayLike) -> F64:
    """Module → world rotation ``R_cj^0 = Rx(ψ) Ry(θ) Rz(φ)`` (eq. 2.8).

    Args:
        psi, theta, phi: module Euler angles (x–y′–z″), broadcastable [rad].

    Returns:
        (*S, 3, 3) rotation, S the broadcast shape of the angles.
    """
    psi, theta, phi = np.broadcast_arrays(*(np.asarray(x, dtype=np.float64) for x in (psi, theta, phi)))
    cps, sps = np.cos(psi), np.sin(psi)
    cth, sth = np.cos(theta), np.sin(theta)
    cph, sph = np.cos(phi), np.sin(phi)
    out = np.empty((*psi.shape, 3, 3))
    # fmt: off  (eq. 2.8, multiplied out)
    out[..., 0, 0] = cth * cph
    out[..., 0, 1] = -cth * sph
    out[..., 0, 2] = sth
    out[..., 1, 0] = cps * sph + sps * sth * cph
    out[..., 1, 1] = cps * cph - sps * sth * sph
    out[..., 1, 2] = -sps * cth
    out[..., 2, 0] = sps * sph - cps * sth * cph
    out[..., 2, 1] = sps * cph + cps * sth * sph
    out[..., 2, 2] = cps * cth
    # fmt: on
    return out


def module_euler(R: ArrayLike) -> F64:
    """Inverse of :func:`module_R`: (ψ, θ, φ) with θ ∈ [−π/2, π/2] (cθ ≥ 0), via atan2.

    ψ = atan2(−R23, R33), θ = atan2(R13, √(R11² + R12²)), φ = atan2(−R12, R11).
    At cθ = 0 (gimbal lock) ψ + φ (or ψ − φ) is determined only; φ is then returned as 0.

    Args:
        R: (..., 3, 3) rotation matrices.

    Returns:
        (..., 3) angles (ψ, θ, φ) [rad].

    Raises:
        ShapeError: R not (..., 3, 3) or not finite.
    """
    R = as_array(R, 'R')
    check_shape(R, (3, 3), 'R')
    check_finite(R, 'R')
    cth = np.hypot(R[..., 0, 0], R[..., 0, 1])
    theta = np.arctan2(R[..., 0, 2], cth)
    lock = cth < 1e-12
    psi = np.where(lock, np.arctan2(R[..., 2, 1], R[..., 1, 1]), np.arctan2(-R[..., 1, 2], R[..., 2, 2]))
    phi = np.where(lock, 0.0, np.arctan2(-R[..., 0, 1], R[..., 0, 0]))
    return np.stack([psi, theta, phi], axis=-1)


def euler_rate_matrix(euler: ArrayLike) -> F64:
    """World-axes map ``Ω = E(ψ, θ) [ψ̇, θ̇, φ̇]ᵀ`` (eqs. 3.3–3.9).

    ``E = [[1, 0, sθ], [0, cψ, −sψcθ], [0, sψ, cψcθ]]``, singular at cθ = 0.

    Args:
        euler: (..., 3) module angles (ψ, θ, φ) [rad].

    Returns:
        (..., 3, 3) matrix E.
    """
    euler = np.asarray(euler, dtype=np.float64)
    psi, theta = euler[..., 0], euler[..., 1]
    cps, sps, cth, sth = np.cos(psi), np.sin(psi), np.cos(theta), np.sin(theta)
    out = np.zeros((*euler.shape[:-1], 3, 3))
    out[..., 0, 0] = 1.0
    out[..., 0, 2] = sth
    out[..., 1, 1] = cps
    out[..., 1, 2] = -sps * cth
    out[..., 2, 1] = sps
    out[..., 2, 2] = cps * cth
    return out


def euler_to_omega(euler: ArrayLike, euler_dot: ArrayLike) -> F64:
    """Module angular velocity in world axes from Euler rates (eqs. 3.3–3.9): (..., 3) → (..., 3)."""
    E = euler_rate_matrix(euler)
    omega: F64 = np.einsum('...ij,...j->...i', E, np.asarray(euler_dot, dtype=np.float64))
    return omega


def euler_to_alpha(euler: ArrayLike, euler_dot: ArrayLike, euler_ddot: ArrayLike) -> F64:
    """Module angular acceleration in world axes (eqs. 3.3–3.9).

    ``α = ψ̈ e1 + θ̈ j_A + φ̈ k_B + ω_ψ × ω_θ + (ω_ψ + ω_θ) × ω_φ`` with ``j_A = Rx(ψ) e2``,
    ``k_B = Rx(ψ) Ry(θ) e3`` (identical to d/dt of :func:`euler_to_omega`).

    Args:
        euler, euler_dot, euler_ddot: (..., 3) angles, rates and accelerations.

    Returns:
        (..., 3) α [rad/s²].
    """
    euler = np.asarray(euler, dtype=np.float64)
    ed = np.asarray(euler_dot, dtype=np.float64)
    edd = np.asarray(euler_ddot, dtype=np.float64)
    E = euler_rate_matrix(euler)
    e1, jA, kB = E[..., :, 0], E[..., :, 1], E[..., :, 2]
    w_psi = ed[..., 0:1] * e1
    w_th = ed[..., 1:2] * jA
    w_ph = ed[..., 2:3] * kB
    alpha: F64 = np.einsum('...ij,...j->...i', E, edd) + cross(w_psi, w_th) + cross(w_psi + w_th, w_ph)
    return alpha


def omega_to_euler_rates(euler: ArrayLike, omega: ArrayLike) -> F64:
    """Inverse of :func:`euler_to_omega`: Euler rates from world angular velocity (singular at cθ = 0)."""
    E = euler_rate_matrix(euler)
    return cast(F64, np.linalg.solve(E, np.asarray(omega, dtype=np.float64)[..., None])[..., 0])


# ---------------------------------------------------------------------------- module state
class ModuleState(NamedTuple):
    """Pose of both modules at one or N samples (world axes, z up).

    Attributes:
        x_c: (..., 2, 3) CG positions of modules 1, 2 (origins of c1, c2) [m].
        R: (..., 2, 3, 3) rotations ``R_cj^0`` (module → world).
    """

    x_c: F64
    R: F64


class ModuleTwist(NamedTuple):
    """Velocity of both modules, world axes.

    Attributes:
        v_c: (..., 2, 3) CG velocities ``(ẋ_cj, ẏ_cj, ż_cj)`` [m/s].
        omega: (..., 2, 3) angular velocities ``Ω_j`` [rad/s].
    """

    v_c: F64
    omega: F64


class ModuleAccel(NamedTuple):
    """Acceleration of both modules, world axes.

    Attributes:
        a_c: (..., 2, 3) CG accelerations ``a_Gj`` [m/s²].
        alpha: (..., 2, 3) angular accelerations ``α_j`` [rad/s²].
    """

    a_c: F64
    alpha: F64


def module_state(x_c: ArrayLike, euler: ArrayLike) -> ModuleState:
    """ModuleState from CG positions (..., 2, 3) and Euler angles (ψ, θ, φ) (..., 2, 3) (eq. 2.8)."""
    x_c = as_array(x_c, 'x_c')
    euler = as_array(euler, 'euler')
    check_shape(x_c, (2, 3), 'x_c')
    check_shape(euler, (2, 3), 'euler')
    return ModuleState(x_c=x_c, R=module_R(euler[..., 0], euler[..., 1], euler[..., 2]))


def module_twist(euler: ArrayLike, euler_dot: ArrayLike, v_c: ArrayLike) -> ModuleTwist:
    """ModuleTwist from Euler angles/rates (..., 2, 3) as in the thesis (eqs. 3.3–3.9) and CG velocities."""
    euler_dot = as_array(euler_dot, 'euler_dot')
    check_shape(euler_dot, (2, 3), 'euler_dot')
    return ModuleTwist(v_c=as_array(v_c, 'v_c'), omega=euler_to_omega(euler, euler_dot))


def module_accel(euler: ArrayLike, euler_dot: ArrayLike, euler_ddot: ArrayLike, a_c: ArrayLike) -> ModuleAccel:
    """ModuleAccel from Euler angles, rates and accelerations (..., 2, 3) and CG accelerations."""
    euler_ddot = as_array(euler_ddot, 'euler_ddot')
    check_shape(euler_ddot, (2, 3), 'euler_ddot')
    return ModuleAccel(a_c=as_array(a_c, 'a_c'), alpha=euler_to_alpha(euler, euler_dot, euler_ddot))


def check_module_state(module_states: ModuleState, lead: tuple[int, ...] | None = None) -> ModuleState:
    """Validate a ModuleState: shapes (..., 2, 3) / (..., 2, 3, 3), finite, R orthonormal.

    Args:
        module_states: the poses to check.
        lead: required leading (time) shape, e.g. that of the feet; None accepts any.

    Returns:
        The ModuleState with float64 arrays.

    Raises:
        ShapeError: wrong shape, leading shape different from ``lead``, NaN/inf, or R not a rotation.
    """
    x_c = as_array(module_states.x_c, 'module_states.x_c')
    R = as_array(module_states.R, 'module_states.R')
    check_shape(x_c, (2, 3), 'module_states.x_c')
    check_shape(R, (2, 3, 3), 'module_states.R')
    if lead is not None and (x_c.shape[:-2] != lead or R.shape[:-3] != lead):
        msg = (f'module_states: leading shape {x_c.shape[:-2]} / {R.shape[:-3]} does not match the '
               f'feet leading shape {lead}; hint: one sample has no leading axis, N samples have (N, ...)')
        raise ShapeError(msg)
    check_finite(x_c, 'module_states.x_c')
    check_finite(R, 'module_states.R')
    err = np.abs(np.swapaxes(R, -1, -2) @ R - np.eye(3))
    if not (err <= 1e-9).all():
        index = tuple(int(i) for i in np.argwhere(err > 1e-9)[0][:-2])
        msg = f'module_states.R: not a rotation matrix at index {index} (|RᵀR − I| > 1e-9)'
        raise ShapeError(msg)
    return ModuleState(x_c=x_c, R=R)
