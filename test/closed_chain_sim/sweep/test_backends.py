"""The backends give the same rows (all columns but the wall time): the pool with one worker or
two (with one, the octopod's two runs of one walk are one task: the second reuses the first's
plan, IK and required friction), and Ray on a local cluster; a run's own error is its row's
status."""

from __future__ import annotations

import math
from collections.abc import Iterable

import pytest

from closed_chain_sim.spec.files import spec_data
from closed_chain_sim.sweep.backends import loopback_only, pool_rows, ray_rows
from closed_chain_sim.sweep.jobs import Job, Task, run_job, tasks_of
from closed_chain_sim.sweep.spec import sweep_from_data


def _jobs() -> list[Job]:
    """Diamond runs (open and closed loop, one whose plant leaves the workspace) and octopod runs
    (kinematics, the contact QP, one whose robot description cannot be read: refused)."""
    return [job for task in _tasks(2) for job in task]


def _tasks(workers: int) -> list[Task]:
    """The workers' tasks of :func:`_jobs` for ``workers`` workers."""
    out: list[Task] = []
    for data in ({'robot': 'diamond', 'base': {'duration': 0.5}, 'runs': [{'controller': 'none'}, {'controller': 'pd'},
                                                                           {'trajectory_set': 'T1', 'duration': 3.0}]},
                 {'robot': 'octopod', 'base': {'duration': 2.0, 'gamma_f': 0.15},
                  'runs': [{'graph': 'kinematics'}, {'force_distribution': 'contact_qp', 'mu': 2.0},
                           {'robot_description': '/nonexistent/octopod.yaml'}]}):
        sweep = sweep_from_data(data)
        assert sweep.robot.sweep is not None
        first = sum(len(task) for task in out)
        jobs = [Job(first + c.index, c.run_name, sweep.robot.name, spec_data(c.spec)) for c in sweep.combinations]
        out += tasks_of(jobs, [c.spec for c in sweep.combinations], sweep.robot.sweep, workers)
    return out


def _same(rows: Iterable[dict[str, object]]) -> dict[str, dict[str, object]]:
    """Rows by run name, without the wall time, NaN as None (NaN != NaN)."""
    return {str(r['run_name']): {k: (None if isinstance(v, float) and math.isnan(v) else v) for k, v in r.items()
                                 if k != 'wall_time'} for r in rows}


@pytest.fixture(scope='module')
def pool_two() -> dict[str, dict[str, object]]:
    return _same(pool_rows(_tasks(2), 2))


@pytest.mark.slow
def test_statuses(pool_two: dict[str, dict[str, object]]) -> None:
    """ok; failed with the plant's message and the figures of the part that ran; refused with the
    core's message and no figures."""
    by_status = {name: (r['status'], r['message']) for name, r in pool_two.items()}
    assert by_status['T2_right_to_left_0.5s_open_loop'] == ('ok', '')
    status, message = by_status['T1_right_to_left_open_loop']
    assert status == 'failed' and str(message).startswith('plant stopped at t = 1.330 s: diamond step: state left')
    assert pool_two['T1_right_to_left_open_loop']['error_max'] > 0.01  # the part that ran
    refused = next(r for name, r in pool_two.items() if 'robot_description' in name)
    assert refused['status'] == 'refused'
    assert "parameter robot_description = '/nonexistent/octopod.yaml': cannot read it" in str(refused['message'])
    assert refused['tau_peak_leg1_theta2'] is None


@pytest.mark.slow
def test_one_worker_gives_the_rows_of_two(pool_two: dict[str, dict[str, object]]) -> None:
    tasks = _tasks(1)
    assert max(len(task) for task in tasks) == 2  # the octopod's kinematics and contact-QP runs: one walk
    assert all(len(task) == 1 for task in _tasks(2))
    assert _same(pool_rows(tasks, 1)) == pool_two


@pytest.mark.slow
def test_a_worker_gives_the_rows_of_this_process(pool_two: dict[str, dict[str, object]]) -> None:
    """run_job in this process (with its BLAS threads) agrees with the pool's one-thread workers to
    round-off; the pool's rows are bit-equal among themselves (test above, and Ray below)."""
    here = _same(run_job(job) for job in _jobs()[:2])
    for name, row in here.items():
        for key, value in row.items():
            other = pool_two[name][key]
            if isinstance(value, float):
                assert value == pytest.approx(other, rel=1e-12, abs=1e-15), key
            else:
                assert value == other, key


@pytest.mark.slow
def test_ray_local_cluster_gives_the_rows_of_the_pool(pool_two: dict[str, dict[str, object]]) -> None:
    """The same jobs as Ray tasks on a local cluster (127.0.0.1, no dashboard, no usage stats, in a
    loopback-only network namespace): the same rows, all columns but the wall time, bit for bit."""
    pytest.importorskip('ray')
    if not loopback_only():
        pytest.skip('a local Ray cluster is started only in a loopback-only network namespace (scripts/netns.sh)')
    assert _same(ray_rows(_tasks(1), 'auto', 2)) == pool_two
