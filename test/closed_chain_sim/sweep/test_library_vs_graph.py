"""The library path computes a run's figures with the cores its graph's nodes run: on one short
run per robot, the figures from the library path equal those from the graph's bag (to solver
tolerance), and the statuses agree."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
from helpers.rosutil import next_domain_id

from closed_chain_sim.spec.files import spec_data
from closed_chain_sim.sweep.jobs import Job, run_job
from closed_chain_sim.sweep.spec import sweep_from_data

RUNS = {
    'diamond': {'robot': 'diamond', 'base': {'duration': 1.0, 'controller': 'pd'}},
    'octopod': {'robot': 'octopod', 'base': {'graph': 'plant', 'controller': 'closed_loop', 'duration': 2.0,
                                             'gamma_f': 0.15, 'force_distribution': 'contact_qp',
                                             'feedback': 'swing_pose'}},
}


@pytest.mark.slow
@pytest.mark.ros
@pytest.mark.plant
@pytest.mark.parametrize('robot', list(RUNS))
def test_library_figures_equal_the_bag_figures(robot: str, tmp_path: Path) -> None:
    """Diamond: T2 in 1 s with joint PD (IK, dynamics with feedback, plant). Octopod: 2 s of the
    thesis walk through the plant with the contact QP and the swing-pose controller (IK, contact
    QP, controller, MuJoCo plant); its QP is infeasible on some ticks at mu = 1: failed on both
    paths, with the same figures. The graph's bag is kept whole under the run's name, with its spec."""
    sweep = sweep_from_data(RUNS[robot])
    (c,) = sweep.combinations
    domain = next_domain_id()
    job = Job(0, c.run_name, robot, spec_data(c.spec), graph=True, bags=str(tmp_path), domains=(domain, domain + 1))
    graph = run_job(job)
    assert graph['bag'] == str(tmp_path / c.run_name)
    assert (tmp_path / c.run_name / 'metadata.yaml').is_file() and (tmp_path / c.run_name / 'run_spec.yaml').is_file()
    assert [p.name for p in tmp_path.iterdir()] == [c.run_name]  # no .partial folder left
    library = run_job(Job(0, c.run_name, robot, spec_data(c.spec)))
    assert graph['status'] == library['status'], (graph['message'], library['message'])
    assert graph['status'] == ('ok' if robot == 'diamond' else 'failed')
    names = [f.name for f in sweep.robot.sweep.figures]
    compared = 0
    for name in names:
        a, b = float(graph[name]), float(library[name])  # type: ignore[arg-type]
        assert math.isnan(a) == math.isnan(b), name
        if not math.isnan(a):
            assert a == pytest.approx(b, rel=1e-9, abs=1e-12), name
            compared += 1
    assert compared == len(names)  # every figure: both runs go through their plant
