"""Semi-elliptical tool-point trajectory with a quintic time scaling (García Gálvez 2008, §5.2.1).

Parameters and time scaling are assumptions the thesis leaves open (docs/decisions/diamond-trajectory-sets.md).

# code     thesis / [A]    meaning                                                 unit   shape
# x_c,y_c  —               ellipse centre (the chord's midpoint)                   m      ()
# a, b     —               horizontal / vertical semi-axes                         m      ()
# sigma    σ               −1: arch away from the base (down), +1: towards it (up) 1      ()
# T        T               duration (thesis: 0–3 s)                                s      ()
# s,sd,sdd s, ṡ, s̈         quintic profile 10τ³ − 15τ⁴ + 6τ⁵, τ = t/T              1, 1/s, 1/s²  (N,)
# phi      φ               ellipse angle: π s (right→left, case 1) or π (1 − s)    rad    (N,)
# q,qd,qdd q, q̇, q̈         tool point and derivatives                              m, m/s, m/s²  (N, 2)

x = x_c + a cos φ,  y = y_c + σ b sin φ  [A] (the thesis names a semi-ellipse without its parameters).
Case 1 (Fig. 5.6, 5.9) runs right to left, case 2 left to right; case 2 is the time reversal of
case 1: q_LR(t) = q_RL(T − t).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from closed_chain_sim.core.errors import ParameterError, SingularityError, UnreachableError
from closed_chain_sim.core.quintic import quintic_profile
from closed_chain_sim.core.types import F64
from closed_chain_sim.core.validate import as_array, check_finite

from .kinematics import ik_position, singularity_margins
from .params import DiamondParams

__all__ = [
    'DIRECTIONS',
    'TRAJECTORY_SETS',
    'ReferencePoint',
    'SemiEllipse',
    'TrajectoryMargins',
    'TrajectorySet',
    'semi_ellipse',
    'trajectory_set',
    'validate_trajectory',
]

DIRECTIONS: tuple[str, str] = ('right_to_left', 'left_to_right')  # case 1, case 2 (thesis §5.3, Figs. 5.9–5.10)


@dataclass(frozen=True, slots=True)
class TrajectorySet:
    """Semi-ellipse parameters ([A]: not given in the thesis; docs/decisions/diamond-trajectory-sets.md)."""

    x_c: float    # centre x [m]
    y_c: float    # centre y [m]
    a: float      # horizontal semi-axis [m], > 0
    b: float      # vertical semi-axis [m], >= 0
    sigma: int    # -1 arch down (away from the base), +1 arch up
    T: float      # duration [s], > 0

    def __post_init__(self) -> None:
        """Validate; ParameterError names the field and the bound."""
        for name in ('x_c', 'y_c', 'a', 'b', 'T'):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
                msg = f'{name}: expected a finite real number, got {value!r}'
                raise ParameterError(msg)
            object.__setattr__(self, name, float(value))
        if not self.T > 0.0:
            msg = f'T: duration must be > 0 s, got {self.T!r}'
            raise ParameterError(msg)
        if not self.a > 0.0:
            msg = f'a: semi-axis must be > 0 m, got {self.a!r}'
            raise ParameterError(msg)
        if self.b < 0.0:
            msg = f'b: semi-axis must be >= 0 m, got {self.b!r}'
            raise ParameterError(msg)
        if self.sigma not in (-1, 1) or isinstance(self.sigma, bool):
            msg = f'sigma: expected -1 (arch down) or +1 (arch up), got {self.sigma!r}'
            raise ParameterError(msg)
        object.__setattr__(self, 'sigma', int(self.sigma))


TRAJECTORY_SETS: dict[str, TrajectorySet] = {
    # T1 "thesis-literal": 700 x 150 mm box, chord at y = -0.035 (the only band where x = ±0.35 is
    # reachable), arch down; close to the reach limits (docs/decisions/diamond-trajectory-sets.md).
    'T1': TrajectorySet(x_c=0.0, y_c=-0.035, a=0.35, b=0.15, sigma=-1, T=3.0),
    # T2 "well-conditioned default" for dynamics and control work: margins >= 0.848.
    'T2': TrajectorySet(x_c=0.0, y_c=-0.30, a=0.10, b=0.05, sigma=+1, T=3.0),
}


def trajectory_set(name: str) -> TrajectorySet:
    """Look up a named parameter set.

    Raises:
        ParameterError: unknown name (the valid names are listed).
    """
    try:
        return TRAJECTORY_SETS[name]
    except (KeyError, TypeError):
        msg = f'unknown trajectory set {name!r}; valid: {", ".join(sorted(TRAJECTORY_SETS))}'
        raise ParameterError(msg) from None


class ReferencePoint(NamedTuple):
    """Reference sample(s): leading shape of ``t`` (scalar t → q (2,))."""

    t: F64    # time [s]
    q: F64    # (..., 2) tool point [m]
    qd: F64   # (..., 2) [m/s]
    qdd: F64  # (..., 2) [m/s²]
    s: F64    # quintic parameter [1]
    sd: F64   # [1/s]
    sdd: F64  # [1/s²]


@dataclass(frozen=True, slots=True)
class SemiEllipse:
    """Rest-to-rest semi-ellipse, φ = π s(t/T) (right→left) or π (1 − s) (left→right).

    Build with :func:`semi_ellipse`. Times outside [0, T] hold the end points at rest.
    """

    tset: TrajectorySet
    direction: str = 'right_to_left'

    def __post_init__(self) -> None:
        """Check the direction name."""
        if self.direction not in DIRECTIONS:
            msg = f'unknown direction {self.direction!r}; valid: {", ".join(DIRECTIONS)}'
            raise ParameterError(msg)

    @property
    def duration(self) -> float:
        """Duration T [s]."""
        return self.tset.T

    def sample(self, t: F64 | float) -> ReferencePoint:
        """Reference at time(s) t (x, y of the semi-ellipse and their derivatives).

        Args:
            t: time [s], scalar or (N,).

        Returns:
            ReferencePoint with q, qd, qdd of shape (*t.shape, 2).

        Raises:
            ShapeError: t not finite.
        """
        t = as_array(t, 't')
        check_finite(t, 't')
        ts = self.tset
        prof = quintic_profile(t, ts.T)
        k = np.pi if self.direction == 'right_to_left' else -np.pi
        phi = np.pi * prof.s if self.direction == 'right_to_left' else np.pi * (1.0 - prof.s)
        phid, phidd = k * prof.sd, k * prof.sdd
        c, s = np.cos(phi), np.sin(phi)
        q = np.stack((ts.x_c + ts.a * c, ts.y_c + ts.sigma * ts.b * s), -1)
        qd = np.stack((-ts.a * s * phid, ts.sigma * ts.b * c * phid), -1)
        qdd = np.stack((-ts.a * (c * phid**2 + s * phidd), ts.sigma * ts.b * (-s * phid**2 + c * phidd)), -1)
        return ReferencePoint(t, q, qd, qdd, prof.s, prof.sd, prof.sdd)

    def at(self, t: F64 | float) -> ReferencePoint:
        """Alias of :meth:`sample` (the ``plan.at(t)`` spelling of the octopod plan)."""
        return self.sample(t)

    def time_grid(self, n_samples: int) -> F64:
        """``n_samples`` equally spaced times on [0, T], built from integer ns (DEVELOPERS.md, "Conventions")."""
        if n_samples < 2:
            msg = f'n_samples: expected >= 2, got {n_samples!r}'
            raise ParameterError(msg)
        T_ns = round(self.tset.T * 1e9)
        t_ns = np.arange(n_samples, dtype=np.int64) * T_ns // (n_samples - 1)
        return t_ns.astype(np.float64) * 1e-9


def semi_ellipse(tset: TrajectorySet | str, direction: str = 'right_to_left') -> SemiEllipse:
    """Build the semi-ellipse plan from a set (or its name) and a direction in :data:`DIRECTIONS`.

    Raises:
        ParameterError: unknown set name or direction.
    """
    if isinstance(tset, str):
        tset = trajectory_set(tset)
    return SemiEllipse(tset, direction)


class TrajectoryMargins(NamedTuple):
    """Worst singularity margins along a trajectory (docs/decisions/diamond-singularity-margin.md) and where they
    occur."""

    type1_min: float  # min over t of min(|sin(θ3 − θ2)|, |sin(θ5 − θ4)|)
    t_type1: float    # [s]
    type2_min: float  # min over t of |sin(θ5 − θ3)|
    t_type2: float    # [s]


def validate_trajectory(p: DiamondParams, traj: SemiEllipse, n_samples: int = 601) -> TrajectoryMargins:
    """Check reachability and singularity margins on a grid of ``n_samples`` times on [0, T].

    Returns:
        TrajectoryMargins (worst margins and their times).

    Raises:
        UnreachableError: a sample outside the workspace (time t and point named).
        SingularityError: a margin below ``p.singular_margin`` (time t and point named).
        BranchJumpError: the unwrapped angles jump between samples (grid too coarse).
    """
    t = traj.time_grid(n_samples)
    ref = traj.sample(t)
    try:
        ik = ik_position(p, ref.q, time_axis=True)
    except UnreachableError as err:
        k = err.index[0]
        x, y = ref.q[k]
        why = getattr(err, 'detail', str(err)).split(' m: ', 1)[-1]
        detail = f'trajectory at t = {t[k]:.6g} s, point (x, y) = ({x:.6g}, {y:.6g}) m: {why}'
        raise UnreachableError(err.where, index=err.index, ratio=err.ratio, detail=detail) from err
    type1, type2 = singularity_margins(p, ik)
    for kind, m in (('type I', type1), ('type II', type2)):
        k = int(np.argmin(m))
        if not m[k] >= p.singular_margin:
            x, y = ref.q[k]
            msg = (f'trajectory: {kind} singularity margin {m[k]:.6g} < singular_margin = '
                   f'{p.singular_margin:.6g} at t = {t[k]:.6g} s, point (x, y) = ({x:.6g}, {y:.6g}) m')
            raise SingularityError(msg)
    k1, k2 = int(np.argmin(type1)), int(np.argmin(type2))
    return TrajectoryMargins(float(type1[k1]), float(t[k1]), float(type2[k2]), float(t[k2]))
