"""Swing legs placed from the measured module poses: the drives' joint targets of a swing leg.

With joint-space PD alone nothing feeds the world pose back: every touch-down freezes the body's
current error into the new foothold (the swing leg lands where the *planned* joint angles put it
relative to the *actual* body), and the body random-walks away from the plan
(docs/decisions/octopod-control-swing-pose-feedback.md). Legged-robot controllers close the loop on
the body pose instead; the simplest form,
used here, re-solves the swing legs' IK from the measured module poses:

    θ*_i = IK(measured module poses, planned foot target p_i)   for a swing leg i,
    θ*_i = IK(planned module poses,  planned foot target p_i)   for a stance leg i (the plan's),

so a swing foot moves along its planned *world* path and lands on the planned foothold wherever
the body is (a swing target out of reach from the measured pose keeps the plan's angles for that
tick: ``fallback``), and the stance legs' joint PD pushes the body towards the planned pose through
footholds that are where the plan put them (a foothold correction in the spirit of Raibert's
foot placement, with the plan's footholds as the targets). The feedforward torques and the
target rates q̇* stay the plan's. This is an extension of the thesis, which has no plant.

# code         meaning                                                  unit  shape
# measured     measured module poses (x_c, R), world axes                m, —  (..., 2, 3), (..., 2, 3, 3)
# feet         planned foot-tip targets, world axes                      m     (..., 8, 3)
# stance       planned stance flags                                      —     (..., 8)
# theta_plan   the IK of the plan (IK order)                             rad   (..., 8, 9)
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from closed_chain_sim.core.errors import UnreachableError
from closed_chain_sim.core.types import F64
from closed_chain_sim.core.validate import checked_array

from ..kinematics.fk import fk_foot
from ..kinematics.frames import ModuleState
from ..kinematics.ik import leg_ik
from ..model import OctopodModel, as_model
from ..params import OctopodParams

__all__ = ['FEEDBACKS', 'SwingTargets', 'swing_pose_targets']

FEEDBACKS = ('none', 'swing_pose')
"""Target feedback of the drives: ``'none'`` (the IK of the plan) or ``'swing_pose'``
(:func:`swing_pose_targets`)."""


class SwingTargets(NamedTuple):
    """Result of :func:`swing_pose_targets`.

    Attributes:
        theta: (..., 8, 9) targets in IK order [rad]: the plan's rows for stance legs, the
            measured-pose IK for swing legs.
        fallback: (..., 8) swing legs that kept the plan's angles because their target is out of
            reach from the measured module poses.
    """

    theta: F64
    fallback: NDArray[np.bool_]


def swing_pose_targets(model: OctopodModel | OctopodParams, measured: ModuleState, feet: ArrayLike,
                       stance: ArrayLike, theta_plan: ArrayLike, *, previous: ArrayLike | None = None
                       ) -> SwingTargets:
    """Joint targets with every swing leg re-solved at the measured module poses (module docstring).

    Args:
        model: the robot model or its description.
        measured: measured module poses, x_c (..., 2, 3), R (..., 2, 3, 3).
        feet: (..., 8, 3) planned foot-tip targets, world axes [m].
        stance: (..., 8) planned stance flags (True: the leg keeps the plan's angles).
        theta_plan: (..., 8, 9) the IK of the plan, IK order [rad].
        previous: (8, 9) targets of the tick before (streaming use: the new angles are unwrapped
            next to them and checked for branch jumps, as :func:`~octopod_ros.core.leg_ik`).

    Returns:
        :class:`SwingTargets`: the targets and the swing legs that fell back to the plan.

    Raises:
        ShapeError: wrong shapes or NaN.
        BranchJumpError: along the samples (or against ``previous``) a swing leg would switch
            assembly mode (the body moved through a singular configuration of the leg).
        UnreachableError: only if the plan's angles do not reach their own foot (not a plan's IK).
    """
    model = as_model(model)
    theta_plan = checked_array(theta_plan, (8, 9), 'theta_plan')
    lead = theta_plan.shape[:-2]
    planned = checked_array(feet, (8, 3), 'feet')
    swing = ~np.broadcast_to(np.asarray(stance, dtype=bool), (*lead, 8))
    # the plan's angles at the measured poses reach these points: a stance leg (and a swing leg out
    # of reach) is solved for them, so its IK is the plan's own angles and can neither fail nor jump
    reachable = fk_foot(model, measured, theta_plan)
    out_of_reach = np.zeros((*lead, 8), dtype=bool)
    trajectory = previous is None and len(lead) == 1
    while True:  # one more (sample, swing leg) kept at the plan per round: at most 8 N rounds
        use = swing & ~out_of_reach
        try:
            ik = leg_ik(model, measured, np.where(use[..., None], planned, reachable), trajectory=trajectory,
                        previous=previous)
            break
        except UnreachableError as err:
            where = err.index[:len(lead) + 1]
            if not use[where]:
                raise  # cannot happen: the plan's own angles reach their foot
            out_of_reach[where] = True
    return SwingTargets(theta=np.where(use[..., None], ik.theta, theta_plan), fallback=swing & out_of_reach)
