"""The sweep command line.

``python -m closed_chain_sim.sweep SPEC.yaml [options]`` runs every combination of a sweep spec
(:mod:`.spec`) into its results table (:mod:`.table`); ``python -m closed_chain_sim.sweep report
TABLE [options]`` prints its design table and draws its plots (:mod:`.report`). Every combination
is validated before anything runs (a bad one is named, exit 2); a sweep stopped or killed resumes
where it stopped when run again. Exit codes: 0 every run ok; 3 the table is complete but some
runs failed or were refused (their rows say why); 2 a user error (one message naming the key,
option, value or path; nothing run); 1 an internal failure; 128 + signal when interrupted (the
finished rows are kept).
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
from collections.abc import Sequence
from concurrent.futures.process import BrokenProcessPool
from pathlib import Path

from closed_chain_sim.core.errors import ClosedChainError
from closed_chain_sim.runtime.graph.registry import RegistryError

from .backends import loopback_only
from .domains import DEFAULT_DOMAINS, parse_domains
from .spec import SweepSpec, load_sweep

__all__ = ['EXIT_FAILED', 'EXIT_FAILED_RUNS', 'EXIT_OK', 'EXIT_USAGE', 'main']

EXIT_OK, EXIT_FAILED, EXIT_USAGE, EXIT_FAILED_RUNS = 0, 1, 2, 3
_NETNS_ENV = 'CLOSED_CHAIN_SIM_SWEEP_NETNS'  # set inside the namespace the command entered itself


def _run_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog='python -m closed_chain_sim.sweep', description=__doc__.split('\n\n')[0],
                                epilog='`python -m closed_chain_sim.sweep report --help`: the report of a table; '
                                       'docs/sweeps.md: the spec format, the backends and the table.')
    p.add_argument('spec', type=Path, help='the sweep spec (YAML: robot, base, runs, grid)')
    p.add_argument('--table', type=Path, help="the results table (.parquet; default: the spec's `table`, else "
                                              'output/sweeps/<spec name>.parquet)')
    p.add_argument('-j', '--jobs', type=int, default=os.cpu_count() or 1,
                   help='runs at once: pool processes, or the CPUs of a local Ray cluster (default: the core count, '
                        '%(default)s here)')
    p.add_argument('--ray', metavar='auto|ADDRESS', default='',
                   help='run on Ray: auto = a local cluster (loopback only), else the address of a running cluster '
                        '(default: the local process pool)')
    p.add_argument('--graph', action='store_true',
                   help='run each run as its full ROS graph, each in its own process and ROS domain '
                        '(default: the library path, the same cores without ROS)')
    p.add_argument('--keep-bags', nargs='?', const='', default=None, metavar='DIR',
                   help='with --graph, keep each run\'s bag in DIR (default DIR: <table name>_bags beside the table)')
    p.add_argument('--domains', default=f'{DEFAULT_DOMAINS[0]}-{DEFAULT_DOMAINS[1] - 1}', metavar='A-B',
                   help='with --graph, the ROS domain ids the graphs may use (default: %(default)s)')
    p.add_argument('--check', action='store_true', help='validate every combination and stop (nothing runs)')
    p.add_argument('--overwrite', action='store_true', help='start the table afresh (default: resume it)')
    p.add_argument('--retry-failed', action='store_true', help="run again the runs whose row says 'failed'")
    p.add_argument('--quiet', action='store_true', help='no progress output')
    return p


def _report_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog='python -m closed_chain_sim.sweep report',
                                description="A sweep's design table (the worst case of each actuator and body and "
                                            'the run causing it) and its plots (a metric over one or two options: '
                                            'lines, heat maps).')
    p.add_argument('table', type=Path, help='the results table (.parquet)')
    p.add_argument('--out', type=Path, help='folder of the plots (default: <table name>_report beside the table)')
    p.add_argument('--metric', action='append', default=[], metavar='NAME',
                   help='a metric or figure column to plot (repeatable; default: every metric)')
    p.add_argument('--x', help='the option on the x axis (default: the first swept option that varies)')
    p.add_argument('--y', help='the second option: one line per value, and the heat map (default: the next one)')
    p.add_argument('--include-failed', action='store_true',
                   help="read the 'failed' rows too (their figures: the part that ran, or a fallback; default: "
                        "the 'ok' rows alone)")
    return p


def _table_path(sweep: SweepSpec, spec: Path, given: Path | None) -> Path:
    if given is not None:
        return given
    if sweep.table:
        return Path(sweep.table)
    return Path('output/sweeps') / f'{spec.stem}.parquet'


def _enter_loopback_namespace(argv: Sequence[str]) -> None:
    """``--ray auto`` outside a loopback-only network namespace: run this command again inside a
    private one (``unshare -n``, loopback up) where the machine allows it; else return (the Ray
    backend then refuses, saying why)."""
    if loopback_only() or os.environ.get(_NETNS_ENV) or not (shutil.which('unshare') and shutil.which('ip')):
        return
    if subprocess.run(['unshare', '-n', 'true'], capture_output=True, check=False).returncode != 0:
        return
    print('[sweep] --ray auto: running inside a private network namespace (loopback only)', file=sys.stderr,
          flush=True)
    env = {**os.environ, _NETNS_ENV: '1'}
    os.execvpe('unshare', ['unshare', '-n', 'sh', '-c', 'ip link set lo up && exec "$@"', 'sh', sys.executable,
                           '-m', 'closed_chain_sim.sweep', *argv], env)


def _report(argv: Sequence[str]) -> int:
    from .report import write_report  # pyarrow, matplotlib: only for a report

    args = _report_parser().parse_args(list(argv))
    try:
        options = [o for o in (args.x, args.y) if o]
        text, paths = write_report(args.table, args.out, names=args.metric, options=options,
                                   include_failed=args.include_failed)
    except (ClosedChainError, ValueError, OSError) as err:
        print(f'sweep report: error: {err}', file=sys.stderr)
        return EXIT_USAGE
    print(text)
    for path in paths:
        print(f'plot {path}')
    return EXIT_OK


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m closed_chain_sim.sweep SPEC.yaml [options]`` or ``... report TABLE [options]``."""
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv[:1] == ['report']:
        return _report(argv[1:])
    args = _run_parser().parse_args(argv)
    try:
        if args.jobs < 1:
            msg = f'-j/--jobs {args.jobs}: expected >= 1'
            raise ClosedChainError(msg)
        if args.keep_bags is not None and not args.graph:
            msg = '--keep-bags: the library path records no bag (add --graph)'
            raise ClosedChainError(msg)
        domains = parse_domains(args.domains)
        sweep = load_sweep(args.spec)
        table = _table_path(sweep, args.spec, args.table)
    except (RegistryError, ClosedChainError, ValueError, OSError) as err:
        print(f'sweep: error: {err}', file=sys.stderr)
        return EXIT_USAGE
    print(f'[sweep] {args.spec}: {len(sweep.combinations)} runs of {sweep.robot.name}, all valid; swept: '
          f'{", ".join(sweep.swept) or "nothing"}', file=sys.stderr, flush=True)
    if args.check:
        return EXIT_OK
    if args.ray == 'auto':
        _enter_loopback_namespace(argv)
    from .run import SweepOptions, run_sweep  # the table and the backends: only to run

    keep = '' if args.keep_bags is None else (args.keep_bags or str(table.with_name(f'{table.stem}_bags')))
    options = SweepOptions(workers=args.jobs, ray=args.ray, graph=args.graph, keep_bags=keep, domains=domains,
                           overwrite=args.overwrite, retry_failed=args.retry_failed, quiet=args.quiet)
    try:
        result = run_sweep(sweep, table, options)
    except (ClosedChainError, ValueError) as err:
        print(f'sweep: error: {err}', file=sys.stderr)
        return EXIT_USAGE
    except (BrokenProcessPool, RuntimeError, TimeoutError) as err:  # a worker died, the backend failed
        print(f'sweep: failed: {err}', file=sys.stderr)
        return EXIT_FAILED
    counts = ', '.join(f'{k} {v}' for k, v in sorted(result.counts.items()))
    print(f'[sweep] {result.table}: {sum(result.counts.values())} of {result.total} rows ({counts}); '
          f'{result.ran} run now', file=sys.stderr, flush=True)
    if result.signum is not None:
        print('[sweep] interrupted: the finished rows are kept; run the same command to resume', file=sys.stderr)
        return 128 + result.signum
    return EXIT_OK if result.counts.get('ok', 0) == result.total else EXIT_FAILED_RUNS
