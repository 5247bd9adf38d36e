"""The controller's typed inputs: one tick of the plan and the measured state of the robot.

A node fills :class:`MeasuredState` from the plant's messages (module poses and twists, the 72
joint angles and rates) and :class:`Reference` from the plan's (module references, foot targets,
gait phase, the plan's IK); the library loop takes both from arrays (:func:`reference_at`).

# code        meaning                                                     unit      shape
# x, v, a     module CG position / velocity / acceleration, world axes   m…        (2, 3)
# R           module frames c1, c2 (module → world)                       —         (2, 3, 3)
# omega, alpha  module angular velocity / acceleration, world axes       rad/s…    (2, 3)
# feet_p/v/a  planned foot tips and derivatives, world axes               m…        (8, 3)
# stance      planned stance (gait phase)                                 —         (8,)
# swing_phase fraction of the planned swing elapsed (0 in stance)         —         (8,)
# normals     unit ground normals at the planned footholds                —         (8, 3)
# theta, theta_dot  the plan's IK and joint rates (IK order)              rad…      (8, 9)
# contact     feet the plant reports carrying force (its last report)     —         (8,)
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from closed_chain_sim.core.errors import ShapeError
from closed_chain_sim.core.types import F64
from closed_chain_sim.core.validate import checked_array

from ..kinematics.ik import LegIK
from ..kinematics.rates import LegRates
from ..planning.plan import Plan

__all__ = ['MeasuredState', 'Reference', 'check_measured', 'reference_at', 'swing_phase', 'swing_phase_at']


class Reference(NamedTuple):
    """One tick of the plan (fields in the module docstring's table); ``t_ns`` the tick [ns];
    ``swing_phase`` None: no swing phase known (the touchdown rules see no landing swing: no early
    touchdowns, no reach)."""

    t_ns: int
    x: F64
    v: F64
    a: F64
    R: F64
    omega: F64
    alpha: F64
    feet_p: F64
    feet_v: F64
    feet_a: F64
    stance: NDArray[np.bool_]
    normals: F64
    theta: F64
    theta_dot: F64
    swing_phase: F64 | None = None


class MeasuredState(NamedTuple):
    """The robot at one tick, as its sensors give it (world axes).

    Attributes:
        x, R: (2, 3) module CGs [m], (2, 3, 3) module frames.
        v, omega: (2, 3) CG velocities [m/s] and angular velocities [rad/s].
        theta, theta_dot: (8, 9) joint angles [rad] and rates [rad/s], IK order.
        contact: (8,) feet the plant reports carrying force (its last report), or None: no
            contact sensing (the plan's stance is taken as the feet down).
    """

    x: F64
    R: F64
    v: F64
    omega: F64
    theta: F64
    theta_dot: F64
    contact: NDArray[np.bool_] | None = None


_TAILS = {'x': (2, 3), 'R': (2, 3, 3), 'v': (2, 3), 'omega': (2, 3), 'theta': (8, 9), 'theta_dot': (8, 9)}
"""The shapes of the measured fields, in field order."""


def check_measured(state: MeasuredState) -> MeasuredState:
    """``state`` with every field a finite float64 array of its shape.

    Raises:
        ShapeError: a field of the wrong shape or not finite (named).
    """
    if not isinstance(state, MeasuredState):
        msg = f'measured state: expected a MeasuredState, got {type(state).__name__}'
        raise ShapeError(msg)
    values = state[:6]
    if all(type(v) is np.ndarray and v.dtype == np.float64 and v.shape == tail
           for v, tail in zip(values, _TAILS.values(), strict=True)) and np.isfinite(
            np.concatenate([v.reshape(-1) for v in values])).all():
        fields = dict(zip(_TAILS, values, strict=True))  # the usual case, in a few operations
    else:
        fields = {name: checked_array(getattr(state, name), tail, f'measured.{name}', lead=())
                  for name, tail in _TAILS.items()}
    contact = None
    if state.contact is not None:
        contact = np.asarray(state.contact)
        if contact.shape != (8,) or contact.dtype != np.bool_:
            msg = f'measured.contact: expected 8 booleans (one per foot), got {contact.dtype} of shape {contact.shape}'
            raise ShapeError(msg)
    return MeasuredState(**fields, contact=contact)


def swing_phase(stance: ArrayLike) -> F64:
    """(N, 8) fraction of each planned swing elapsed at every tick of a gait (N, 8): (j + 1) / L at
    the j-th tick (from 0) of a swing of L ticks, 0 in stance; a swing still open at the last tick
    counts to the end of the plan."""
    st = np.asarray(stance, dtype=bool)
    out = np.zeros(st.shape)
    for i in range(st.shape[1]):
        swing = np.concatenate([[False], ~st[:, i], [False]]).astype(np.int8)
        edges = np.diff(swing)
        for a, b in zip(np.flatnonzero(edges == 1), np.flatnonzero(edges == -1), strict=True):
            out[a:b, i] = np.arange(1, b - a + 1) / (b - a)
    return out


def swing_phase_at(stance: ArrayLike, k: int) -> F64:
    """(8,) row ``k`` of :func:`swing_phase` of a gait (N, 8), computed for that tick alone."""
    st = np.asarray(stance, dtype=bool)
    out = np.zeros(st.shape[1])
    for i in np.flatnonzero(~st[k]):
        before, after = np.flatnonzero(st[:k, i]), np.flatnonzero(st[k + 1:, i])
        a = int(before[-1]) + 1 if before.size else 0
        b = k + 1 + int(after[0]) if after.size else st.shape[0]
        out[i] = (k - a + 1) / (b - a)
    return out


def reference_at(plan: Plan, ik: LegIK, rates: LegRates, normals: ArrayLike, k: int,
                 phase: ArrayLike | None = None) -> Reference:
    """Tick ``k`` of a plan with its IK and rates (``walk_joints``), its ground normals (N, 8, 3)
    and its swing phases (N, 8) (:func:`swing_phase`; None: tick k's alone, :func:`swing_phase_at`)."""
    n = np.asarray(normals, dtype=np.float64)
    ph_k = swing_phase_at(plan.stance, k) if phase is None else np.asarray(phase, dtype=np.float64)[k]
    return Reference(t_ns=int(plan.t_ns[k]), x=plan.x[k], v=plan.v[k], a=plan.a[k], R=plan.R[k],
                     omega=plan.omega[k], alpha=plan.alpha[k], feet_p=plan.feet_p[k], feet_v=plan.feet_v[k],
                     feet_a=plan.feet_a[k], stance=plan.stance[k], normals=n[k], theta=ik.theta[k],
                     theta_dot=rates.theta_dot[k], swing_phase=ph_k)
