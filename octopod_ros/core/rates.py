"""Joint rates and accelerations of the 8 legs by exact implicit differentiation (spec octopod §3.2).

Not a transcription of Appendix C (Q13): every step of the position solution (§2) is differentiated
in closed form — type T (``A cθ + B sθ + C = 0``: θ2, θ19, θ6), type P (``θ = atan2(B, A) + offset``:
θ21, θ12), the angle closure (θ9), and the spherical joint from ``E_s q̇_s = −R_12ᵀ Ω_7`` (§3.2
"alternative", singular at cθ16 = 0). The coefficients A, B, C are propagated with second-order
jets (value, first and second time derivative), i.e. exact forward-mode differentiation.

# code        thesis            meaning                                         unit    shape
# foot_vel    ḋ_x0i..           world foot velocity (0 for stance)              m/s     (N, 8, 3)
# foot_acc    d̈_x0i..           world foot acceleration                         m/s²    (N, 8, 3)
# theta_dot   θ̇_ki              joint rates, IK_ORDER                           rad/s   (N, 8, 9)
# theta_ddot  θ̈_ki              joint accelerations, IK_ORDER                   rad/s²  (N, 8, 9)
# module_twists   ModuleTwist   (v_c, Ω) world axes (frames.module_twist from Euler rates)
# module_accs     ModuleAccel   (a_c, α) world axes (frames.module_accel from Euler accelerations)
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .frames import ModuleAccel, ModuleTwist
from .ik import LegIK
from .params import OctopodParams

F64 = NDArray[np.float64]


class LegRates(NamedTuple):
    """Rates and accelerations of all legs (IK_ORDER on the last axis).

    Attributes:
        theta_dot: (..., 8, 9) [rad/s].
        theta_ddot: (..., 8, 9) [rad/s²].
    """

    theta_dot: F64
    theta_ddot: F64


def leg_rates(params: OctopodParams, ik: LegIK, module_twists: ModuleTwist, foot_vel: ArrayLike) -> F64:
    """Joint rates θ̇ (..., 8, 9) from the module twists and world foot velocities (spec §3.2).

    Args:
        params: robot description.
        ik: position solution (:func:`leg_ik`) of the same samples.
        module_twists: v_c (..., 2, 3) and omega (..., 2, 3), world axes.
        foot_vel: (..., 8, 3) world foot velocities.

    Raises:
        ShapeError: shapes do not match ``ik`` or NaN/inf.
        SingularityError: a denominator of §3.1 (V1, V11, V22, V55, V58 or cθ16) vanishes.
    """
    raise NotImplementedError


def leg_accelerations(
    params: OctopodParams,
    ik: LegIK,
    module_twists: ModuleTwist,
    foot_vel: ArrayLike,
    module_accs: ModuleAccel,
    foot_acc: ArrayLike,
) -> F64:
    """Joint accelerations θ̈ (..., 8, 9) (spec §3.2, second derivatives of the same steps).

    Args: as :func:`leg_rates`, plus ``module_accs`` a_c (..., 2, 3), alpha (..., 2, 3) (world)
        and ``foot_acc`` (..., 8, 3).
    """
    raise NotImplementedError


def leg_rates_accelerations(
    params: OctopodParams,
    ik: LegIK,
    module_twists: ModuleTwist,
    foot_vel: ArrayLike,
    module_accs: ModuleAccel,
    foot_acc: ArrayLike,
) -> LegRates:
    """θ̇ and θ̈ in one pass (cheaper than calling both functions)."""
    raise NotImplementedError
