"""Runner user errors: a refused run touches nothing on disk; every user error is one
line naming the parameter or path, exit 2, no traceback; an existing bag is replaced only with
--overwrite, a directory that is not a bag never."""

from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
from helpers.rosutil import RUNNER, run_runner, subprocess_env
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore

pytestmark = [pytest.mark.slow, pytest.mark.ros]

RUN = 'T2_right_to_left_0.1s'  # run name of `runner diamond --graph kinematics --duration 0.1`
KINEMATICS = ['diamond', '--graph', 'kinematics', '--duration', '0.1']


def _good_bag(path: Path) -> dict[str, str]:
    """A small valid bag at ``path``; its files' digests."""
    store = get_typestore(Stores.ROS2_JAZZY)
    Float64 = store.types['std_msgs/msg/Float64']
    with Writer(path, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        conn = writer.add_connection('/x', Float64.__msgtype__, typestore=store)
        for k in range(3):
            writer.write(conn, k, store.serialize_cdr(Float64(data=np.float64(k)), Float64.__msgtype__))
    return _digests(path)


def _digests(path: Path) -> dict[str, str]:
    return {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in sorted(path.iterdir())}


def _one_clean_line(proc: subprocess.CompletedProcess[str], code: int, *fragments: str) -> None:
    err = proc.stderr.strip()
    assert proc.returncode == code, proc.stdout + proc.stderr
    assert 'Traceback' not in proc.stdout + proc.stderr, proc.stderr
    assert len(err.splitlines()) == 1, err
    for fragment in fragments:
        assert fragment in err, err


@pytest.mark.parametrize(('args', 'fragments'), [
    (['diamond', '--duration', '-1'], ['parameter duration = -1.0 s: must be > 0']),
    (['diamond', '--graph', 'kinematics', '--rate', '0'], ['--rate: parameter rate_hz = 0.0 Hz: must be > 0']),
    (['diamond', '--graph', 'kinematics', '--rate', 'nan'], ['parameter rate_hz = nan']),
    (['octopod', '--duration', '0.1', '--robot-description', '/nonexistent.yaml'],
     ["parameter --robot-description = '/nonexistent.yaml'", 'No such file']),
], ids=['negative_duration', 'rate_0', 'rate_nan', 'missing_robot_description'])
def test_bad_parameter_is_refused_and_the_bag_is_untouched(tmp_path: Path, domain_id: int, args: list[str],
                                                           fragments: list[str]) -> None:
    robot = args[0]
    run = {'diamond': 'T2_right_to_left_open_loop' if '--graph' not in args else RUN,
           'octopod': 'line_plane_0.1s_dynamic'}[robot]
    before = _good_bag(tmp_path / run)
    proc = run_runner([*args, '--output-dir', str(tmp_path)], domain_id)
    _one_clean_line(proc, 2, *fragments)     # the parameter, not the existing bag: parameters come first
    assert _digests(tmp_path / run) == before  # a refused run touches nothing


def _file(tmp: Path) -> str:
    (tmp / 'file').write_text('not a directory')
    return str(tmp / 'file')


def _non_bag(tmp: Path) -> str:
    (tmp / RUN).mkdir()
    (tmp / RUN / 'notes.txt').write_text('mine')
    return str(tmp)


def _bag_with_extra(tmp: Path) -> str:
    _good_bag(tmp / RUN)
    (tmp / RUN / 'notes.txt').write_text('mine')
    return str(tmp)


def _under_file(tmp: Path) -> str:
    return str(Path(_file(tmp)) / 'sub')


def _missing_parent(tmp: Path) -> str:
    return '/proc/no_such_dir/out'  # a parent that cannot be created


@pytest.mark.parametrize(('make', 'fragment'), [
    (_file, 'is not a directory'),
    (_under_file, 'is not a directory'),
    (_non_bag, 'is not a bag (no readable metadata.yaml): not overwriting it'),
    (_bag_with_extra, 'holds files that are not part of its bag (notes.txt)'),
    (_missing_parent, '/proc/no_such_dir/out'),  # 'cannot prepare it' (root) or 'is not writable'
], ids=['output_dir_is_a_file', 'under_a_file', 'not_a_bag', 'bag_with_foreign_files', 'missing_parent'])
def test_bad_output_path_is_one_line_exit_2(tmp_path: Path, domain_id: int, make, fragment: str) -> None:
    output_dir = make(tmp_path)
    before = {p: p.read_bytes() for p in tmp_path.rglob('*') if p.is_file()}
    for extra in ([], ['--overwrite']):     # a directory that is not a bag: not even with --overwrite
        proc = run_runner([*KINEMATICS, '--output-dir', output_dir, *extra], domain_id)
        _one_clean_line(proc, 2, 'output path', fragment)
        assert {p: p.read_bytes() for p in tmp_path.rglob('*') if p.is_file()} == before  # nothing removed


def test_read_only_output_directory_is_one_line_exit_2(tmp_path: Path, domain_id: int) -> None:
    ro = tmp_path / 'ro'
    ro.mkdir()
    cmd = [*RUNNER, *KINEMATICS, '--output-dir', str(ro / 'out')]
    if os.geteuid() == 0:  # root writes through file modes: mount a read-only file system instead
        if shutil.which('unshare') is None or subprocess.run(['unshare', '-m', 'true'], check=False).returncode:
            pytest.skip('root without mount namespaces: no read-only directory to test with')
        script = f'mount -t tmpfs -o ro tmpfs {ro} && exec "$@"'
        cmd = ['unshare', '-m', 'sh', '-c', script, 'sh', *cmd]
    else:
        ro.chmod(0o555)
    proc = subprocess.run(cmd, env=subprocess_env(domain_id), capture_output=True, text=True, timeout=120,
                          check=False)
    _one_clean_line(proc, 2, f'output path {ro}/out/{RUN}', 'is not writable')


def test_existing_bag_is_replaced_only_with_overwrite(tmp_path: Path, domain_id: int) -> None:
    before = _good_bag(tmp_path / RUN)
    proc = run_runner([*KINEMATICS, '--output-dir', str(tmp_path)], domain_id)
    _one_clean_line(proc, 2, f'output path {tmp_path / RUN} already holds a bag', '--overwrite')
    assert _digests(tmp_path / RUN) == before
    proc = run_runner([*KINEMATICS, '--output-dir', str(tmp_path), '--overwrite'], domain_id)
    assert proc.returncode == 0, proc.stderr
    from rosbags.highlevel import AnyReader

    with AnyReader([tmp_path / RUN]) as reader:
        counts = {c.topic: c.msgcount for c in reader.connections}
    assert counts['/diamond/joint_states'] == 11 and '/x' not in counts  # the new run's bag, whole


def test_rerun_into_a_killed_bag_names_the_recovery_command(tmp_path: Path, domain_id: int) -> None:
    """A directory holding a half-written bag (MCAP, no metadata.yaml) is refused with
    the recovery command, even with --overwrite, and left as it is."""
    killed = tmp_path / RUN
    killed.mkdir()
    (killed / f'{RUN}.mcap').write_bytes(b'\x89MCAP0\r\n')  # what a recording killed early leaves
    for extra in ([], ['--overwrite']):
        proc = run_runner([*KINEMATICS, '--output-dir', str(tmp_path), *extra], domain_id)
        _one_clean_line(proc, 2, 'holds a half-written bag', 'bag_recover')
        assert sorted(p.name for p in killed.iterdir()) == [f'{RUN}.mcap']
