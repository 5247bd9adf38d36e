"""Sweeps: many runs of one robot from one spec, in parallel, into one results table.

- :mod:`.spec`: a sweep spec (robot, base run, runs and grid) -> validated combinations;
- :mod:`.figures`: what a robot registers for sweeps (:class:`SweepSupport`: its figures of
  merit, its library path, the figures of a bag);
- :mod:`.jobs`: one run in a worker (the library path, or its ROS graph in a process of its own);
- :mod:`.backends`: a local process pool or Ray; :mod:`.domains`: ROS domain ids for graphs;
- :mod:`.table`: the Parquet results table that survives being killed; :mod:`.run`: a sweep
  into its table; :mod:`.progress`: a bar or plain lines;
- :mod:`.report`: the design table and the plots; :mod:`.cli`: ``python -m closed_chain_sim.sweep``.

No robot is named here: robots come from the registry (their ``sweep`` entry).
"""

from .figures import DESIGN_GROUPS, Figure, Outcome, RunRefused, SweepSupport
from .jobs import STATUSES, Job, run_job
from .run import SweepOptions, SweepResult, run_sweep
from .spec import Combination, SweepSpec, load_sweep, sweep_from_data

__all__ = ['DESIGN_GROUPS', 'STATUSES', 'Combination', 'Figure', 'Job', 'Outcome', 'RunRefused', 'SweepOptions',
           'SweepResult', 'SweepSpec', 'SweepSupport', 'load_sweep', 'run_job', 'run_sweep', 'sweep_from_data']
