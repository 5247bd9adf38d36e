"""``python -m closed_chain_sim.live --robot <name> [run options]``: a live run of a robot.

The robot's live options (its registry entry's ``live``: for the octopod the plant on flat ground
driven by velocity commands) with the run options given after them on top, run as ``run_graph``
runs a spec: paced, the live server on (``ws://127.0.0.1:8765`` unless ``--live-port`` /
``--live-host`` say otherwise), waiting for commands until the duration ends or Ctrl-C, which
closes the bag cleanly (exit 130). The bag of the previous live run of the same options is
replaced. Exit codes as ``run_graph`` (2: a user error, named). docs/live.md says how to connect
and drive.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from closed_chain_sim.runtime.graph.registry import RegistryError, robot, robots
from closed_chain_sim.runtime.runner.cli import EXIT_USAGE
from closed_chain_sim.runtime.runner.cli import main as run_graph_main


def live_argv(argv: Sequence[str]) -> list[str]:
    """The ``run_graph`` command line of a live run: ``<robot> <its live options> --overwrite <argv>``.

    Raises:
        RegistryError: the robot is unknown or cannot be driven live.
        SystemExit: ``--help`` or a missing ``--robot`` (argparse prints why; exit 2).
    """
    parser = argparse.ArgumentParser(prog='python -m closed_chain_sim.live', description=__doc__.split('\n\n')[0],
                                     epilog='Every other option is a run option of the robot (run_graph <robot> '
                                            '--help lists them), e.g. --live-port 9000, --pace 0.5.')
    parser.add_argument('--robot', required=True, help='the robot to drive (registered robots: '
                                                        'run_graph --help)')
    known, rest = parser.parse_known_args(list(argv))
    entry = robot(known.robot)
    if not entry.live:
        drivable = sorted(n for n, r in robots().items() if r.live)
        msg = f'--robot {known.robot}: this robot cannot be driven live (robots that can: {drivable})'
        raise RegistryError(msg)
    return [entry.name, *entry.live, '--overwrite', *rest]


def main(argv: Sequence[str] | None = None) -> int:
    """Command line (module docstring)."""
    try:
        args = live_argv(sys.argv[1:] if argv is None else argv)
    except RegistryError as err:
        print(f'closed_chain_sim.live: error: {err}', file=sys.stderr)
        return EXIT_USAGE
    return run_graph_main(args)


if __name__ == '__main__':
    raise SystemExit(main())
