"""A node that fails at tick 0 (or at any tick) releases the tick, the run
ends, and the summary and the exit code say that ticks failed (3; --allow-failures: 0); the
failures are counted in --processes mode too."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from diagnostic_msgs.msg import DiagnosticStatus
from helpers.rosutil import run_runner

from closed_chain_sim.runtime.bags.bag_reader import read_bag
from closed_chain_sim.runtime.runner import run_spec
from octopod_ros.runspec import OctopodRun

pytestmark = [pytest.mark.slow, pytest.mark.ros]

# body 1 m above the ground: no leg reaches it, the IK fails at every tick from tick 0 (thesis
# walk of 1 s at 100 Hz, 0.075 m along the line)
UNREACHABLE = {'duration': 1.0, 'gamma_f': 0.075, 'body_height': 1.0}
TICKS = 101


@pytest.mark.parametrize('processes', [False, True], ids=['in_process', 'processes'])
def test_failure_at_tick_0_releases_every_tick(tmp_path: Path, domain_id: int, processes: bool) -> None:
    result = run_spec(OctopodRun.of(**UNREACHABLE, output_dir=str(tmp_path), domain_id=domain_id, processes=processes,
                                    timeout=120.0))
    assert sorted(result.failures) == list(range(TICKS))        # tick 0 included
    assert result.errors == TICKS and not result.ok
    assert re.match(r'/octopod_ik: octopod IK at t = 0\.000 s: leg 1 theta19 .*no real solution', result.failures[0])
    assert result.counts['/clock'] == TICKS                      # each tick published once, none re-sent
    assert result.counts['/octopod/joint_states'] == 0
    reports = list(read_bag(result.bag, ['/diagnostics']))
    errors = [r.t_ns for r in reports if any(s.level == DiagnosticStatus.ERROR for s in r.msg.status)]
    assert errors == [k * 10_000_000 for k in range(TICKS)]  # one ERROR report per tick, from tick 0
    assert len(reports) > TICKS  # besides them, the nodes' periodic OK statuses
    assert f'{TICKS} failed ticks, first at t = 0.000 s: /octopod_ik' in result.summary()


def test_plant_failure_mid_run_exits_3_unless_allowed(tmp_path: Path, domain_id: int) -> None:
    """T1 open loop: the replayed torques drive the plant out of the safe workspace mid-path
    (docs/decisions/diamond-stop-on-margin.md); every tick from there on is reported, the summary says so, exit 3."""
    args = ['diamond', '--set', 'T1', '--output-dir', str(tmp_path)]
    proc = run_runner(args, domain_id)
    assert proc.returncode == 3, proc.stdout + proc.stderr
    found = re.search(r'(\d+) failed ticks, first at t = (\d\.\d+) s: /diamond_plant: plant stopped at', proc.stdout)
    assert found, proc.stdout
    n, first = int(found[1]), float(found[2])
    assert 0.5 < first < 2.9 and n == 301 - round(first * 100)  # every tick from the failure to the end
    assert f'run_graph: {n} failed tick(s): exit 3 (--allow-failures accepts them)' in proc.stderr
    proc = run_runner([*args, '--overwrite', '--allow-failures'], domain_id)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert f'{n} failed ticks' in proc.stdout and 'Traceback' not in proc.stderr
