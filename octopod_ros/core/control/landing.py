"""Touchdown rules of the balance controller: which feet carry load this tick, and where the others go.

On ground the plan does not know exactly (unmodelled bumps, a height field's error, a body off its
plan) a swing foot meets the ground before or after its planned touchdown. The plan's gait clock
decides when a foot lifts; the plant's contact report decides when it is down [D]
(docs/decisions/terrain-touchdown-rules.md):

* **stance begins at the detected touchdown**: the QP's stance set is the feet the plant reports
  carrying force that the plan has in stance or in the landing part of their swing
  (phase ≥ ``landing_phase``) — stance set = (planned stance ∨ landing) ∧ contact;
* **early** (down while still planned in swing): the swing ends there — the foot is a stance foot
  at rest where it landed (the drives' targets: its measured angles, target rates zero);
* **reaching** (in the landing part of a swing, not down): the swing aims below its planned path,
  ``reach`` s² along −n at s = (phase − landing_phase)/(1 − landing_phase), so a foot over ground
  lower than the plan's meets it about when the plan puts it down, not only after (the gait has
  no double support: a foot that lands after its swing leaves its module on two feet while the
  next pair lifts);
* **late** (planned in stance, not down): the foot keeps descending along the ground normal n
  from its planned foothold p̄ at ``descent_speed``, down to ``descent_bound`` below it; it carries
  no force in the QP until the plant reports it down. With d = n·(p̄ − p) the measured depth::

      p* = p̄ − clip(d, 0, bound) n,   ṗ* = −descent_speed n  (0 once d ≥ bound),   p̈* = 0

  a late foot at its bound is ``bottomed`` (reported by the controller: the ground is lower than
  the rule allows);
* **lift-off** stays on the plan's clock: a foot in the first part of its swing is a swing foot
  whatever the contact says (it is unloading);
* **support**: a module left with fewer than ``min_support`` feet in the set (feet 1–4 module 1,
  5–8 module 2) gets its late feet back on the plan's clock (``support``: in the set, their
  drive targets ``press`` below where they are, p* = p̄ − min(d + press, bound) n): the QP asks
  them for force they take as they are pressed down, instead of a module held by two feet and
  the joint, where the balance system loses rank.

A pure function of the tick's inputs (the contact flags are inputs), so a node and the library
loop give the same bits.

# code          meaning                                                   unit   shape
# contact       feet the plant reports carrying force (its last report)   —      (..., 8)
# swing_phase   fraction of the planned swing elapsed (0 in stance)       —      (..., 8)
# stance        the QP's stance set                                       —      (..., 8)
# feet_p/v/a    foot targets: the plan's, a late foot's descent, a support
#               foot's bound point                                        m…     (..., 8, 3)
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from closed_chain_sim.core.errors import ParameterError
from closed_chain_sim.core.types import F64

__all__ = ['ContactSet', 'TouchdownRules', 'contact_set']

B = NDArray[np.bool_]


@dataclass(frozen=True, slots=True, kw_only=True)
class TouchdownRules:
    """The touchdown rules' parameters (module docstring).

    Attributes:
        sensed: True: the rules above; False: stance on the plan's clock alone (every planned
            stance foot is in the QP's stance set whatever the contact says).
        descent_speed: speed of a late foot along −n [m/s] (> 0).
        descent_bound: how far below its planned foothold a late foot descends [m] (> 0).
        landing_phase: swing phase from which a touchdown ends the swing (0 < phase ≤ 1).
        min_support: fewest feet per module in the stance set before its late feet are put back
            on the plan's clock (0..4; 0: never).
        press: how far below its measured depth a support foot's drive target is [m] (> 0).
        reach: how far below its planned foothold a landing swing aims at its swing's end [m] (> 0).

    Raises:
        ParameterError: a value outside its bound (named).
    """

    sensed: bool = True
    descent_speed: float = 0.1
    descent_bound: float = 0.03
    landing_phase: float = 0.5
    min_support: int = 3
    press: float = 0.005
    reach: float = 0.01

    def __post_init__(self) -> None:
        for name, hi in (('descent_speed', math.inf), ('descent_bound', math.inf), ('landing_phase', 1.0),
                         ('press', math.inf), ('reach', math.inf)):
            value = getattr(self, name)
            ok = not isinstance(value, bool) and isinstance(value, (int, float)) and 0.0 < value <= hi
            if not ok:
                bound = '> 0' if hi == math.inf else f'in (0, {hi:g}]'
                msg = f'touchdown rules {name} = {value!r}: expected a finite number {bound}'
                raise ParameterError(msg)
            object.__setattr__(self, name, float(value))
        ms = self.min_support
        if isinstance(ms, bool) or not isinstance(ms, int) or not 0 <= ms <= 4:
            msg = f'touchdown rules min_support = {self.min_support!r}: expected an integer in 0..4'
            raise ParameterError(msg)
        if not isinstance(self.sensed, bool):
            msg = f'touchdown rules sensed = {self.sensed!r}: expected True or False'
            raise ParameterError(msg)


class ContactSet(NamedTuple):
    """The feet of one tick (or of every tick of a batch) by the touchdown rules.

    Attributes:
        stance: (..., 8) the QP's stance set.
        early: (..., 8) down while planned in the landing part of a swing.
        late: (..., 8) planned in stance, not down (descending; not those put back for support).
        support: (..., 8) late feet put back in the set for a module's support (targets at the bound).
        bottomed: (..., 8) late feet at ``descent_bound`` below their planned foothold.
        feet_p, feet_v, feet_a: (..., 8, 3) foot targets: the plan's, a late foot's descent [m, m/s, m/s²].
    """

    stance: B
    early: B
    late: B
    bottomed: B
    support: B
    feet_p: F64
    feet_v: F64
    feet_a: F64


def contact_set(planned: ArrayLike, swing_phase: ArrayLike, contact: ArrayLike, feet: ArrayLike,
                targets: tuple[ArrayLike, ArrayLike, ArrayLike], normals: ArrayLike,
                rules: TouchdownRules) -> ContactSet:
    """The module docstring's rules for one tick (8,) or a batch (..., 8).

    Args:
        planned: (..., 8) planned stance flags.
        swing_phase: (..., 8) fraction of the planned swing elapsed (0 in stance).
        contact: (..., 8) feet the plant reports carrying force.
        feet: (..., 8, 3) measured foot tips, world axes [m].
        targets: the plan's foot positions, velocities, accelerations (..., 8, 3) (a planned stance
            foot's position is its foothold).
        normals: (..., 8, 3) unit ground normals at the planned footholds.
        rules: the parameters.
    """
    st = np.asarray(planned, dtype=bool)
    p_plan, v_plan, a_plan = (np.asarray(a, dtype=np.float64) for a in targets)
    if not rules.sensed:
        none = np.zeros_like(st)
        return ContactSet(st, none, none, none, none, p_plan, v_plan, a_plan)
    down = np.asarray(contact, dtype=bool)
    landing = ~st & (np.asarray(swing_phase, dtype=np.float64) >= rules.landing_phase)
    early = landing & down
    reaching = landing & ~down
    s_land = np.clip((np.asarray(swing_phase, dtype=np.float64) - rules.landing_phase)
                     / max(1.0 - rules.landing_phase, 1e-12), 0.0, 1.0)
    late = st & ~down
    stance = (st & down) | early
    per_module = stance.reshape(*stance.shape[:-1], 2, 4).sum(axis=-1)
    short = np.repeat(per_module < rules.min_support, 4, axis=-1)
    support = late & short
    late = late & ~short
    stance = stance | support
    n = np.asarray(normals, dtype=np.float64)
    depth = np.einsum('...i,...i->...', n, p_plan - np.asarray(feet, dtype=np.float64))
    bottomed = late & (depth >= rules.descent_bound)
    descent_p = p_plan - np.clip(depth, 0.0, rules.descent_bound)[..., None] * n
    descent_v = np.where(bottomed[..., None], 0.0, -rules.descent_speed * n)
    lt, sp = late[..., None], support[..., None]
    pressed = p_plan - np.minimum(np.maximum(depth, 0.0) + rules.press, rules.descent_bound)[..., None] * n
    aimed = p_plan - (rules.reach * s_land**2)[..., None] * n
    feet_p = np.where(lt, descent_p, np.where(sp, pressed, np.where(reaching[..., None], aimed, p_plan)))
    return ContactSet(stance=stance, early=early, late=late, bottomed=bottomed, support=support, feet_p=feet_p,
                      feet_v=np.where(lt, descent_v, np.where(sp, 0.0, v_plan)), feet_a=np.where(lt | sp, 0.0, a_plan))
