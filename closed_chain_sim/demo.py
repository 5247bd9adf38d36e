"""``make demo``: the main job of the project, every robot's demo graphs (see README)."""

from __future__ import annotations

import argparse
import sys
import time


def main(argv: list[str] | None = None) -> int:
    """Run the demos; exit 0 with the bags and figures under ``--output-dir``."""
    parser = argparse.ArgumentParser(prog='closed_chain_sim.demo')
    parser.add_argument('--output-dir', default='output')
    parser.add_argument('--robot', choices=['all', 'diamond', 'octopod'], default='all')
    parser.add_argument('--octopod-duration', type=float, default=None,
                        help='walk duration [s] (default: the octopod demo default; 40 = the whole thesis walk)')
    args = parser.parse_args(argv)
    from closed_chain_sim.runtime.env import ensure_local_dds

    ensure_local_dds()
    wall0 = time.monotonic()
    results = []
    if args.robot in ('all', 'diamond'):
        from diamond_ros.demo import run_demo as diamond_demo

        results += diamond_demo(f'{args.output_dir}/diamond')
    if args.robot in ('all', 'octopod'):
        from octopod_ros.demo import DEFAULT_DURATION
        from octopod_ros.demo import run_demo as octopod_demo

        results.append(octopod_demo(f'{args.output_dir}/octopod', args.octopod_duration or DEFAULT_DURATION))
        from octopod_ros.plant_demo import run_plant_demo

        results += run_plant_demo(f'{args.output_dir}/octopod', args.octopod_duration or DEFAULT_DURATION)
    print(f'demo: {len(results)} runs, {sum(r.total for r in results)} messages, '
          f'{time.monotonic() - wall0:.1f} s wall, output in {args.output_dir}/', flush=True)
    return 0


if __name__ == '__main__':
    sys.exit(main())
