"""``make demo``: the main job of the project, every registered robot's demo graphs (see README).

The robots come from the registry (:mod:`closed_chain_sim.runtime.graph.registry`); each writes its
bags and figures to ``<output-dir>/<robot>/``.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path


def main(argv: list[str] | None = None) -> int:
    """Run the demos; exit 0 with the bags and figures under ``--output-dir`` (2: no robot registered)."""
    from closed_chain_sim.runtime.graph.registry import RegistryError, robots
    from closed_chain_sim.runtime.nodes.env import ensure_local_dds

    try:
        registered = robots()
    except RegistryError as err:
        print(f'closed_chain_sim.demo: error: {err}', file=sys.stderr)
        return 2
    parser = argparse.ArgumentParser(prog='closed_chain_sim.demo', description=__doc__.split('\n\n')[0])
    parser.add_argument('--output-dir', default='output',
                        help='bags and figures go to <output-dir>/<robot>/ (default: output)')
    parser.add_argument('--robot', choices=['all', *registered], default='all',
                        help='the robot(s) to run (default: all)')
    for robot in registered.values():
        robot.add_demo_arguments(parser)
    args = parser.parse_args(argv)
    ensure_local_dds()
    wall0 = time.monotonic()
    results = []
    for name, robot in registered.items():
        if args.robot in ('all', name):
            results += robot.run_demo(Path(args.output_dir) / name, args)
    print(f'demo: {len(results)} runs, {sum(r.total for r in results)} messages, '
          f'{time.monotonic() - wall0:.1f} s wall, output in {args.output_dir}/', flush=True)
    return 0


if __name__ == '__main__':
    sys.exit(main())
