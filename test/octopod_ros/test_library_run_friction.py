"""The sweep's required-friction column (``mu_required_max``/``mu_required_t`` of
:func:`octopod_ros.library_run.friction_figures`) against the contact QP, an independent solver of
the same Newton–Euler system: just above μ* the QP finds a contact-feasible distribution on every
tick, just below it fails on the tick the column names."""

from __future__ import annotations

import numpy as np

from octopod_ros.core import WalkConfig, default_params, plan_walk
from octopod_ros.core.dynamics.contact_model import ContactModel
from octopod_ros.core.dynamics.walk_contact import walk_force_distribution
from octopod_ros.core.planning.styles import gait_style
from octopod_ros.library_run import friction_figures, plan_prefix


def test_the_required_friction_brackets_the_contact_qp() -> None:
    params = default_params()
    plan = plan_prefix(plan_walk(WalkConfig(**gait_style('balanced')._asdict())), 600)  # the first 6 s
    figures = friction_figures(params, plan)
    mu = figures['mu_required_max']
    assert 0.05 < mu < 0.6  # the balanced gait's goal (docs/octopod-balance.md)
    worst = int(np.argmin(np.abs(plan.t - figures['mu_required_t'])))
    above = walk_force_distribution(params, plan, model=ContactModel(mu=1.02 * mu), warm=False)
    below = walk_force_distribution(params, plan, model=ContactModel(mu=0.98 * mu), warm=False)
    assert above.feasible.all()
    assert not below.feasible[worst]
