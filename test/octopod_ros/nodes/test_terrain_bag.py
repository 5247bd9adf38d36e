"""Terrain figures from a plant graph's bag (octopod_ros.terrain_demo.bag_terrain_figures): the
measured feet of ``/octopod/contacts`` on the run's tick grid, the touchdowns paired with the
plan's, their tips on the ground — on the plane (the curved ground: test_terrain_graph.py)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from closed_chain_sim.runtime.runner import run_graph
from closed_chain_sim.spec.execution import Execution
from octopod_ros.core import WalkConfig, plan_walk
from octopod_ros.core.plant import ground_plane
from octopod_ros.graph import octopod_graph
from octopod_ros.runspec import OctopodRun
from octopod_ros.terrain_demo import bag_feet, bag_terrain_figures

pytestmark = [pytest.mark.slow, pytest.mark.ros, pytest.mark.plant]

DURATION, GAMMA_F = 2.0, 0.15  # the thesis line's first 0.15 m at the thesis speed


def test_terrain_figures_from_a_plant_bag(tmp_path: Path) -> None:
    from helpers.rosutil import next_domain_id

    # the baseline drives walk the thesis gait (the balanced gait's 5 s ramps need a longer walk)
    spec = OctopodRun.of(duration=DURATION, gamma_f=GAMMA_F, graph='plant', controller='closed_loop')
    res = run_graph(octopod_graph(spec), tmp_path, execution=Execution(domain_id=next_domain_id(), timeout=300.0))
    plan = plan_walk(WalkConfig(duration=DURATION, gamma_f=GAMMA_F))
    feet = bag_feet(res.bag)
    assert feet.shape == (plan.n, 8, 3)
    np.testing.assert_allclose(feet[0], plan.feet_p[0], atol=1e-6)  # the plant starts on the planned footholds
    fig = bag_terrain_figures(res.bag, plan, ground_plane(plan.config.surface))
    planned = np.count_nonzero(plan.stance[1:] & ~plan.stance[:-1])  # planned touchdowns in the run
    assert planned >= 4
    assert fig['touchdowns'] == planned
    assert fig['missed'] == 0.0
    assert fig['touchdown_error'] <= 1e-3  # tips on z = 0 at detection, to the soft contact's depth
