"""A robot that falls over is not a success (docs/decisions/octopod-plant-outcomes.md).

Before: ``octopod --graph plant --duration 3`` (the 3 m walk squeezed into 3 s) and
``--effort-limit 0.001`` (drives with no torque) ended with module 1 at -0.15 m and -0.23 m
against a planned 0.20 m, printed the usual summary and exited 0; ``--internal-rate-hz 10`` was
refused with a message about ``rate_hz`` and ``contact_solref[0]``, neither of which ``--help``
shows. Now both runs end as fell (exit 5) at the tick the fall is seen, with one line saying when,
which module, its tilt and the feet in contact, the same status in the bag's ``/diagnostics``;
the step is refused naming the option the user typed and its valid range.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from helpers.rosutil import run_runner

from closed_chain_sim.runtime.bags.bag_reader import read_bag
from closed_chain_sim.runtime.runner import EXIT_OUTCOME, EXIT_USAGE

pytestmark = pytest.mark.plant

PLANT = ['octopod', '--graph', 'plant']
FELL = re.compile(r'run_graph: fell at t = (\d+\.\d+) s: module [12] (tilted|sank|stood on) .* \(tilt \d+\.\d deg, '
                  r'CG \d\.\d{3} m (below|above) plan, \d of 8 feet in contact\): exit 5')


def test_a_step_too_long_for_the_contacts_is_refused_naming_the_option(tmp_path: Path, domain_id: int) -> None:
    proc = run_runner([*PLANT, '--internal-rate-hz', '10', '--output-dir', str(tmp_path / 'out')], domain_id)
    line = proc.stderr.strip().splitlines()[-1]
    assert proc.returncode == EXIT_USAGE, proc.stderr
    assert line.startswith('run_graph: error: --internal-rate-hz = 10 Hz is too low: ')
    assert 'valid range: --internal-rate-hz >= 500 Hz' in line
    assert 'contact_solref' not in line and not re.search(r'(?<!-)\brate_hz\b', line)
    assert not (tmp_path / 'out').exists()


def _fell(tmp_path: Path, domain_id: int, args: list[str]) -> float:
    proc = run_runner([*PLANT, *args, '--output-dir', str(tmp_path)], domain_id, timeout=300.0)
    assert proc.returncode == EXIT_OUTCOME['fell'], proc.stdout + proc.stderr
    lines = [x for x in proc.stderr.splitlines() if x.startswith('run_graph:')]
    assert len(lines) == 1 and FELL.fullmatch(lines[0]), lines
    t_fell = float(FELL.fullmatch(lines[0]).group(1))  # type: ignore[union-attr]
    summary = proc.stdout.strip().splitlines()[-1]
    assert f'fell at t = {t_fell:.3f} s' in summary
    assert 'stalled' not in proc.stdout + proc.stderr
    (bag,) = [p for p in tmp_path.iterdir() if p.is_dir()]
    reports = [{kv.key: kv.value for kv in s.values} for r in read_bag(bag, ['/diagnostics']) for s in r.msg.status]
    assert next(r for r in reports if r.get('outcome') == 'fell')['t'] == f'{t_fell:.3f}'
    last = max(r.t_ns for r in read_bag(bag, ['/octopod/tracking_error']))
    assert last * 1e-9 < t_fell  # the run ended at the fall: no tick of the plant after it
    return t_fell


# the baseline drives (--controller closed_loop) walk the thesis gait, which any duration admits; the
# default balance controller's balanced gait refuses a walk shorter than its two 5 s ramps up-front
BASELINE = ['--controller', 'closed_loop']


def test_drives_without_torque_end_as_fell(tmp_path: Path, domain_id: int) -> None:
    assert _fell(tmp_path, domain_id, [*BASELINE, '--effort-limit', '0.001', '--duration', '2']) < 1.0


@pytest.mark.slow
def test_the_walk_squeezed_into_3_s_ends_as_fell(tmp_path: Path, domain_id: int) -> None:
    assert _fell(tmp_path, domain_id, [*BASELINE, '--duration', '3']) < 3.0


def test_the_walk_squeezed_into_3_s_is_refused_by_the_balanced_gait_naming_the_option(tmp_path: Path,
                                                                                     domain_id: int) -> None:
    proc = run_runner([*PLANT, '--duration', '3', '--output-dir', str(tmp_path / 'out')], domain_id)
    line = proc.stderr.strip().splitlines()[-1]
    assert proc.returncode == EXIT_USAGE, proc.stderr
    assert line.startswith('run_graph: error: ') and '--duration / 2 = 1.5 s' in line, line
    assert not (tmp_path / 'out').exists()


@pytest.mark.slow
def test_a_walk_too_fast_for_the_balance_controller_ends_as_fell_naming_its_failure(tmp_path: Path,
                                                                                   domain_id: int) -> None:
    """The default controller on the 3 m walk in 10 s (four times the thesis speed): at t = 3.5 s
    the measured legs no longer close (the controller fails). Before, the controller then sent
    nothing, the plant waited and the run ended after the stall timeout as an internal failure
    (exit 1); now the drives are released, the plant goes on to its outcome, and the run exits 5
    with the controller's failure in the summary."""
    t_fell = _fell(tmp_path, domain_id, ['--duration', '10'])
    proc_summary = next(p for p in tmp_path.iterdir() if p.is_dir())
    reports = [s.message for r in read_bag(proc_summary, ['/diagnostics']) for s in r.msg.status]
    failed = [m for m in reports if 'the controller failed, it stops (drives released)' in m]
    assert failed, reports[-5:]
    assert t_fell < 10.0
