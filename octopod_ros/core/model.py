"""The octopod model: every configuration-independent number, computed once from the description.

The split follows Pinocchio's model/data: :func:`build_model` turns a validated description
(:class:`~octopod_ros.core.params.OctopodParams`) into a frozen :class:`OctopodModel` once; the
per-sample algorithms (``leg_ik``, ``leg_rates_accelerations``, ``body_kinematics``,
``assemble_blocks``, …) take the model and arrays of samples, and return small records. Nothing is
cached behind the caller's back: whoever calls many samples builds the model once and passes it.
The algorithms also accept the description itself and build its model on the spot
(:func:`as_model`), which costs about a tenth of a millisecond per call.

# code         thesis (Silva Rico 2009)          meaning                                       unit  shape
# C1           C1i, eq. 2.20                     d22 − d5 (θ2 equation, typo of 2.20.b fixed)  m     (8,)
# C7_0         C7i without the angle terms       d7² + d13² + d18² + d20² − d10² (eq. 2.43)     m²    (8,)
# r_69 …       link vectors of §2.2, Table 2.1   joint-to-joint arms in the body frames         m     (8, 3)
# arm          r of Q(R, r), section 3.1         points of the 8 wrench transforms of a chain   m     (8, 8, 3)
# m, c, I      m_k, CG_k, I_CGk, section 3.3.2   masses, CGs, inertias of the 42 bodies          kg…   (42, …)
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TypeVar

import numpy as np
from numpy.typing import NDArray

from closed_chain_sim.core.errors import ParameterError
from closed_chain_sim.core.spatial import skew
from closed_chain_sim.core.types import F64, I64

from .params import LEG_MODULE, N_LEGS, LegArrays, OctopodParams

__all__ = ['WRENCH_TRANSFORMS', 'OctopodModel', 'as_model', 'build_model']

_T = TypeVar('_T', bound=np.generic)

WRENCH_TRANSFORMS: tuple[str, ...] = (
    'body 3i <- F_T34', 'body 3i <- F_T35', 'body 4i <- F_46', 'body 5i <- F_57',
    'body 6i <- F_67', 'body 7i <- F_57', 'body 7i <- F_07', 'module <- F_T13',
)
"""The 8 wrench transforms Q(R, r) of a chain, in the order of :attr:`OctopodModel.arm` (their
frames are listed in :mod:`octopod_ros.core.dynamics.newton_euler`)."""


@dataclass(frozen=True, slots=True, kw_only=True, eq=False)
class OctopodModel:
    """Configuration-independent numbers of one octopod description (arrays read-only).

    Attributes:
        params: the description the model was built from.
        geom: per-leg Table 2.1 columns and leg-body masses as (8, …) arrays (``params.geom``).
        leg_module: (8,) 0-based module of each leg (legs 1–4 on module 1).
        C1: (8,) ``d22 − d5``, the constant of the θ2 equation (eq. 2.20).
        C7_0: (8,) ``d7² + d13² + d18² + d20² − d10²``, the constant part of C7 (eq. 2.43).
        r_69: (8, 3) joint 6 → joint 9 in frame 6i, ``(d7, d8, 0)``.
        r_912: (8, 3) joint 9 → joint 12 in frame 9i, ``(d10, −d11, 0)``.
        r_1921: (8, 3) joint 19 → joint 21 in frame 19i, ``(d20, 0, 0)``.
        r_21f: (8, 3) joint 21 → foot tip in frame 12i, ``(d14, −d22, 0)``.
        r_s: (2, 3) the spherical joint in c1 and in c2, ``(∓L_s, 0, 0)``.
        arm: (8, 8, 3) point r of each wrench transform ``Q(R, r)`` of a chain
            (:data:`WRENCH_TRANSFORMS` order).
        S_arm: (8, 8, 3, 3) ``S(arm)``.
        arm_sign: (8,) sign with which each transform enters (−1: proximal body, +1: distal).
        m: (42,) masses of module 1, module 2, then legs 1..8 × bodies 3i..7i [kg].
        c: (42, 3) CGs in the body frames (modules: 0) [m].
        I: (42, 3, 3) inertias about the CGs (after the inertia-reference conversion) [kg m²].
        S_c: (42, 3, 3) ``S(c)``.
        S_s2: (3, 3) ``S(r_s2)``, the F_12 arm in c2.
        P0: (12, 6) constant part of the F_12 block: ``−Q(I, r_s1)`` on the rows of body 1.
        g: gravity [m/s²].
    """

    params: OctopodParams
    geom: LegArrays
    leg_module: I64
    C1: F64
    C7_0: F64
    r_69: F64
    r_912: F64
    r_1921: F64
    r_21f: F64
    r_s: F64
    arm: F64
    S_arm: F64
    arm_sign: F64
    m: F64
    c: F64
    I: F64
    S_c: F64
    S_s2: F64
    P0: F64
    g: float


def _readonly(arr: NDArray[_T]) -> NDArray[_T]:
    arr.setflags(write=False)
    return arr


def _wrench_transform(R: F64, r: F64) -> F64:
    """``Q(R, r) = [[R, 0], [S(r) R, R]]`` (Silva Rico 2009, section 3.1), batched over leading axes."""
    R = np.asarray(R, dtype=np.float64)
    r = np.broadcast_to(np.asarray(r, dtype=np.float64), (*R.shape[:-2], 3))
    out = np.zeros((*R.shape[:-2], 6, 6))
    out[..., :3, :3] = R
    out[..., 3:, 3:] = R
    out[..., 3:, :3] = skew(r) @ R
    return out


def build_model(params: OctopodParams) -> OctopodModel:
    """The :class:`OctopodModel` of a description (call once, pass the result to the algorithms).

    Raises:
        ParameterError: ``params`` is not an :class:`OctopodParams` (its own validation has run).
    """
    if not isinstance(params, OctopodParams):
        msg = f'params: expected OctopodParams, got {type(params).__name__}'
        raise ParameterError(msg)
    g = params.geom
    zero = np.zeros(N_LEGS)

    def vectors(x: F64, y: F64, z: F64) -> F64:
        return np.stack([x, y, z], axis=-1)

    r_69 = vectors(g.d7, g.d8, zero)
    r_912 = vectors(g.d10, -g.d11, zero)
    r_1921 = vectors(g.d20, zero, zero)
    r_21f = vectors(g.d14, -g.d22, zero)
    r_s = params.r_s
    # the 8 wrench transforms of a chain (newton_euler module docstring): their points
    arm = np.stack([g.r_5, g.r_19, r_69, r_1921, r_912, vectors(g.d13, g.d22, zero),
                    vectors(g.d13 + g.d14, zero, zero), g.r_h], axis=1)
    c = np.concatenate([np.zeros((2, 3)), g.c.reshape(-1, 3)])
    P1 = -_wrench_transform(np.eye(3), r_s[0])
    ro = _readonly
    return OctopodModel(
        params=params, geom=g, g=float(params.g), leg_module=ro(np.array(LEG_MODULE, dtype=np.int64)),
        C1=ro(g.d22 - g.d5), C7_0=ro(g.d7**2 + g.d13**2 + g.d18**2 + g.d20**2 - g.d10**2),
        r_69=ro(r_69), r_912=ro(r_912), r_1921=ro(r_1921), r_21f=ro(r_21f), r_s=ro(r_s),
        arm=ro(arm), S_arm=ro(skew(arm)), arm_sign=ro(np.array([-1.0, -1.0, -1.0, -1.0, -1.0, 1.0, 1.0, -1.0])),
        m=ro(np.concatenate([params.module_mass(), g.m.reshape(-1)])), c=ro(c),
        I=ro(np.concatenate([params.module_inertia(), g.I_cg.reshape(-1, 3, 3)])), S_c=ro(skew(c)),
        S_s2=ro(skew(r_s[1])), P0=ro(np.concatenate([P1, np.zeros((6, 6))])),
    )


def as_model(robot: OctopodModel | OctopodParams) -> OctopodModel:
    """``robot`` itself if it is a model, else the model of the description (built on each call).

    Raises:
        ParameterError: neither a model nor a description.
    """
    if isinstance(robot, OctopodModel):
        return robot
    return build_model(robot)
