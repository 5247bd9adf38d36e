"""Regenerate (or check) the committed URDF files of the registered robots from their description
objects (each robot's registry entry gives its URDF, :attr:`~closed_chain_sim.runtime.graph.registry.Robot.urdf`).

Usage::

    python -m closed_chain_sim.visuals.generate           # rewrite urdf/<robot>.urdf of every robot
    python -m closed_chain_sim.visuals.generate --check   # exit 1 if a committed file differs

The files describe the thesis robots; a run with other parameters publishes its own URDF on
``/robot_description``.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]


def urdf_texts() -> dict[str, Callable[[], str]]:
    """File name -> generator of its text, for every registered robot with a URDF.

    Raises:
        RegistryError: no robot is registered (package metadata missing).
    """
    from closed_chain_sim.runtime.graph.registry import robots

    return {f'{name}.urdf': entry.urdf for name, entry in robots().items() if entry.urdf is not None}


def main(argv: list[str] | None = None) -> int:
    """Write the files (default) or compare them (``--check``); return the exit code."""
    parser = argparse.ArgumentParser(prog='python -m closed_chain_sim.visuals.generate',
                                     description=__doc__.split('\n\n')[0])
    parser.add_argument('--check', action='store_true', help='compare instead of writing; exit 1 on a difference')
    parser.add_argument('--out-dir', type=Path, default=REPO / 'urdf', help='default: the repository urdf/')
    args = parser.parse_args(argv)
    stale = []
    for name, make in urdf_texts().items():
        path = args.out_dir / name
        text = make()
        if args.check:
            if not path.is_file() or path.read_text(encoding='utf-8') != text:
                stale.append(str(path))
        else:
            args.out_dir.mkdir(parents=True, exist_ok=True)
            path.write_text(text, encoding='utf-8')
            print(path)
    if stale:
        print(f'stale URDF (regenerate with python -m closed_chain_sim.visuals.generate): {", ".join(stale)}',
              file=sys.stderr)
        return 1
    return 0


if __name__ == '__main__':
    sys.exit(main())
