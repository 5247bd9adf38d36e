"""The runs of one walk share its plan, IK and required friction (:func:`octopod_ros.library_run.planned_walk`
keeps the last walk's): a run after another of its walk gives the same figures, bit for bit, as
the same run computed afresh; a run of another walk does not reuse them."""

from __future__ import annotations

import math

import pytest

from closed_chain_sim.sweep.spec import sweep_from_data
from octopod_ros import library_run
from octopod_ros.runspec import OctopodRun
from octopod_ros.sweep import plan_key


def _runs() -> list[OctopodRun]:
    """One short walk's runs: the dynamics with both force distributions and the baseline plant;
    the balance controller (its own gait style by default, the first second: another walk); a walk
    up a slope."""
    sweep = sweep_from_data({'robot': 'octopod', 'base': {'duration': 2.0, 'gamma_f': 0.15},
                             'runs': [{'graph': 'dynamics'}, {'force_distribution': 'contact_qp', 'mu': 2.0},
                                      {'graph': 'plant', 'controller': 'closed_loop'},
                                      {'graph': 'plant', 'controller': 'balance', 'duration': 10.0, 'stop_after': 1.0},
                                      {'surface': 'z - 0.1*x', 'curve': ['gamma', '0', '0.1*gamma']}]})
    return [c.spec for c in sweep.combinations]  # type: ignore[misc]


def _figures(run: OctopodRun) -> dict[str, object]:
    out = library_run.library_run(run)
    return {k: (None if math.isnan(v) else v) for k, v in out.figures.items()} | {'failure': out.failure}


def _afresh(run: OctopodRun) -> dict[str, object]:
    library_run._LAST_WALK.clear()  # the point: without the kept walk
    return _figures(run)


@pytest.mark.slow
def test_a_walk_is_planned_once_for_its_runs() -> None:
    runs = _runs()
    keys = [plan_key(r) for r in runs]
    assert len(set(keys[:3])) == 1 and len(set(keys[2:])) == 3
    fresh = [_afresh(r) for r in runs]
    library_run._LAST_WALK.clear()
    first = library_run.planned_walk(runs[0])
    shared = []
    for run in runs[:3]:
        shared.append(_figures(run))
        assert library_run.planned_walk(run) is first  # reused, not computed again
    assert shared == fresh[:3]
    assert all(f['mu_required_max'] is not None and f['mu_required_t'] is not None for f in fresh)
    for k in (3, 4):  # other walks after it: their own plan and friction
        assert _figures(runs[k]) == fresh[k]
        assert library_run.planned_walk(runs[k]) is not first
        assert fresh[k]['rate_peak_leg1_theta2'] != fresh[0]['rate_peak_leg1_theta2']  # another walk
