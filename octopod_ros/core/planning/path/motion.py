"""The planned body motion of both modules, as records, and the checks every planned motion passes.

:class:`ModuleMotion` (one module) and :class:`BodyMotion` (both, on a module axis) are what
:class:`~.body_path.BodyPath` returns; :func:`module_motion` derives Ω and α from R, Ṙ, R̈
(``Ω× = Ṙ Rᵀ``, ``α = vee(skew(R̈ Rᵀ))``); :func:`check_motion_finite` refuses a motion holding
inf or NaN (docs/decisions/octopod-planning-bounded-expressions.md) and :func:`check_gimbal` an
Euler pitch of ±90° (docs/decisions/octopod-planning-module1-frame.md).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from closed_chain_sim.core.errors import ParameterError, SingularityError
from closed_chain_sim.core.types import F64

from .moving_frame import vee


class ModuleMotion(NamedTuple):
    """Motion of one module at N samples (world axes). Shapes for N samples."""

    gamma: F64  # (N,) curve parameter of the CG
    gamma_d: F64  # (N,) γ̇ [1/s]
    gamma_dd: F64  # (N,) γ̈ [1/s²]
    x: F64  # (N, 3) CG [m]
    v: F64  # (N, 3) [m/s]
    a: F64  # (N, 3) [m/s²]
    R: F64  # (N, 3, 3) module → world
    R_d: F64  # (N, 3, 3) Ṙ [1/s]
    R_dd: F64  # (N, 3, 3) R̈ [1/s²]
    omega: F64  # (N, 3) Ω [rad/s]
    alpha: F64  # (N, 3) α [rad/s²]


class BodyMotion(NamedTuple):
    """Both modules at N samples (module axis 1: index 0 = module 1, 1 = module 2)."""

    t: F64  # (N,) [s]
    s: F64  # (N,) arc length of module 1's CG path from γ0 [m]
    s_d: F64  # (N,) ṡ [m/s]
    s_dd: F64  # (N,) s̈ [m/s²]
    gamma: F64  # (N, 2) [—]
    gamma_d: F64  # (N, 2) [1/s]
    gamma_dd: F64  # (N, 2) [1/s²]
    x: F64  # (N, 2, 3) CGs [m]
    v: F64  # (N, 2, 3) [m/s]
    a: F64  # (N, 2, 3) [m/s²]
    R: F64  # (N, 2, 3, 3) R_cj^0
    omega: F64  # (N, 2, 3) [rad/s]
    alpha: F64  # (N, 2, 3) [rad/s²]
    euler: F64  # (N, 2, 3) (ψ, θ, φ) [rad], unwrapped along the time axis
    euler_d: F64  # (N, 2, 3) [rad/s]
    euler_dd: F64  # (N, 2, 3) [rad/s²]
    p_s: F64  # (N, 3) spherical joint [m]


def first_not_finite(values: dict[str, F64]) -> tuple[str, int, str] | None:
    """First (name, leading index, problem) of a non-finite value in ``values`` (arrays (N, ...)), or None."""
    for name, value in values.items():
        v = np.asarray(value, dtype=np.float64).reshape(np.shape(value)[0], -1)
        bad = ~np.isfinite(v)
        if np.any(bad):
            k = int(np.argmax(bad.any(axis=1)))
            problem = 'grows beyond float range' if np.any(np.isinf(v[k])) else 'is undefined (NaN)'
            return name, k, problem
    return None


def check_motion_finite(where: str, values: dict[str, F64], gamma: F64, t: F64 | None = None) -> None:
    """Refuse a planned motion holding inf or NaN: the planner never hands one on.

    Args:
        where: the curve and surface, for the message.
        values: arrays with the sample axis first, by name (``t`` is skipped).
        gamma: (N,) curve parameter of module 1 per sample, t: (N,) times [s] (or None).

    Raises:
        ParameterError: naming the quantity, the sample, its time and γ.
    """
    bad = first_not_finite({k: v for k, v in values.items() if k != 't'})
    if bad is not None:
        name, k, problem = bad
        at = f't={t[k]:.6g} s, ' if t is not None and np.isfinite(t[k]) else ''
        msg = (f'{where}: the planned {name} {problem} at sample {k} ({at}gamma={gamma[k]:.6g}); '
               f'a derivative of the curve or the surface overflows there '
               f'(docs/decisions/octopod-planning-bounded-expressions.md)')
        raise ParameterError(msg)


def check_gimbal(euler: F64) -> None:
    cth = np.cos(euler[..., 1])
    if np.any(np.abs(cth) < 1e-6):
        index = tuple(int(i) for i in np.argwhere(np.abs(cth) < 1e-6)[0])
        msg = (f'module Euler pitch theta = ±90 deg at (sample, module) {index}: Euler rates undefined '
               f'(docs/decisions/octopod-planning-module1-frame.md)')
        raise SingularityError(msg)


def module_motion(g: F64, gd: F64, gdd: F64, x: F64, v: F64, a: F64,
                   R: F64, Rd: F64, Rdd: F64) -> ModuleMotion:
    Rt = np.swapaxes(R, -1, -2)
    omega = vee(Rd @ Rt)
    alpha = vee(Rdd @ Rt)  # d/dt(Ṙ Rᵀ) = R̈ Rᵀ + Ṙ Ṙᵀ; the second term is symmetric
    return ModuleMotion(g, gd, gdd, x, v, a, R, Rd, Rdd, omega, alpha)

