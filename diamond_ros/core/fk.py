"""Diamond robot forward kinematics, singularity margins and joint positions for drawing [D].

García Gálvez 2008 defines the forward kinematics in words only (§3.1–3.2) and carries out no
singularity analysis (§3.3 of the spec): both are derived here (docs/decisions/diamond-assembly-branch.md–2.12).

# code     thesis   meaning                                                  unit  shape
# theta    θ2..θ5   absolute bar angles                                      rad   (..., 4)
# Delta_L  Δ_L      sin(θ3 − θ2), type I left (loop stretched or folded)     1     (...)
# Delta_R  Δ_R      sin(θ5 − θ4), type I right                               1     (...)
# Delta_P  —        sin(θ5 − θ3), type II (distal bars parallel, det J24 = 0) 1    (...)
"""

from __future__ import annotations

import numpy as np

from closed_chain_sim.core.errors import ShapeError, SingularityError, UnreachableError
from closed_chain_sim.core.types import F64
from closed_chain_sim.core.validate import as_array, check_finite

from .ik import DiamondIK, e
from .params import DiamondParams

__all__ = ['check_configuration', 'forward_kinematics', 'joint_points', 'singularity_margins']


def forward_kinematics(p: DiamondParams, theta2: F64, theta4: F64, *, assembly: int = -1) -> F64:
    """Tool point from the actuated angles by circle intersection [D] (docs/decisions/diamond-assembly-branch.md).

    P3 lies on the circle (E_L, x3) and on (E_R − (2 x6, 0), x5). Of the two intersections the one
    with sign((c2 − c1) × (P3 − c1)) = ``assembly`` is taken; this cross product equals
    x3 x5 sin(θ5 − θ3), negative throughout the diamond mode (``assembly = −1``, default).

    Args:
        p: robot description.
        theta2, theta4: actuated angles [rad], broadcastable arrays (e.g. (N,)) or floats.
        assembly: −1 (diamond mode) or +1 (the other closure of the distal bars).

    Returns:
        q (..., 2) [m].

    Raises:
        ShapeError: non-finite input or ``assembly`` not ±1.
        UnreachableError: the circles do not intersect (names the sample and the distance).
    """
    if assembly not in (-1, 1):
        msg = f'assembly: expected -1 or +1, got {assembly!r}'
        raise ShapeError(msg)
    t2, t4 = np.broadcast_arrays(as_array(theta2, 'theta2'), as_array(theta4, 'theta4'))
    check_finite(t2, 'theta2')
    check_finite(t4, 'theta4')
    c1 = np.stack((-p.x1 + p.x2 * np.cos(t2), p.x2 * np.sin(t2)), -1)
    c2 = np.stack((p.x1 + p.x4 * np.cos(t4) - 2.0 * p.x6, p.x4 * np.sin(t4)), -1)
    dvec = c2 - c1
    d = np.hypot(dvec[..., 0], dvec[..., 1])
    r1, r2 = p.x3, p.x5
    bad = ~((d <= r1 + r2) & (d >= abs(r1 - r2)) & (d > 0.0))
    if np.any(bad):
        index = tuple(int(i) for i in np.argwhere(bad)[0])
        detail = (f'theta2, theta4 = ({float(t2[index]):.6g}, {float(t4[index]):.6g}) rad: elbow distance '
                  f'{float(d[index]):.6g} m outside [{abs(r1 - r2):.6g}, {r1 + r2:.6g}] m')
        ratio = float(d[index] / (r1 + r2)) if d[index] > r1 + r2 else float(abs(r1 - r2) / max(d[index], 1e-300))
        raise UnreachableError('forward kinematics (circle intersection)', index=index, ratio=ratio, detail=detail)
    a = (r1**2 - r2**2 + d**2) / (2.0 * d)
    h = np.sqrt(np.maximum(r1**2 - a**2, 0.0))
    ex = dvec / d[..., None]
    eperp = np.stack((-ex[..., 1], ex[..., 0]), -1)  # CCW normal: ex × eperp = +1
    P3 = c1 + a[..., None] * ex + (assembly * h)[..., None] * eperp
    return np.stack((P3[..., 0] + p.x6, P3[..., 1] - p.y6 - p.yp), -1)


def singularity_margins(p: DiamondParams, ik: DiamondIK) -> tuple[F64, F64]:
    """Singularity margins [D] (docs/decisions/diamond-singularity-margin.md).

    Returns:
        (type1, type2): ``min(|sin(θ3 − θ2)|, |sin(θ5 − θ4)|)`` (inverse / workspace-boundary
        singularity, a loop stretched or folded) and ``|sin(θ5 − θ3)|`` (direct singularity,
        distal bars parallel, det J24 = 0); each of the leading shape of ``ik``.
    """
    del p  # the margins depend on the angles only; p keeps the signature of the other functions
    th = ik.theta
    type1 = np.minimum(np.abs(np.sin(th[..., 1] - th[..., 0])), np.abs(np.sin(th[..., 3] - th[..., 2])))
    type2 = np.abs(np.sin(th[..., 3] - th[..., 1]))
    return type1, type2


def check_configuration(p: DiamondParams, ik: DiamondIK, where: str = 'diamond') -> tuple[F64, F64]:
    """Raise if any sample is within ``p.singular_margin`` of a singularity.

    The margin policy: docs/decisions/diamond-singularity-margin.md.

    Returns:
        (type1, type2) margins, as :func:`singularity_margins`.

    Raises:
        SingularityError: the first offending sample, its margins and the bound are named.
    """
    type1, type2 = singularity_margins(p, ik)
    for kind, m in (('type I (loop stretched/folded)', type1), ('type II (distal bars parallel)', type2)):
        bad = ~(m >= p.singular_margin)
        if np.any(bad):
            index = tuple(int(i) for i in np.argwhere(bad)[0])
            deg = np.degrees(ik.theta[index])
            msg = (f'{where}: {kind} singularity at sample {index}: |sin| = {float(m[index]):.6g} '
                   f'< singular_margin = {p.singular_margin:.6g} (theta = '
                   f'{np.array2string(deg, precision=3)} deg)')
            raise SingularityError(msg)
    return type1, type2


def joint_points(p: DiamondParams, ik: DiamondIK, *, x0: float = 0.03, x8: float = 0.02,
                 beta0: float = np.radians(141.68)) -> dict[str, F64]:
    """World positions of every joint, for drawing (thesis §3.3, (T3.1)–(T3.3)).

    x0 and x8 are cosmetic: the thesis does not give them (docs/decisions/diamond-drawing-offsets.md).

    Keys: 'O2', 'O4' base pivots; 'E_L', 'E_R' elbows; 'P3', 'P5' end-effector joints; 'P6'
    end-effector centre; 'tool'; auxiliary structure 'O9' (= O2 + R0), 'E9' (= E_L + R0),
    'E7' (= E_L + R'_8), 'P7' (= P3 + R'_8), with R0 = x0 e(β0), R'_8 = (0, −x8).
    Each value has shape (..., 2) [m].
    """
    th = ik.theta
    lead = th.shape[:-1]
    ev = e(th)
    O2 = np.broadcast_to(np.array([-p.x1, 0.0]), (*lead, 2))
    O4 = np.broadcast_to(np.array([p.x1, 0.0]), (*lead, 2))
    E_L = O2 + p.x2 * ev[..., 0, :]
    E_R = O4 + p.x4 * ev[..., 2, :]
    P3 = E_L + p.x3 * ev[..., 1, :]
    P5 = E_R + p.x5 * ev[..., 3, :]
    P6 = P3 + np.array([p.x6, -p.y6])
    R0 = x0 * np.array([np.cos(beta0), np.sin(beta0)])
    R8 = np.array([0.0, -x8])
    return {'O2': O2, 'O4': O4, 'E_L': E_L, 'E_R': E_R, 'P3': P3, 'P5': P5, 'P6': P6,
            'tool': P6 + np.array([0.0, -p.yp]), 'O9': O2 + R0, 'E9': E_L + R0, 'E7': E_L + R8,
            'P7': P3 + R8}
