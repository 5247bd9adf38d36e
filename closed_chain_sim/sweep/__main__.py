"""``python -m closed_chain_sim.sweep``: :func:`closed_chain_sim.sweep.cli.main`."""

from closed_chain_sim.runtime.nodes.env import ensure_local_dds

from .cli import main

if __name__ == '__main__':
    ensure_local_dds()
    raise SystemExit(main())
