"""Fast path: the inverse kinematics of the controller's tick, only the angles it reads.

The readable form is :func:`~octopod_ros.core.kinematics.ik.leg_ik` (Silva Rico 2009, §2.2, eqs.
2.19–2.47): every joint angle, both roots of θ2, θ19 and θ6 for the continuity checks, the
workspace margins, the spherical joint's angles θ15..θ17 (eqs. 2.29–2.38) and the checks of its
inputs. The controller solves two samples per tick (the measured feet, and the swing legs'
planned feet from the measured module poses) and reads of the answer the angles θ2, θ19, θ21, θ6,
θ12, θ9, the foot in the module frame p and the module rotations — its rates are computed with
``spherical=False`` (:mod:`.controller`). This module solves the same equations in the same order
and with the same operations (the angles are bit-identical, tested) for those only [D]::

    p = R_cjᵀ (d0 − x_cj);  u, v, Z = p_x − d_x, p_y − d_y, p_z − d_z − d3 + d18
    θ2:  v cθ2 − u sθ2 + C1 = 0 (2.20–2.21)          X = u cθ2 + v sθ2 − d4
    θ19: −2 d20 X cθ19 + 2 d20 Z sθ19 + X² + Z² + d20² − d14² = 0 (2.26)
    θ21 = atan2(−(X sθ19 + Z cθ19), X cθ19 − Z sθ19 − d20) (2.28),  σ = θ19 + θ21
    θ6:  A7 cθ6 + B7 sθ6 + C7 = 0 (2.43);  θ12 = atan2(B8, A8) + σ (2.44);  θ9 = atan2(B9, A9) (2.47)

each ``A cθ + B sθ + C = 0`` taking the root ``atan2(B, A) + sign · arccos(−C/√(A² + B²))`` of
the description's branch. Where a foot is out of reach (|C| > √(A² + B²) beyond the readable
form's slack) it returns None and the caller calls the readable form, whose error names the leg,
the angle and the bound.

# code     meaning                                                    unit  shape
# theta    θ in IK order; θ15, θ16, θ17 are NaN (not computed)          rad   (..., 8, 9)
# p        foot in the module frame c_j                                m     (..., 8, 3)
"""

from __future__ import annotations

import numpy as np

from closed_chain_sim.core.spatial import rotate_back
from closed_chain_sim.core.trig import RATIO_TOL, wrap
from closed_chain_sim.core.types import F64

from ..kinematics.frames import ModuleState
from ..kinematics.ik import LegIK
from ..model import OctopodModel
from ..params import THETA2, THETA6, THETA9, THETA12, THETA19, THETA21

__all__ = ['controller_ik']


def _root(A: F64, B: F64, C: F64, sign: int) -> tuple[F64, F64]:
    """(root ``atan2(B, A) + sign · arccos(ratio)``, ratio = −C/√(A² + B²)) of ``A cθ + B sθ + C = 0``."""
    ratio = -C / np.hypot(A, B)
    return np.arctan2(B, A) + sign * np.arccos(np.minimum(np.maximum(ratio, -1.0), 1.0)), ratio


def controller_ik(model: OctopodModel, modules: ModuleState, feet: F64) -> LegIK | None:
    """The angles, p and R_c of ``leg_ik(model, modules, feet)`` (module docstring), or None where a
    foot is out of reach.

    Args:
        model: the robot model.
        modules: module poses (..., 2, 3), (..., 2, 3, 3), world axes (the controller's, checked).
        feet: (..., 8, 3) world foot tips.

    Returns:
        LegIK with ``theta`` (θ15..θ17 NaN), ``p``, ``X``, ``Z``, ``R_c`` and ``c16_sign`` (ones) set;
        ``R_12`` and ``margin`` are empty (shape (..., 0)): the record is for the controller only.
    """
    params, g, legs = model.params, model.geom, model.leg_module
    R_c = modules.R[..., legs, :, :]
    p = rotate_back(R_c, feet - modules.x_c[..., legs, :])
    u = p[..., 0] - g.d_x
    v = p[..., 1] - g.d_y
    Z = p[..., 2] - g.d_z - g.d3 + g.d18
    with np.errstate(divide='ignore', invalid='ignore'):  # out of reach is caught by the ratios
        q2, r2 = _root(v, -u, model.C1, params.theta2_root)
        X = u * np.cos(q2) + v * np.sin(q2) - g.d4
        q19, r19 = _root(-2.0 * g.d20 * X, 2.0 * g.d20 * Z, X * X + Z * Z + g.d20**2 - g.d14**2,
                         params.theta19_root)
        c19, s19 = np.cos(q19), np.sin(q19)
        q21 = np.arctan2(-(X * s19 + Z * c19), X * c19 - Z * s19 - g.d20)
        sigma = q19 + q21
        cs, ss = np.cos(sigma), np.sin(sigma)
        d7, d13, d18, d20 = g.d7, g.d13, g.d18, g.d20
        A7 = -2.0 * d7 * (d20 * c19 - d13 * cs)
        B7 = -2.0 * d7 * (d18 + d20 * s19 - d13 * ss)
        C7 = model.C7_0 - 2.0 * d13 * d20 * np.cos(q21) + 2.0 * d18 * d20 * s19 - 2.0 * d13 * d18 * ss
        q6, r6 = _root(A7, B7, C7, params.theta6_mode)
    worst = np.maximum(np.maximum(np.abs(r2), np.abs(r19)), np.abs(r6))  # NaN propagates
    if not (worst <= 1.0 + RATIO_TOL).all():  # NaN fails too
        return None
    c6, s6 = np.cos(q6), np.sin(q6)
    q12 = np.arctan2(-d18 - d20 * s19 + d7 * s6 + d13 * ss, d20 * c19 - d7 * c6 - d13 * cs) + sigma
    q9 = np.arctan2(d18 * c6 + d20 * np.sin(q19 - q6) - d13 * np.sin(sigma - q6),
                    -d7 + d20 * np.cos(q19 - q6) - d13 * np.cos(sigma - q6) + d18 * s6)
    theta = np.full((*q2.shape, 9), np.nan)
    theta[..., THETA2], theta[..., THETA19], theta[..., THETA21] = q2, q19, q21
    theta[..., THETA6], theta[..., THETA12], theta[..., THETA9] = q6, q12, q9
    empty = np.empty((*q2.shape[:-1], 0))
    return LegIK(theta=wrap(theta), p=p, X=X, Z=Z, R_c=R_c, R_12=empty, margin=empty,
                 c16_sign=np.ones(q2.shape))
