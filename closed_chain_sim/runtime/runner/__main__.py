"""``python -m closed_chain_sim.runtime.runner``: the ``run_graph`` command line."""

import sys

from .cli import main

sys.exit(main())
