"""The node processes of a --processes run die with the runner whatever kills it
(SIGKILL included), and a next run on the same domain records exactly its own messages."""

from __future__ import annotations

import os
import select
import signal
import time
from pathlib import Path

import pytest
from helpers.rosutil import RunnerProcess

from closed_chain_sim.runtime.runner import run_spec
from diamond_ros.graph import KINEMATIC_TICK_TOPICS
from diamond_ros.runspec import DiamondRun

pytestmark = [pytest.mark.ros]


def _stat(pid: int) -> list[str] | None:
    try:
        text = Path(f'/proc/{pid}/stat').read_text()
    except OSError:
        return None
    return text[text.rindex(')') + 2:].split()  # state, ppid, ...


def _children(pid: int) -> list[int]:
    return [int(p.name) for p in Path('/proc').iterdir()
            if p.name.isdigit() and (st := _stat(int(p.name))) is not None and int(st[1]) == pid]


def _alive(pid: int) -> bool:
    st = _stat(pid)
    return st is not None and st[0] not in ('Z', 'X')  # a zombie is dead (its new parent may not reap it)


def test_sigkill_of_the_runner_kills_its_node_processes(tmp_path: Path, domain_id: int) -> None:
    run = RunnerProcess(['diamond', '--graph', 'kinematics', '--duration', '60', '--processes',
                         '--output-dir', str(tmp_path / 'killed')], domain_id)
    children: list[int] = []
    try:
        run.wait_for(': tick 0/')
        children = _children(run.proc.pid)
        assert len(children) == 3 and all(_alive(pid) for pid in children)  # trajectory, IK, visuals nodes
        exits = [os.pidfd_open(pid) for pid in children]  # readable once the process has exited
        run.proc.send_signal(signal.SIGKILL)
        run.proc.wait(timeout=30)
        pending, deadline = list(exits), time.monotonic() + 30.0  # the timeout is a safety net
        while pending and time.monotonic() < deadline:
            ready, _, _ = select.select(pending, [], [], deadline - time.monotonic())
            pending = [fd for fd in pending if fd not in ready]
        for fd in exits:
            os.close(fd)
        assert not any(_alive(pid) for pid in children), 'node processes outlived the runner'
    finally:
        run.kill()
        for pid in children:  # never leave orphans behind, even when the test fails
            if _alive(pid):
                os.kill(pid, signal.SIGKILL)
    result = run_spec(DiamondRun.of(graph='kinematics', duration=0.5, output_dir=str(tmp_path / 'next'),
                                    domain_id=domain_id))
    # exactly this run's messages: 51 ticks per topic, the robot description once, and one periodic OK
    # status per node (three nodes)
    assert result.counts == {**dict.fromkeys(KINEMATIC_TICK_TOPICS, 51), '/robot_description': 1, '/diagnostics': 3}
    assert not result.failures
