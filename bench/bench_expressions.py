"""Bounded expression handling (docs/decisions/octopod-planning-bounded-expressions.md): wall time
and work of the largest expressions each family can reach, side by side with the thesis plane and line.

Each case is a height field F = z − f(x, y) with the curve (γ, 0, f(γ, 0)) on it, so the whole
chain runs: parse, ∇F, ∇F(r(γ)) and r(γ) differentiated three times, compiled, validated on the
arc-length table and planned for 2 s (γf = 1). Families grow until refused; the table prints, per
family, the largest accepted size and the first refused one, and for two families the largest
accepted size again with γf = 0.07, where the table behind γ0 reaches its cap (8 n_panels panels).
CPU time is the figure to compare on a shared machine; wall time follows the load.

    python bench/bench_expressions.py [--quick]
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from collections.abc import Callable
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from closed_chain_sim.core.errors import ClosedChainError
from octopod_ros.core import Surface, WalkConfig, plan_walk
from octopod_ros.core.planning import expressions
from octopod_ros.core.planning.expressions import MAX_WORK

#: f(X, Y) of size k per family (X, Y: placeholders for x, y on the surface, γ, 0 on the curve)
FAMILIES: dict[str, Callable[[int], str]] = {
    'bumps': lambda k: ' + '.join(f'0.01*exp(-((X - {i % 5})**2 + (Y - {i % 3})**2)/0.{i % 9 + 1})' for i in range(k)),
    'nested sin': lambda k: '0.01*' + 'sin(' * k + 'X' + ')' * k,
    'product': lambda k: '0.01*' + '*'.join(f'cos({i + 1}*X + {i % 4}*Y)' for i in range(k)),
    'exp tower': lambda k: '0.01*' + 'exp(' * k + '0.1*X' + ')' * k,
    'atan2 nest': lambda k: '0.01*' + 'atan2(' * k + 'X' + ', 2 + Y)' * k,
    'polynomial': lambda k: ' + '.join(f'0.001*X**{i % 7 + 1}*Y**{i % 5}' for i in range(k)),
    'powers': lambda k: ' + '.join(f'0.001*(X**2 + {i + 2})**{i % 5 + 0.5}*(Y**2 + 3)**0.7' for i in range(k)),
    'sqrt nest': lambda k: '0.01*' + 'sqrt(1 + ' * k + 'X**2 + Y**2' + ')' * k,
}


def run(f: str, gamma_f: float = 1.0) -> tuple[str, float, float, int]:
    """(outcome, wall and CPU time [s], work [nodes]) of one height field: the surface's and the body
    path's when planned, the surface's alone when the path is refused."""
    t0, c0 = time.perf_counter(), time.process_time()
    used = 0
    try:
        surface = Surface('z - (' + f.replace('X', 'x').replace('Y', 'y') + ')')
        used = surface.work
        curve = ('gamma', '0', f.replace('X', 'gamma').replace('Y', '0'))
        plan = plan_walk(WalkConfig(surface=surface, curve=curve, duration=2.0, gamma_f=gamma_f))
        used += plan.path.work
        outcome = 'ok'
    except ClosedChainError as err:
        outcome = 'too complex' if 'too complex' in str(err) else f'refused: {str(err)[:60]}'
    return outcome, time.perf_counter() - t0, time.process_time() - c0, used


def _row(label: str, result: tuple[str, float, float, int]) -> None:
    outcome, wall, cpu, used = result
    per = f'{1e6 * cpu / used:7.0f}' if used else '      -'
    print(f'{label:28s} {outcome[:40]:40s} {wall:7.2f} {cpu:7.2f} {used:7d} {per}')


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--quick', action='store_true', help='sizes step by one (default: x1.5 beyond 4)')
    args = parser.parse_args()
    print(f'load average {os.getloadavg()[0]:.2f}; work budget MAX_WORK = {MAX_WORK} nodes per build '
          '(surface, body path; work = their sum)')
    print(f'{"case":28s} {"outcome":40s} {"wall s":>7s} {"cpu s":>7s} {"work":>7s} {"us/node":>7s}')
    base = run('0*X')
    _row('baseline: plane z, line', base)
    worst = (0.0, 0.0)
    for name, family in FAMILIES.items():
        k, last_ok, result = 1, None, base
        while len(family(k)) < expressions.MAX_LENGTH - 10:
            result = run(family(k))
            worst = (max(worst[0], result[1]), max(worst[1], result[2]))
            if result[0] != 'ok':
                break
            last_ok = (k, result)
            k = k + 1 if args.quick or k < 4 else int(k * 1.5)
        if last_ok is not None:
            _row(f'{name} k={last_ok[0]}', last_ok[1])
        if result[0] != 'ok':
            _row(f'{name} k={k}', result)
        if last_ok is not None and name in ('bumps', 'polynomial'):  # the arc-length table at its cap
            result = run(family(last_ok[0]), gamma_f=0.07)
            worst = (max(worst[0], result[1]), max(worst[1], result[2]))
            _row(f'{name} k={last_ok[0]} gamma_f=0.07', result)
    print(f'worst: wall {worst[0]:.2f} s, cpu {worst[1]:.2f} s (baseline wall {base[1]:.2f} s, cpu {base[2]:.2f} s); '
          f'load average {os.getloadavg()[0]:.2f}')


if __name__ == '__main__':
    main()
