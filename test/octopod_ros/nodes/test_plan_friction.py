"""The controller's table of the plan's required μ (PlanFriction): one per walk and robot in a
process, its ticks the bits of a fresh computation in the same blocks, another walk its own table."""

from __future__ import annotations

import numpy as np

from closed_chain_sim.spec.param import validate_values
from octopod_ros.core.dynamics.newton_euler import assemble_blocks
from octopod_ros.core.dynamics.required_mu import required_mu
from octopod_ros.core.kinematics.body import BodyKinematics
from octopod_ros.nodes.common import walk_plan
from octopod_ros.nodes.controller_node import OctopodControllerNode, PlanFriction, plan_friction


def _values(**overrides: object) -> object:
    return validate_values(OctopodControllerNode.all_params(), {'duration': 10.0, 'gamma_f': 0.75, **overrides})


def test_one_table_per_walk_shared_and_equal_to_a_fresh_one() -> None:
    first = plan_friction(_values())  # type: ignore[arg-type]
    mu = [first.at(k) for k in range(15)]  # ticks 0..14: blocks [0, 10) and [10, 20)
    again = plan_friction(_values(law='balance'))  # type: ignore[arg-type]  # a parameter outside the walk
    assert again is first
    assert np.all(np.isfinite(again.mu[:20])) and np.all(np.isnan(again.mu[20:]))  # nothing recomputed
    assert [again.at(k) for k in range(15)] == mu
    fresh = PlanFriction(first.params, walk_plan(_values()))  # type: ignore[arg-type]
    assert [fresh.at(k) for k in range(15)] == mu  # the same bits as a table of its own
    kin = BodyKinematics(*(np.asarray(f)[:10] for f in first.kin))
    direct = required_mu(assemble_blocks(first.params, kin, first.stance[:10]), first.normals[:10]).mu
    np.testing.assert_array_equal(direct, mu[:10])
    other = plan_friction(_values(gamma_f=0.6))  # type: ignore[arg-type]
    assert other is not first and other.mu.shape == first.mu.shape
    assert other.at(500) != first.at(500)

