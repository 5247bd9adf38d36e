"""The workers' tasks of a sweep (:func:`closed_chain_sim.sweep.jobs.tasks_of`): the runs of one
walk together, longest first, cut so that every worker has tasks to balance."""

from __future__ import annotations

from closed_chain_sim.spec.files import spec_data
from closed_chain_sim.sweep.jobs import Job, Task, tasks_of
from closed_chain_sim.sweep.spec import sweep_from_data


def _tasks(data: object, workers: int) -> list[Task]:
    sweep = sweep_from_data(data)
    assert sweep.robot.sweep is not None
    jobs = [Job(c.index, c.run_name, sweep.robot.name, spec_data(c.spec)) for c in sweep.combinations]
    return tasks_of(jobs, [c.spec for c in sweep.combinations], sweep.robot.sweep, workers)


def _indices(tasks: list[Task]) -> list[list[int]]:
    return [[job.index for job in task] for task in tasks]


def test_the_runs_of_one_walk_are_one_task_longest_first() -> None:
    """The actuator-sizing sweep (4 slopes x 30/40/60 s x 2 force distributions, the distribution
    varying fastest): 12 walks of two runs each, the 60 s walks first, then 40 s, then 30 s."""
    tasks = _tasks({'robot': 'octopod', 'base': {'graph': 'dynamics'},
                    'runs': [{'surface': f'z - {s}*x', 'curve': ['gamma', '0', f'{s}*gamma']}
                             for s in (0, 0.1, 0.2, 0.3)],
                    'grid': {'duration': [30.0, 40.0, 60.0], 'force_distribution': ['min_norm', 'contact_qp']}}, 2)
    assert _indices(tasks) == [[6 * s + 2 * d, 6 * s + 2 * d + 1] for d in (2, 1, 0) for s in range(4)]


def test_a_large_walk_is_cut_for_the_workers() -> None:
    """Ten runs of one walk on two workers: four tasks of at most ceil(10 / 4) = 3 runs; one
    worker: two tasks of five; the diamond (no shared work): a task per run, the longest first."""
    data = {'robot': 'octopod', 'base': {'graph': 'dynamics', 'force_distribution': 'contact_qp', 'duration': 10.0},
            'grid': {'mu': [0.5 + 0.1 * k for k in range(10)]}}
    two = _tasks(data, 2)
    assert sorted(len(t) for t in two) == [2, 2, 3, 3]
    assert sorted(i for t in _indices(two) for i in t) == list(range(10))
    assert _indices(_tasks(data, 1)) == [[0, 2, 4, 6, 8], [1, 3, 5, 7, 9]]
    diamond = _tasks({'robot': 'diamond', 'grid': {'duration': [3.0, 1.0, 2.0]}}, 2)
    assert _indices(diamond) == [[0], [2], [1]]
