"""Sweeps: many runs of one robot from one spec, in parallel, into one results table.

- :mod:`.figures`: what a robot registers for sweeps (:class:`SweepSupport`: its figures of
  merit, its library path, the figures of a bag) — imported by the robots' registry entries, so
  this package imports nothing heavier on its own;
- :mod:`.spec`: a sweep spec (robot, base run, runs and grid) -> validated combinations;
- :mod:`.jobs`: one run in a worker (the library path, or its ROS graph in a process of its own);
  :mod:`.graph_child`: that process;
- :mod:`.backends`: a local process pool or Ray; :mod:`.domains`: ROS domain ids for graphs;
- :mod:`.table`: the Parquet results table that survives being killed; :mod:`.run`: a sweep
  into its table (``run_sweep``, ``SweepOptions``); :mod:`.progress`: a bar or plain lines;
- :mod:`.report`: the design table and the plots; :mod:`.cli`: ``python -m closed_chain_sim.sweep``.

No robot is named here: robots come from the registry (their ``sweep`` entry).
"""

from .figures import DESIGN_GROUPS, Figure, Outcome, RunRefused, SweepSupport, node_core, peak, rms

__all__ = ['DESIGN_GROUPS', 'Figure', 'Outcome', 'RunRefused', 'SweepSupport', 'node_core', 'peak', 'rms']
