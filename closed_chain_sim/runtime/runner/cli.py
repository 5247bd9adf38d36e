"""Run one robot graph (robot nodes + sim clock + recorder) on sim time to its end, close the bag
and print a one-line summary: the ``run_graph`` command line.

``run_graph <robot> [options]`` runs the robot's run spec of the options (``run_graph <robot>
--help`` lists them, section by section, with help and defaults); ``run_graph --from-bag <bag>
[options]`` re-runs the spec a bag was made with (its ``run_spec.yaml``), with the options given
on top (e.g. ``--output-dir``). The robot nodes run in this process (default) or each in a process
of its own (``--processes``); the clock and the recorder always run here. Exit codes
(docs/decisions/reliability-exit-codes.md): 0 done, 2 user error (one line naming the option or
path), 3 done with failed ticks (``--allow-failures``: 0), 1 internal failure (stalled graph,
timeout, a node process died), 128 + signal when interrupted (130 for Ctrl-C, 143 for SIGTERM; the
bag so far is closed).
Usage::

    python -m closed_chain_sim.runtime.runner diamond --set T2 --direction right_to_left
    run_graph --from-bag output/diamond/T2_right_to_left_open_loop --output-dir /tmp/again
"""

from __future__ import annotations

import argparse
import signal
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from closed_chain_sim.core.errors import ClosedChainError
from closed_chain_sim.spec.cli import add_spec_arguments, spec_from_args
from closed_chain_sim.spec.files import read_spec_file, spec_from_data
from closed_chain_sim.spec.run import RunSpec

from ..graph.registry import RegistryError, Robot, robot, robots
from ..nodes.node_main import StopSignals
from .run import Interrupted, run_spec

__all__ = ['EXIT_FAILED', 'EXIT_FAILED_TICKS', 'EXIT_OK', 'EXIT_USAGE', 'main', 'parse_command']

EXIT_OK, EXIT_FAILED, EXIT_USAGE, EXIT_FAILED_TICKS = 0, 1, 2, 3
DESCRIPTION = __doc__.split('\n\n')[0]


def _command_options(parser: argparse.ArgumentParser) -> None:
    """What to do with an existing bag and with failed ticks (not part of the run)."""
    group = parser.add_argument_group('command')
    group.add_argument('--overwrite', action='store_true', help='replace an existing bag of the same run')
    group.add_argument('--allow-failures', action='store_true', help='exit 0 when ticks failed (default: exit 3)')


def robot_parser(entry: Robot[Any], prog: str, base: RunSpec | None = None) -> argparse.ArgumentParser:
    """The parser of one robot's run: its spec's options (defaults shown: ``base``'s) and the
    command's own."""
    parser = argparse.ArgumentParser(prog=prog, description=entry.summary)
    add_spec_arguments(parser, entry.spec, base)
    _command_options(parser)
    return parser


def parse_command(argv: Sequence[str]) -> tuple[RunSpec, argparse.Namespace]:
    """The run spec and the command flags of a ``run_graph`` command line.

    Raises:
        RegistryError: no robot is registered.
        ParameterError: a bad option value or combination, or a bag without a readable spec.
        FileNotFoundError: ``--from-bag`` names no bag with a run spec.
        SystemExit: argparse's own refusals and ``--help``.
    """
    pre = argparse.ArgumentParser(add_help=False)
    pre.add_argument('--from-bag', type=Path)
    known, rest = pre.parse_known_args(list(argv))
    if known.from_bag is not None:
        data = read_spec_file(known.from_bag)
        entry = robot(str(data.get('robot')))
        base = spec_from_data(entry.spec, data, where=str(known.from_bag))
        args = robot_parser(entry, f'run_graph --from-bag {known.from_bag}', base).parse_args(rest)
        return spec_from_args(entry.spec, args, base), args
    parser = argparse.ArgumentParser(prog='run_graph', description=DESCRIPTION,
                                     epilog='`run_graph <robot> --help` lists the options of that robot.')
    parser.add_argument('--from-bag', type=Path, metavar='BAG',
                        help='re-run the run a bag was made with (its run_spec.yaml); options given after it '
                             'change only what they name (e.g. --output-dir)')
    sub = parser.add_subparsers(title='robots', metavar='<robot>', required=True)
    for name, entry in robots().items():
        p = sub.add_parser(name, help=entry.summary, description=entry.summary)
        add_spec_arguments(p, entry.spec)
        _command_options(p)
        p.set_defaults(robot=entry)
    args = parser.parse_args(list(argv))
    return spec_from_args(args.robot.spec, args), args


def main(argv: Sequence[str] | None = None) -> int:
    """Command line: ``run_graph <robot> [options]`` or ``run_graph --from-bag <bag> [options]``."""
    with StopSignals() as stop:  # a signal before the run (imports, graph set-up): exit quietly too
        try:
            spec, args = parse_command(sys.argv[1:] if argv is None else argv)
        except (RegistryError, ClosedChainError, ValueError, OSError) as err:
            print(f'run_graph: error: {err}', file=sys.stderr)
            return EXIT_USAGE
        return _run(spec, args, stop)


def _run(spec: RunSpec, args: argparse.Namespace, stop: StopSignals) -> int:
    try:
        if stop.signum is not None:
            raise Interrupted(stop.signum)
        result = run_spec(spec, overwrite=args.overwrite, progress=lambda line: print(line, flush=True))
        if stop.signum is not None:
            raise Interrupted(stop.signum)
        print(result.summary(), flush=True)
        if result.ok or args.allow_failures:
            return EXIT_OK
        print(f'run_graph: {len(result.failures)} failed tick(s): exit {EXIT_FAILED_TICKS} '
              '(--allow-failures accepts them)', file=sys.stderr)
        return EXIT_FAILED_TICKS
    except (ClosedChainError, ValueError) as err:
        print(f'run_graph: error: {err}', file=sys.stderr)
        return EXIT_USAGE
    except (TimeoutError, RuntimeError) as err:
        print(f'run_graph: failed: {err}', file=sys.stderr)
        return EXIT_FAILED
    except KeyboardInterrupt as err:
        print('run_graph: interrupted (the bag so far is closed)', file=sys.stderr)
        return 128 + getattr(err, 'signum', signal.SIGINT)

