"""Runs that share a machine stay apart (docs/decisions/reliability-run-isolation.md).

Before: every run without ``--domain-id`` used the environment's ROS domain, so two runs started
together each recorded the other's messages (8,470 instead of 3,633 in a diamond bag) and both
exited 0. Now each run leases a free domain id of ``--domain-pool``: runs started at once, mixed
robots, in one process and one process per node, each give the bag of the same run alone,
message for message; a forced domain that another graph uses is refused, naming that graph.
"""

from __future__ import annotations

import subprocess
from pathlib import Path

import pytest
import yaml
from helpers.bagcompare import same_payloads
from helpers.rosutil import RUNNER, RunnerProcess, run_runner, subprocess_env

from closed_chain_sim.runtime.runner import run_spec
from diamond_ros.runspec import DiamondRun
from octopod_ros.runspec import OctopodRun

pytestmark = pytest.mark.ros

DIAMOND = ['diamond', '--duration', '0.5']
OCTOPOD = ['octopod', '--duration', '0.5']


def _start_all(runs: list[tuple[list[str], Path]], domain: int) -> list[subprocess.Popen[str]]:
    """Every run's command line started at once, all with the same environment (one ROS_DOMAIN_ID)."""
    return [subprocess.Popen([*RUNNER, *args, '--output-dir', str(out)], env=subprocess_env(domain),
                             stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True) for args, out in runs]


def _solo_bags(tmp_path: Path) -> dict[str, Path]:
    """Each robot's run alone (in this process; a bag is the same in every process layout)."""
    return {'diamond': run_spec(DiamondRun.of(duration=0.5, output_dir=str(tmp_path / 'solo'))).bag,
            'octopod': run_spec(OctopodRun.of(duration=0.5, output_dir=str(tmp_path / 'solo'))).bag}


def _check_concurrent(tmp_path: Path, domain: int, runs: list[list[str]]) -> None:
    solo = _solo_bags(tmp_path)
    outs = [(args, tmp_path / f'run{i}') for i, args in enumerate(runs)]
    procs = _start_all(outs, domain)
    domains = set()
    for (args, out), proc in zip(outs, procs, strict=True):
        text, _ = proc.communicate(timeout=300)
        assert proc.returncode == 0, text
        (bag,) = [p for p in out.iterdir() if p.is_dir()]
        robot = args[0]
        assert bag.name == solo[robot].name
        assert same_payloads(bag, solo[robot], processes='--processes' in args) == [], (args, text)
        meta = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
        domains.add(meta['custom_data']['ros_domain_id'])
        assert f"ROS domain {meta['custom_data']['ros_domain_id']}" in text  # the summary line says it
    assert len(domains) == len(runs)  # each run held a domain of its own


def test_two_default_runs_at_once_record_only_their_own_messages(tmp_path: Path, domain_id: int) -> None:
    _check_concurrent(tmp_path, domain_id, [DIAMOND, [*DIAMOND, '--processes']])


@pytest.mark.slow
def test_eight_runs_at_once_each_equal_the_run_alone(tmp_path: Path, domain_id: int) -> None:
    runs = [DIAMOND, DIAMOND, DIAMOND, [*DIAMOND, '--processes'], [*DIAMOND, '--processes'],
            OCTOPOD, OCTOPOD, [*OCTOPOD, '--processes']]
    _check_concurrent(tmp_path, domain_id, runs)


def test_a_forced_domain_in_use_is_refused_naming_the_other_graph(tmp_path: Path, domain_id: int) -> None:
    first = RunnerProcess(['diamond', '--duration', '60', '--domain-id', str(domain_id),
                           '--output-dir', str(tmp_path / 'first')], domain_id)
    try:
        first.wait_for('tick 0/')
        proc = run_runner([*OCTOPOD, '--domain-id', str(domain_id), '--output-dir', str(tmp_path / 'second')],
                          domain_id)
        lines = proc.stderr.strip().splitlines()
        assert proc.returncode == 2, proc.stdout + proc.stderr
        assert lines[-1].startswith(f'run_graph: error: --domain-id {domain_id}: another graph runs on ROS domain '
                                    f'{domain_id} (nodes '), lines
        # the other graph named by the nodes and topics discovered within the probe (on a loaded machine
        # its clock may be all that is seen yet)
        assert 'sim_clock' in lines[-1] and '/clock' in lines[-1]
        assert not (tmp_path / 'second').exists() or not any((tmp_path / 'second').iterdir())  # nothing created
    finally:
        first.kill()
