"""SIGINT at any moment of a run ends it with exit 130 and a closed bag,
without a traceback or a FATAL callback exception (SIGTERM: 143), in-process and in --processes."""

from __future__ import annotations

import signal
from pathlib import Path

import pytest
from helpers.rosutil import RunnerProcess
from rosbags.highlevel import AnyReader

pytestmark = [pytest.mark.slow, pytest.mark.ros]

# moment -> the output line that marks it: the nodes start; tick 0 (the first progress line);
# 2 s of wall time later (the second progress line)
MOMENTS = {'start': 'starting', 'ticking': ': tick 0/', 'later': ': tick '}
RUN = ['diamond', '--duration', '20']  # 2001 ticks: several seconds of wall time (the 2nd progress line comes 2 s in)


def _interrupt(tmp_path: Path, domain: int, args: list[str], marker: str, sig: int, times: int = 1
               ) -> tuple[int, str, Path | None]:
    run = RunnerProcess([*args, '--output-dir', str(tmp_path)], domain)
    try:
        run.wait_for(marker, nth=2 if marker == MOMENTS['later'] else 1)
        for _ in range(times):  # a second signal lands in the shutdown the first one started
            run.proc.send_signal(sig)
        code, out = run.finish()
    finally:
        run.kill()
    return code, out, next(tmp_path.iterdir(), None)  # none if stopped before the recorder opened it


@pytest.mark.parametrize('moment', list(MOMENTS))
@pytest.mark.parametrize('repeat', [0, 1])
def test_sigint_ends_with_130_and_a_closed_bag(tmp_path: Path, domain_id: int, moment: str, repeat: int) -> None:
    code, out, bag = _interrupt(tmp_path, domain_id, RUN, MOMENTS[moment], signal.SIGINT)
    assert code == 130, out
    for noise in ('Traceback', 'FATAL', 'Exception in', 'Unable to convert'):
        assert noise not in out, out
    assert 'run_graph: interrupted (the bag so far is closed)' in out
    if moment == 'start' and bag is None:
        return
    assert bag is not None
    with AnyReader([bag]) as reader:      # a valid, closed bag: metadata and summary written
        counts = {c.topic: c.msgcount for c in reader.connections}
    if moment == 'later':                 # 2 s into the run: a prefix of it is in the bag
        assert counts['/clock'] > 0


@pytest.mark.parametrize(('moment', 'sig', 'times', 'code'), [
    ('start', signal.SIGINT, 1, 130), ('ticking', signal.SIGINT, 2, 130), ('ticking', signal.SIGTERM, 1, 143)])
def test_processes_mode_interrupt(tmp_path: Path, domain_id: int, moment: str, sig: int, times: int,
                                  code: int) -> None:
    got, out, bag = _interrupt(tmp_path, domain_id, [*RUN, '--processes'], MOMENTS[moment], sig, times)
    assert got == code, out
    for noise in ('Traceback', 'FATAL', 'Exception in', 'Unable to convert'):
        assert noise not in out, out
    if bag is not None:
        with AnyReader([bag]):
            pass
