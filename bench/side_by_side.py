"""Run a bench script on a baseline commit and on this tree, interleaved, in one run.

Speed figures on the shared machine move with its load; a change is judged by the same bench run
on the code before and after within minutes of each other, alternating (A B, B A, ...), with the
load average printed beside every run.  The baseline's tree is checked out with
``git worktree add --detach`` into a temporary folder (removed afterwards) and gets this tree's
``.venv``, ``install`` and package metadata; each run sees only its own tree on ``PYTHONPATH`` (node
processes too).

Usage: ``python bench/side_by_side.py [--baseline REV] [--rounds N] [--script this] -- bench/bench_graph.py
--robots diamond --modes events`` (from the repository root, after ``. scripts/env.sh``; ``--script
this`` runs this tree's version of the bench on both trees, where it runs on the baseline's code).
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
SHARED = ('.venv', 'install', 'closed_chain_sim.egg-info')  # not in git: linked into the baseline tree


def tree_env(tree: Path) -> dict[str, str]:
    """This environment with ``tree`` instead of this repository on ``PYTHONPATH``."""
    env = os.environ.copy()
    parts = [p for p in env.get('PYTHONPATH', '').split(os.pathsep) if p and Path(p).resolve() != REPO]
    env['PYTHONPATH'] = os.pathsep.join([str(tree), *parts])
    return env


@contextmanager
def baseline_tree(rev: str) -> Iterator[Path]:
    """A detached git worktree of ``rev`` in a temporary folder, with this tree's :data:`SHARED`
    linked in; removed afterwards."""
    base = Path(tempfile.mkdtemp(prefix='bench_baseline_')) / 'tree'
    subprocess.run(['git', 'worktree', 'add', '--detach', '--quiet', str(base), rev], cwd=REPO, check=True)
    try:
        for name in SHARED:
            if (REPO / name).exists() and not (base / name).exists():
                (base / name).symlink_to((REPO / name).resolve())
        yield base
    finally:
        subprocess.run(['git', 'worktree', 'remove', '--force', str(base)], cwd=REPO, check=False)
        shutil.rmtree(base.parent, ignore_errors=True)


def run(label: str, tree: Path, command: list[str]) -> None:
    """Run ``command`` (a script path relative to the repository, then its arguments) in ``tree``."""
    load = '{:.2f} {:.2f} {:.2f}'.format(*os.getloadavg())
    print(f'\n=== {label} ({tree}), load average {load} at the start', flush=True)
    script, *args = command
    done = subprocess.run([sys.executable, str(tree / script), *args], cwd=tree, env=tree_env(tree), check=False)
    if done.returncode:
        print(f'=== {label}: exit code {done.returncode}', flush=True)


def main() -> None:
    """Parse the options; check the baseline out; run both trees ``--rounds`` times, alternating."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--baseline', default=None,
                        help='commit or branch to compare against (default: where HEAD left main, git merge-base)')
    parser.add_argument('--rounds', type=int, default=2, help='runs of each tree, alternating which goes first')
    parser.add_argument('--script', choices=('each', 'this'), default='each',
                        help="the bench script of each tree, or this tree's on both")
    parser.add_argument('command', nargs=argparse.REMAINDER, help='-- bench script (relative path) and arguments')
    args = parser.parse_args()
    command = args.command[1:] if args.command[:1] == ['--'] else args.command
    if not command:
        parser.error('give the bench to run after --')
    baseline = args.baseline or subprocess.run(['git', 'merge-base', 'HEAD', 'main'], cwd=REPO, capture_output=True,
                                               text=True, check=True).stdout.strip()
    rev = subprocess.run(['git', 'rev-parse', '--short', baseline], cwd=REPO, capture_output=True, text=True,
                         check=True).stdout.strip()
    head = subprocess.run(['git', 'rev-parse', '--short', 'HEAD'], cwd=REPO, capture_output=True, text=True,
                          check=True).stdout.strip()
    with baseline_tree(rev) as base:
        if args.script == 'this':  # the same bench text on both trees (it must run on the baseline's code)
            shutil.copy2(REPO / command[0], base / command[0])
        trees = [(f'baseline {args.baseline or "merge-base with main"} ({rev})', base),
                 (f'this tree (HEAD {head} + changes)', REPO)]
        for k in range(args.rounds):
            for label, tree in trees if k % 2 == 0 else trees[::-1]:
                run(label, tree, command)


if __name__ == '__main__':
    main()
