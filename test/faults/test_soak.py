"""Long runs stay flat (docs/reliability.md, "Long runs"): ``bench/bench_soak.py`` run as a user
runs it, its figures checked against the goals.

Before: nothing showed that a long run keeps its memory, per-tick time and bag writing flat. The
short variant (in the default run) is 30 s of the octopod walk (the dynamics graph: its markers
are bounded from the first tick, where the diamond's tool trace fills for 20 s): memory after 10 s
of warm-up within the goal (30 s: the dynamics graph runs at about 3 ms a tick, and 10 s of it ended
within a few seconds of wall time, too few samples past the warm-up to judge); its bag rate and
tick time are printed, not checked (MCAP's chunking and a shared CI machine make them noise at
this length). The soaks themselves
(one hour of diamond, ten minutes of octopod plant) are marked soak: outside the default run,
`pytest -m soak` runs them. Their per-tick time is judged on the run's CPU time per tick (its
process's user + system time): the machine is shared, and wall time per tick follows the other
jobs' load; the bench prints it beside. Each soak keeps its samples in its ``tmp_path``
(``soak.json``; ``bench/bench_soak.py figures FILE`` prints the figures again).
"""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest
from helpers.rosutil import REPO, subprocess_env

pytestmark = pytest.mark.ros

BENCH = [sys.executable, str(REPO / 'bench' / 'bench_soak.py')]


def _soak(domain: int, args: list[str], timeout: float) -> dict[str, float]:
    proc = subprocess.run([*BENCH, *args], env=subprocess_env(domain), capture_output=True, text=True,
                          timeout=timeout, check=False)
    out = proc.stdout
    assert proc.returncode == 0 and '(exit 0)' in out, out + proc.stderr[-2000:]
    growth = re.search(r'growth ([+-]\d+\.\d+) %', out)
    # the tick, size and rate figures are nan when the run holds too few tick lines (a short run that
    # ends within seconds of wall time): only the soaks check them, and nan fails their bounds
    tick = re.search(r'CPU per tick: first window \S+ ms, last window \S+ ms: ([+-](?:\d+\.\d+|nan)) %', out)
    dev = re.search(r'max deviation from a straight line (\d+\.\d+|nan) %', out)
    rates = re.search(r'(\d+\.\d+|nan) kB per sim s in the first half, (\d+\.\d+|nan) in the second', out)
    assert growth and tick and dev and rates, out
    print(out)  # the figures, for `pytest -s` and the log of a failure
    return {'rss': float(growth.group(1)), 'tick': float(tick.group(1)), 'size': float(dev.group(1)),
            'rates': float(rates.group(2)) / float(rates.group(1)) - 1.0}


def test_a_short_octopod_run_keeps_memory_and_bag_writing_flat(domain_id: int) -> None:
    fig = _soak(domain_id, ['--robot', 'octopod', '--duration', '30', '--warmup', '10', '--window', '5',
                            '--sample', '0.5', '--run-args', '--graph dynamics'], 600.0)
    assert fig['rss'] <= 5.0
    # the bag's rate is printed, not checked, at this length: the file grows a whole MCAP chunk (0.5 s of sim,
    # its chunk span) at a time and is sampled every 0.5 wall s, so halves of 10 sim s
    # differ by up to a third from quantisation alone (measured 19 % and 33 % on a loaded machine);
    # the soaks check it (2 %)


@pytest.mark.slow
@pytest.mark.soak
def test_one_hour_of_diamond_stays_flat(domain_id: int, tmp_path: Path) -> None:
    fig = _soak(domain_id, ['--robot', 'diamond', '--duration', '3600', '--sample', '5',
                            '--samples', str(tmp_path / 'soak.json')], 4 * 3600.0)
    assert fig['rss'] <= 5.0 and abs(fig['tick']) <= 10.0 and fig['size'] <= 2.0 and abs(fig['rates']) <= 0.02


@pytest.mark.slow
@pytest.mark.soak
def test_ten_minutes_of_octopod_plant_stay_flat(domain_id: int, tmp_path: Path) -> None:
    # the soak measures flatness: a 45 m walk drifts more than the default 1 m workspace bound
    fig = _soak(domain_id, ['--robot', 'octopod', '--duration', '600', '--sample', '5',
                            '--samples', str(tmp_path / 'soak.json'),
                            '--run-args', '--workspace-offset 1000'], 4 * 3600.0)
    assert fig['rss'] <= 5.0 and abs(fig['tick']) <= 10.0 and fig['size'] <= 2.0 and abs(fig['rates']) <= 0.02
