"""Regenerate (or check) the committed URDF files of both robots from their description objects.

Usage::

    python -m closed_chain_sim.visuals.generate           # rewrite urdf/diamond.urdf, urdf/octopod.urdf
    python -m closed_chain_sim.visuals.generate --check   # exit 1 if a committed file differs

The files describe the thesis robots (``APPENDIX_B``, ``default_params()``); a run with other
parameters publishes its own URDF on ``/robot_description``.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]


def urdf_texts() -> dict[str, Callable[[], str]]:
    """File name -> generator of its text (thesis robots)."""
    from diamond_ros.visuals.urdf import diamond_urdf
    from octopod_ros.visuals.urdf import octopod_urdf

    return {'diamond.urdf': diamond_urdf, 'octopod.urdf': octopod_urdf}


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
